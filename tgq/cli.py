"""The ``tgq`` command line: ``tgq quality``, ``tgq paper``."""
from __future__ import annotations

import argparse
import json
import sys


def _quality(args) -> int:
    import tgq

    status = 0
    outputs = []
    for path in args.files:
        try:
            g = tgq.read_grasp(path)
            r = tgq.quality(g, exact=args.exact, certified=args.certified)
        except tgq.TgqError as e:
            print(f"tgq: error: {path}: {e}", file=sys.stderr)
            status = 2
            continue
        d = r.to_dict()
        d["file"] = path
        outputs.append(d)
        if not args.json:
            extra = f"  (q^2 = {d['quality_squared_exact']})" if "quality_squared_exact" in d and args.verbose else ""
            cert = f"  [{r.certificate}]" if r.certificate else ""
            print(f"{path}: quality {r.value:.10g} N, force closure {'yes' if r.force_closure else 'no'}{cert}{extra}")
    if args.json:
        json.dump(outputs[0] if len(outputs) == 1 and len(args.files) == 1 else outputs, sys.stdout, indent=2)
        print()
    return status


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="tgq", description="Grasp quality of tendon-driven hands (float and exact).")
    sub = parser.add_subparsers(dest="command", required=True)
    q = sub.add_parser("quality", help="grasp quality of grasp files")
    q.add_argument("files", nargs="+", help="tgq-grasp/1 files (.json or .toml)")
    q.add_argument("--json", action="store_true", help="print the spec's result object(s) as JSON")
    q.add_argument("--exact", action="store_true", help="exact rational arithmetic (adds quality_squared_exact)")
    q.add_argument("--certified", action="store_true", help="float answer checked exactly")
    q.add_argument("-v", "--verbose", action="store_true")
    sub.add_parser("paper", help="reproduce the paper (see tgq paper --help)", add_help=False)
    if argv[:1] == ["paper"]:
        from . import reproduce

        return reproduce.main(argv[1:])
    args = parser.parse_args(argv)
    if args.command == "quality":
        return _quality(args)
    return 1


if __name__ == "__main__":
    sys.exit(main())
