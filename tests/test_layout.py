"""The package's shape: the library (``tgq``) does not depend on the paper study (``tgq.paper``).

Two checks: importing the whole library loads no study module (``sys.modules`` in a fresh
interpreter), and no library module's source names a study module in any import statement,
at module level or inside a function, except the two doors of the command line listed
below (``tgq paper`` and ``tgq optimize --case``, both imported when they run).
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import tgq

PACKAGE = Path(tgq.__file__).resolve().parent
STUDY = "tgq.paper"
LIBRARY_MODULES = sorted(p for p in PACKAGE.glob("*.py"))

# (library module, function, study module it imports when that command runs)
CLI_DOORS = {
    ("tgq.cli", "_optimize", "tgq.paper"),  # tgq optimize --case: PaperDesign
    ("tgq.cli", "main", "tgq.paper"),  # tgq paper: tgq.paper.reproduce
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path: Path):
    """(outermost enclosing function or class, or "", absolute module name) of every import."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(), str(path))
    found = []

    def visit(node, where):
        for child in ast.iter_child_nodes(node):
            named = isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))
            inner = child.name if named and not where else where
            if isinstance(child, ast.Import):
                found.extend((where, a.name) for a in child.names)
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[:len(base) - (child.level - 1)]
                    module = ".".join(base + ([child.module] if child.module else []))
                else:
                    module = child.module
                found.append((where, module))
                # "from . import paper" and "from .paper import x" both reach the study.
                found.extend((where, f"{module}.{a.name}") for a in child.names)
            visit(child, inner)

    visit(tree, "")
    return found


def _study_imports():
    hits = set()
    for path in LIBRARY_MODULES:
        for where, module in _imports(path):
            if module == STUDY or module.startswith(STUDY + "."):
                hits.add((_module_name(path), where, STUDY))
    return hits


def test_import_tgq_loads_no_study_module():
    # Every library module, imported in a fresh interpreter; mjcf and plot import mujoco and
    # matplotlib only when called, so this needs neither.
    modules = [_module_name(p) for p in LIBRARY_MODULES]
    code = ("import sys\n" + "".join(f"import {m}\n" for m in modules)
            + f"print(sorted(m for m in sys.modules if m == {STUDY!r} or m.startswith({STUDY + '.'!r})))")
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True,
                         cwd=PACKAGE.parent, check=True)
    assert out.stdout.strip() == "[]", out.stdout
    assert "tgq.cli" in modules and "tgq.optimize" in modules and "tgq.paper" not in modules


def test_no_library_module_imports_the_study():
    assert _study_imports() == CLI_DOORS


def test_import_scanner_sees_relative_and_nested_imports(tmp_path):
    # The scanner itself: a relative import inside a method is resolved and reported.
    pkg = tmp_path / "tgq"
    pkg.mkdir()
    mod = pkg / "m.py"
    mod.write_text("class A:\n    def f(self):\n        from .paper import montecarlo\n"
                   "def g():\n    from . import paper\n")
    global PACKAGE
    saved, PACKAGE = PACKAGE, pkg
    try:
        found = _imports(mod)
    finally:
        PACKAGE = saved
    assert ("A", "tgq.paper") in found and ("A", "tgq.paper.montecarlo") in found
    assert ("g", "tgq.paper") in found
