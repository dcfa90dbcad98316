"""The package's shape: the library (``tgq``) does not depend on the paper study (``tgq.paper``).

Two checks: importing the whole library loads no study module (``sys.modules`` in a fresh
interpreter), and no library module's source names a study module in any import statement,
at module level or inside a function, except the two doors of the command line listed
below (``tgq paper`` and ``tgq optimize --case``, both imported when they run).
"""
from __future__ import annotations

import ast
import re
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
    ("tgq.cli", "_main", "tgq.paper"),  # tgq paper: tgq.paper.reproduce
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


def test_no_name_of_the_package_shadows_one_of_its_modules():
    """``tgq.X`` is the module tgq/X.py itself, or there is no such module: a function of the
    same name would hide the module from ``tgq.X`` (only ``importlib`` could reach it).
    Checked after importing every module, as a user's program may."""
    import importlib

    for path in LIBRARY_MODULES + sorted(PACKAGE.glob("*/__init__.py")):
        name = _module_name(path)
        if name == "tgq":
            continue
        module = importlib.import_module(name)
        attr = getattr(tgq, name.split(".")[1], module)
        assert attr is module, f"tgq.{name.split('.')[1]} is {attr!r}, not the module {name}"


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


# ----------------------------------------------------------------------------- README

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _section(title):
    start = README.index(f"\n## {title}\n")
    end = README.find("\n## ", start + 1)
    return README[start:end if end > 0 else len(README)]


def test_readme_is_a_short_page():
    assert len(README.splitlines()) <= 120


def test_readme_layout_table_names_only_paths_that_exist():
    # Oracle: the file system. A row's bare file names are relative to its first cell.
    checked = 0
    for line in _section("Layout").splitlines():
        if not line.startswith("| `"):
            continue
        cells = [c.strip() for c in line.strip("|").split("|")]
        first = re.findall(r"`([^`]+)`", cells[0])
        for token in re.findall(r"`([^`]+)`", line):
            if token.startswith("tgq.") or " " in token or "<" in token:
                continue
            if "/" in token:
                path = ROOT / token
            elif re.search(r"\.(py|cpp|hpp|md)$", token):
                path = ROOT / first[0] / token
            else:
                continue
            assert path.exists(), f"README layout names {token}, which is not in the tree"
            checked += 1
    assert checked >= 30


def test_each_stage_has_one_name_in_every_layer():
    rows = re.findall(r"^\| \d \| `(\w+)` \| `tgq\.(\w+)` \|$", _section("Layout"), re.M)
    assert [name for name, _ in rows] == ["kinematics", "fingertip_force_set", "friction_cone", "object_force_set",
                                          "simplify", "contact_wrenches", "grasp_wrench_set", "quality"]
    for name, function in rows:
        for path in (f"cpp/include/tgq/{name}.hpp", f"cpp/src/stages/{name}.cpp", f"cpp/tests/test_{name}.cpp",
                     f"cpp/bindings/bind_{name}.cpp", f"tests/test_{name}.py"):
            assert (ROOT / path).is_file(), path
        assert callable(getattr(tgq, function)), function
    # ... and no stage source is left out of the table.
    assert {p.stem for p in (ROOT / "cpp/src/stages").glob("*.cpp")} == {name for name, _ in rows}


def test_readme_first_example_runs_without_a_file():
    code = re.search(r"```python\n(.*?)```", _section("Five lines"), re.S).group(1)
    assert "read_grasp" not in code and len(code.strip().splitlines()) <= 5
    out = subprocess.run([sys.executable, "-P", "-c", code], capture_output=True, text=True, timeout=300,
                         cwd=ROOT / "tests")
    assert out.returncode == 0, out.stderr
    value, squared = out.stdout.split()
    assert abs(float(value) - 1.72) < 0.01 and "/" in squared
