"""Node builders shared by the docs' own directives (cpp_headers, cli_help)."""
from __future__ import annotations

from docutils import nodes


def section(ident: str, title: str) -> nodes.section:
    s = nodes.section(ids=[nodes.make_id(ident)])
    s += nodes.title(text=title)
    return s


def code(text: str, language: str) -> nodes.literal_block:
    block = nodes.literal_block(text, text)
    block["language"] = language
    return block


def register(app, name: str, directive) -> dict:
    app.add_directive(name, directive)
    return {"version": "1", "parallel_read_safe": True}
