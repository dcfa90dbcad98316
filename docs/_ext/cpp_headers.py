"""The ``tgq-cpp-headers`` directive: the C++ API page, read from ``cpp/include/tgq/*.hpp``.

For each public header it shows the file's opening comment, then every declaration that
carries a ``///`` comment (the declaration as code, the comment as text) and the members
documented with a trailing ``///<``. A free function declared without a ``///`` comment is a
warning, so the docs build (warnings as errors) keeps every public function documented.
"""
from __future__ import annotations

import re
from pathlib import Path

from docnodes import code, register, section
from docutils import nodes
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

logger = logging.getLogger(__name__)
HEADERS = Path(__file__).resolve().parents[2] / "cpp" / "include" / "tgq"
_TYPE = re.compile(r"^(struct|class|enum class|enum)\s+\w+")
_SKIP = re.compile(r"^(#|namespace\b|}|using\b|$)")


def _statement(lines, i):
    """The declaration starting at lines[i], up to its ';' or '{' (index of its last line)."""
    decl = [lines[i]]
    while not re.search(r"[;{]\s*(//.*)?$", decl[-1]) and i + 1 < len(lines):
        i += 1
        decl.append(lines[i])
    return decl, i


def _strip_trailing(decl_lines):
    """Declaration text without trailing ///< comments; the comment, if any."""
    text, note = [], ""
    for line in decl_lines:
        code, sep, doc = line.partition("///<")
        text.append(code.rstrip())
        if sep:
            note = doc.strip()
    return "\n".join(text).strip(), note


def _body(lines, i):
    """Documented members of the type whose '{' ends lines[i]: [(member, doc)], last index."""
    members, doc, depth = [], [], 1
    while depth and i + 1 < len(lines):
        i += 1
        s = lines[i].strip()
        if depth == 1 and s.startswith("///") and not s.startswith("///<"):
            doc.append(s[3:].strip())
            continue
        depth += s.count("{") - s.count("}")
        if depth == 1 and s and not s.startswith("//") and s not in ("public:", "private:"):
            code = lines[i].partition("//")[0].rstrip()
            decl, i2 = ([lines[i]], i) if code.endswith(",") else _statement(lines, i)  # enumerators
            depth += sum(d.count("{") - d.count("}") for d in decl[1:])
            i = i2
            text, note = _strip_trailing(decl)
            text = text.rstrip("{").rstrip(",").strip()
            if doc or note:
                members.append((text, " ".join(doc + ([note] if note else []))))
            doc = []
    return members, i


def parse_header(path: Path):
    """(file comment, [(declaration, doc, [(member, doc)])], undocumented functions) of a header."""
    lines = path.read_text().splitlines()
    head = []
    for line in lines:
        if not line.startswith("//") or line.startswith("///"):
            break
        head.append(line[2:].strip())
    items, missing, doc, i = [], [], [], 0
    while i < len(lines):
        s = lines[i].strip()
        if s.startswith("///"):
            doc.append(s[3:].strip())
        elif s.startswith("//") or _SKIP.match(s):
            if not s.startswith("//"):
                doc = []
        else:
            decl, i = _statement(lines, i)
            members = []
            if _TYPE.match(s) and decl[-1].rstrip().endswith("{"):
                members, i = _body(lines, i)
            text, _ = _strip_trailing(decl)
            text = text.rstrip("{").strip()
            if doc or members:
                items.append((text, " ".join(doc), members))
            elif "(" in text:
                missing.append((text, i + 1))
            doc = []
        i += 1
    return " ".join(head), items, missing


class CppHeaders(SphinxDirective):
    has_content = False

    def run(self):
        out = []
        for path in sorted(HEADERS.glob("*.hpp"), key=lambda p: (p.name != "tgq.hpp", p.name)):
            self.env.note_dependency(str(path))
            head, items, missing = parse_header(path)
            for text, line in missing:
                logger.warning(f"public function without a /// comment: {text}", location=(str(path), line))
            sec = section(f"cpp-{path.name}", f"tgq/{path.name}")
            if head:
                sec += nodes.paragraph(text=head)
            for decl, doc, members in items:
                sec += code(decl, "cpp")
                if doc:
                    sec += nodes.paragraph(text=doc)
                if members:
                    lst = nodes.bullet_list()
                    for member, mdoc in members:
                        item = nodes.list_item()
                        para = nodes.paragraph()
                        para += nodes.literal(text=member)
                        para += nodes.Text(f": {mdoc}")
                        item += para
                        lst += item
                    sec += lst
            out.append(sec)
        return out


def setup(app):
    return register(app, "tgq-cpp-headers", CppHeaders)
