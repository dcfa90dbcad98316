"""The documentation's code runs: every fenced ```python block of README.md and docs/*.md.

A page's blocks run in order in one fresh interpreter (a guide's later blocks use the names
its earlier ones made), against the installed package, in a scratch directory where
``tests/`` is the repository's, so ``tests/data/...`` paths work and nothing is written into
the tree. A block that cannot run here says so on the line just above its fence,

    <!-- not run: <why> -->

(an HTML comment: no reader sees it); such a block must still parse, and every ``tgq.*`` name
it uses must exist, so a rename still fails here. The oracle is Python itself: a block that
raises, or names what tgq does not have, fails its page's test.

The same pages' code blocks, of any language, must fit the documentation's column.
"""
from __future__ import annotations

import ast
import importlib
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^(?P<marker>[ \t]*<!-- not run: (?P<why>[^>]*?) -->\n)?```(?P<lang>[\w+-]*)[^\n]*\n"
                   r"(?P<code>.*?)^```[ \t]*$", re.M | re.S)
# The column of the themed pages fits about 90 characters of code at the default font size.
COLUMN = 88


def _blocks(page: Path):
    """(line, language, code, reason it is not run or None) of every fenced block."""
    text = page.read_text()
    out = []
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start("code"))
        out.append((line, m.group("lang"), m.group("code"), m.group("why")))
    return out


def _python_pages():
    return [p for p in PAGES if any(lang == "python" for _, lang, _, _ in _blocks(p))]


def _tgq_names(code: str):
    """Every dotted name rooted in ``tgq`` that the code uses (tgq.paper.baseline, ...)."""
    names = set()
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Attribute):
            parts = []
            while isinstance(node, ast.Attribute):
                parts.append(node.attr)
                node = node.value
            if isinstance(node, ast.Name) and node.id == "tgq":
                names.add(".".join(["tgq", *reversed(parts)]))
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "tgq":
            names.update(f"{node.module}.{a.name}" for a in node.names)
    return names


def _resolves(name: str) -> bool:
    parts = name.split(".")
    obj = importlib.import_module(parts[0])
    for i, part in enumerate(parts[1:], 1):
        if not hasattr(obj, part):
            try:
                obj = importlib.import_module(".".join(parts[:i + 1]))
                continue
            except ImportError:
                return False
        obj = getattr(obj, part)
    return True


def _program(page: Path) -> str:
    """The page's runnable blocks as one program that prints a marker before each."""
    parts = []
    for line, lang, code, why in _blocks(page):
        if lang == "python" and why is None:
            parts.append(f"print({json.dumps(f'@@block {line}')}, flush=True)\n{code}")
    return "\n".join(parts)


@pytest.mark.parametrize("page", _python_pages(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_the_page_s_python_blocks_run(page, tmp_path):
    # The pages' paths are relative to the checkout; its data and examples are all they read.
    for d in ("tests", "examples"):
        (tmp_path / d).symlink_to(ROOT / d, target_is_directory=True)
    program = _program(page)
    out = subprocess.run([sys.executable, "-P", "-c", program], capture_output=True, text=True,
                         cwd=tmp_path, timeout=900)
    ran = re.findall(r"^@@block (\d+)$", out.stdout, re.M)
    where = f"{page.name}, the block at line {int(ran[-1]) + 1}" if ran else page.name
    assert out.returncode == 0, f"{where} failed:\n{out.stderr[-3000:]}"
    assert len(ran) == program.count("@@block"), (ran, out.stdout)


@pytest.mark.parametrize("page", _python_pages(), ids=lambda p: p.relative_to(ROOT).as_posix())
def test_blocks_not_run_say_why_and_name_only_what_exists(page):
    for line, lang, code, why in _blocks(page):
        if lang != "python":
            continue
        if why is not None:
            assert len(why.split()) >= 3, f"{page.name}:{line}: say why the block is not run"
        missing = sorted(n for n in _tgq_names(code) if not _resolves(n))
        assert not missing, f"{page.name}:{line + 1}: the block names {missing}, which tgq does not have"


def test_code_blocks_fit_the_column():
    wide = [f"{p.relative_to(ROOT)}:{line + 1 + k}: {len(s)} characters"
            for p in PAGES for line, _, code, _ in _blocks(p)
            for k, s in enumerate(code.splitlines()) if len(s) > COLUMN]
    assert not wide, "\n".join(wide)


def test_the_extractor_sees_marked_and_unmarked_blocks(tmp_path):
    page = tmp_path / "p.md"
    page.write_text("# t\n\n```python\nx = 1\n```\n\n<!-- not run: needs a model file -->\n"
                    "```python\nimport tgq\ntgq.no_such_name\n```\n\n```bash\nls\n```\n")
    blocks = _blocks(page)
    assert [(lang, why) for _, lang, _, why in blocks] == [("python", None), ("python", "needs a model file"),
                                                           ("bash", None)]
    assert _program(page).count("@@block") == 1
    assert _tgq_names(blocks[1][2]) == {"tgq.no_such_name"} and not _resolves("tgq.no_such_name")
    assert _resolves("tgq.paper.baseline") and _resolves("tgq.batch.quality_many")
