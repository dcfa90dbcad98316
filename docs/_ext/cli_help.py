"""The ``tgq-cli-help`` directive: the ``--help`` text of every ``tgq`` command, from the
parsers themselves (``tgq.cli.build_parser`` and, for ``tgq paper``, the study's), so the CLI
page cannot drift from the code."""
from __future__ import annotations

import argparse

from docnodes import code, register, section
from sphinx.util.docutils import SphinxDirective


def _helps():
    from tgq import cli
    from tgq.paper import reproduce

    parser = cli.build_parser()
    yield "tgq", parser.format_help()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        if name == "paper":
            p = reproduce._parser()
        yield f"tgq {name}", p.format_help()


class CliHelp(SphinxDirective):
    has_content = False

    def run(self):
        out = []
        for name, text in _helps():
            s = section(f"cli-{name}", name)
            s += code(text, "text")
            out.append(s)
        return out


def setup(app):
    return register(app, "tgq-cli-help", CliHelp)
