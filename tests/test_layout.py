"""The package's shape: the library (``tgq``) does not depend on the paper study (``tgq.paper``).

Two checks: importing the whole library loads no study module (``sys.modules`` in a fresh
interpreter), and no library module's source names a study module in any import statement,
at module level or inside a function, except the two doors of the command line listed
below (``tgq paper`` and ``tgq optimize --case``, both imported when they run).

The layers point down: no library module imports the package root, no module takes another's
private names, and the package's modules (the study's included) import no cycle. The README's
layout names only what exists. And the tree tells no history (sessions, dates, issue numbers,
"was/now" narrations): git does.
"""
from __future__ import annotations

import ast
import bisect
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


# ------------------------------------------------------------------- layers point down
#
# Read from the source tree (not the installed copy), every import at any depth, with the
# scanner above. An import "from X import a" names module X.a when that is a module of the
# package, else X itself.

SOURCE = ROOT / "tgq"
SOURCE_FILES = sorted(SOURCE.rglob("*.py"))


def _source_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


SOURCE_MODULES = {_source_name(p): p for p in SOURCE_FILES}
COMPILED = {"tgq._core"}  # the pybind11 module, built from cpp/bindings: no Python imports


def _import_nodes(path: Path):
    """(imported module, names imported from it or None) for every import, resolved to
    absolute names; "from X import a" where X.a is a module of the package becomes (X.a, None)."""
    name = _source_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out.extend((a.name, None) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            names = []
            for a in node.names:
                if f"{module}.{a.name}" in SOURCE_MODULES or f"{module}.{a.name}" in COMPILED:
                    out.append((f"{module}.{a.name}", None))
                else:
                    names.append(a.name)
            if names:
                out.append((module, names))
    return out


def _module_aliases(path: Path):
    """Local names bound to a module of the package, and that module."""
    name = _source_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    aliases = {}
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name in SOURCE_MODULES or a.name in COMPILED:
                    aliases[a.asname or a.name.split(".")[0]] = a.name if a.asname else a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")[:len(package.split(".")) - (node.level - 1)] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            for a in node.names:
                if f"{module}.{a.name}" in SOURCE_MODULES or f"{module}.{a.name}" in COMPILED:
                    aliases[a.asname or a.name] = f"{module}.{a.name}"
    return aliases


def _is_study(module: str) -> bool:
    return module == STUDY or module.startswith(STUDY + ".")


def _root_imports():
    """Library modules (not the root itself, not the study) that import the package root."""
    hits = []
    for module, path in SOURCE_MODULES.items():
        if module == "tgq" or _is_study(module):
            continue
        hits.extend(f"{module} imports tgq" for target, _ in _import_nodes(path) if target == "tgq")
    return sorted(hits)


# Findings in code that other work is rewriting. This set must shrink: a finding that
# disappears fails the check below until it is taken off the list.
PENDING_LAYER_FINDINGS: set = set()


def _unexplained(found):
    found = set(found)
    stale = {f for f in PENDING_LAYER_FINDINGS if f not in found}
    return sorted(found - PENDING_LAYER_FINDINGS), stale


def test_no_library_module_imports_the_package_root():
    # The root gathers the library for users; a module inside it that imports the root
    # depends on everything above it. The study (tgq.paper) uses the library as a user does,
    # through the root, and is not checked here.
    new, stale = _unexplained(_root_imports())
    assert new == [], new
    assert not {f for f in stale if "imports tgq" in f}, f"fixed, take off PENDING_LAYER_FINDINGS: {stale}"


def _private_reaches():
    """Private names (``_x``) one module of the package takes from another, by import or as
    an attribute of an imported module. The package's private modules (``tgq._core``,
    ``tgq._lp``) are the package's own and may be imported by any of its modules."""
    hits = []
    for module, path in SOURCE_MODULES.items():
        for target, names in _import_nodes(path):
            if target in SOURCE_MODULES or target == "tgq":
                hits.extend(f"{module}: from {target} import {n}" for n in names or ()
                            if n.startswith("_") and not n.startswith("__"))
        aliases = _module_aliases(path)
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name)
                    and node.value.id in aliases and node.attr.startswith("_")
                    and not node.attr.startswith("__")
                    and f"{aliases[node.value.id]}.{node.attr}" not in SOURCE_MODULES
                    and aliases[node.value.id] != module):
                hits.append(f"{module}: {node.value.id}.{node.attr} ({aliases[node.value.id]})")
    return sorted(set(hits))


def test_no_module_takes_a_private_name_from_another():
    new, stale = _unexplained(_private_reaches())
    assert new == [], new
    assert not {f for f in stale if "imports tgq" not in f}, f"fixed, take off PENDING_LAYER_FINDINGS: {stale}"


def _import_graph():
    graph = {m: set() for m in [*SOURCE_MODULES, *COMPILED]}
    for module, path in SOURCE_MODULES.items():
        for target, _ in _import_nodes(path):
            if target in graph and target != module:
                graph[module].add(target)
    return graph


def _cycles(graph):
    """Every strongly connected component of more than one module (Tarjan), sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v), on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(out)


def test_no_import_cycles_among_the_package_modules():
    # Imports inside functions count: a cycle there is a cycle of concepts, only deferred.
    assert _cycles(_import_graph()) == []


def test_layer_checkers_find_what_they_look_for():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []
    graph = _import_graph()
    assert "tgq.pipeline" in graph["tgq"] and "tgq._core" in graph["tgq.pipeline"]
    assert "tgq.paper.baselines" in graph["tgq.paper"]


def test_root_and_private_scanners_find_what_they_look_for(tmp_path):
    # The scanners on a made-up package: one module imports the root, two take each
    # other's private names (one by import, one as an attribute) and so form a cycle.
    pkg = tmp_path / "tgq"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("from .a import f\n")
    (pkg / "a.py").write_text("def f():\n    from . import b\n    return b._hidden\n")
    (pkg / "b.py").write_text("from .a import _g\n")
    (pkg / "c.py").write_text("def h():\n    import tgq\n")
    global ROOT, SOURCE_MODULES
    saved = ROOT, SOURCE_MODULES
    ROOT, SOURCE_MODULES = tmp_path, {}
    SOURCE_MODULES.update({_source_name(p): p for p in sorted(pkg.rglob("*.py"))})
    try:
        roots, private, cycles = _root_imports(), _private_reaches(), _cycles(_import_graph())
    finally:
        ROOT, SOURCE_MODULES = saved
    assert roots == ["tgq.c imports tgq"]
    assert private == ["tgq.a: b._hidden (tgq.b)", "tgq.b: from tgq.a import _g"]
    assert cycles == [["tgq.a", "tgq.b"]]


# ------------------------------------------------------------------------ no history
#
# The tree says what is; git says what was. Text anywhere in the tree's code and prose
# (comments, docstrings, strings, pages) must not number work periods, date runs, cite
# issue numbers or narrate a change. The patterns are narrow on purpose: each matches a
# form that only a history takes ("session 4", "2026-12-17", "issue 14", "measured after"),
# not the words on their own ("now", "before", "session" of a process group). CHANGELOG.md
# is where changes are told, and is not read.

HISTORY_PATTERNS = {
    "a numbered work period": r"\bsessions? \d+\b|\b(?:run|round|wave|pass) \d+ of\b",
    "a work period": r"\b(?:this|last|previous|next|earlier|that) (?:session|wave)\b",
    # A date of this era; a date as data (TOML's 1979-05-27 in a parser test) is not one.
    "a date": r"\b20[2-3]\d-[01]\d-[0-3]\d\b",
    "an issue number": r"\bissues? #?\d+\b|(?<![\w&#/\[])#\d+\b",
    "a request cited": r"\bthe issue(?:'s)?\b|\ban issue says\b|\bthe helper that\b",
    "a commit as a time": r"\bmain (?:after |before )?[0-9a-f]{7,40}\b",
    "a narration of a change": (r"\bmeasured (?:after|before)\b|\bnow keeps\b|\buntil this\b"
                                r"|\bsince then\b|\b(?:than|as) before\b|\bpredates\b"
                                r"|\bno longer (?:imports|uses|calls)\b"
                                r"|\bafter (?:the )?(?:last|previous|recent) commits?\b"
                                r"|\bwas\b[^.;:\n]{0,60}, now\b|\b(?:is|are) now\b|\bformerly\b"
                                r"|\bnow (?:goes|gives|keeps|comes|takes|uses|raises|returns|builds)\b"
                                r"|\bhad been (?:failing|broken|wrong)\b|\ban earlier (?:rule|version|tree)\b"
                                r"|\(now [-+\d.]|\bbefore (?:this|that|the) [\w-]+ existed\b"),
}
HISTORY_RE = {what: re.compile(p, re.I) for what, p in HISTORY_PATTERNS.items()}

HISTORY_SUFFIXES = {".py", ".cpp", ".hpp", ".h", ".md", ".sh", ".cmake", ".in", ".txt", ".toml", ".cfg"}
HISTORY_DIRS = ["tgq", "tests", "cpp", "benchmarks", "docs", "scripts", "examples", "cmake", ".ci"]
# Files that other work is rewriting (splitting stage 2), with histories left in them until
# it lands. This set must shrink: a listed file with nothing left to find fails the check
# until it is taken off.
PENDING_HISTORY_FILES = {
    "cpp/src/stages/fingertip_force_set.cpp",
}


def _history_files():
    files = [ROOT / "README.md", ROOT / "CMakeLists.txt", ROOT / "pyproject.toml", ROOT / ".ci" / "run"]
    for d in HISTORY_DIRS:
        for p in sorted((ROOT / d).rglob("*")):
            rel = p.relative_to(ROOT).as_posix()
            # Grasp files and other inputs under tests/data are data; their scripts and
            # READMEs are prose.
            data = rel.startswith("tests/data/") and p.suffix not in {".py", ".md"}
            if p.is_file() and p.suffix in HISTORY_SUFFIXES and not data and "__pycache__" not in rel:
                files.append(p)
    # This file's own examples below are history by design.
    return [p for p in files if p.is_file() and p != Path(__file__).resolve()]


def _history_in(text):
    """(line number, what, matched text) of every history in ``text``. The lines are read as
    one text, each without its indent and comment marker, so that a phrase broken across
    the lines of a comment is still one phrase."""
    starts, parts, at = [], [], 0
    for line in text.splitlines():
        line = re.sub(r"^\s*(?:///?|#+|\*|--)?\s*", "", line)
        starts.append(at)
        parts.append(line)
        at += len(line) + 1
    joined = " ".join(parts)
    found = []
    for what, rx in HISTORY_RE.items():
        found.extend((bisect.bisect_right(starts, m.start()), what, m.group(0)) for m in rx.finditer(joined))
    return sorted(found)


def _history_findings():
    out = {}
    for p in _history_files():
        hits = _history_in(p.read_text(errors="replace"))
        if hits:
            out[p.relative_to(ROOT).as_posix()] = hits
    return out


def test_history_checker_tells_history_from_prose():
    history = [
        "raised NumericalFailure until this session's changes",
        "measured: 196 s in session 4, 36 s in session 5",
        "run 3 of 5 at load 6",
        "// measured 2026-12-17 on one core",
        "# see issue 14, part 2",
        "the fix for #14",
        "(measured after: 6.7e-11)",
        "enum_loses_convexity now keeps convex",
        "the cost was 3 ms, now 1 ms",
        "These are the figures, kept for the next wave",
        "tgq paper no longer imports it",
        "such points are now snapped to the apex",
        "Formerly a known bug",
        "the figures of main 70f00dd",
        "the range the issue asks for",
        "its set was 2e-8 off (now 2e-15)",
        "overflowed the stack before this\n// limit existed",
    ]
    prose = [
        "now that the set is convex, the ball is inside it",
        "before the 6-D stage runs, every set is validated",
        "Own session, so the kill reaches the pool workers",
        "a randomized run gets one seed for the whole session",
        "points are no longer coplanar after rounding",
        '"friction = 1979-05-27" is a TOML date',
        "#include <vector>",
        "colour #1f77b4 and x[#0]",
        "&#39; is an HTML entity",
        "a polytope that is no longer convex",
        "was the quality computed exactly?",
        "the run of 12 designs",
        "a venv whose interpreter no longer runs is made anew",
        "from now on every row is checked",
        "commit 84113a4 on this machine",
    ]
    assert all(_history_in(s) for s in history), [s for s in history if not _history_in(s)]
    assert not any(_history_in(s) for s in prose), [(s, _history_in(s)) for s in prose if _history_in(s)]


def test_the_tree_tells_no_history():
    found = _history_findings()
    new = {f: hits for f, hits in found.items() if f not in PENDING_HISTORY_FILES}
    assert not new, "\n".join(f"{f}:{n}: {what}: {text!r}" for f, hits in sorted(new.items())
                              for n, what, text in hits)
    clean = sorted(f for f in PENDING_HISTORY_FILES if f not in found)
    assert not clean, f"nothing left to find, take off PENDING_HISTORY_FILES: {clean}"
