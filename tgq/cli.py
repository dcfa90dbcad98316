"""The ``tgq`` command line: ``tgq quality``, ``tgq verify``, ``tgq paper``."""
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


def _verify(args) -> int:
    import tgq
    from tgq.verify import verify

    status = 0
    reports = []
    for path in args.files:
        try:
            report = verify(path, tolerance=args.tolerance, timeout=args.timeout)
        except (tgq.TgqError, OSError) as e:
            print(f"tgq: error: {path}: {e}", file=sys.stderr)
            status = 2
            continue
        reports.append(report.to_dict())
        if not args.json:
            print(report.table())
            print()
        if not report.ok and status == 0:
            status = 1
    if args.json:
        json.dump(reports[0] if len(reports) == 1 and len(args.files) == 1 else reports, sys.stdout, indent=2)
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
    v = sub.add_parser("verify", help="cross-check every stage with Qhull, lrs and cddlib against the exact answer")
    v.add_argument("files", nargs="+", help="tgq-grasp/1 files (.json or .toml)")
    v.add_argument("--tolerance", type=float, default=1e-9, help="relative tolerance for float tools (default 1e-9)")
    v.add_argument("--timeout", type=float, default=20.0, help="time cap (s) per lrs/cddlib run (default 20)")
    v.add_argument("--json", action="store_true", help="print the report(s) as JSON")
    sub.add_parser("paper", help="reproduce the paper (see tgq paper --help)", add_help=False)
    if argv[:1] == ["paper"]:
        from . import reproduce

        return reproduce.main(argv[1:])
    args = parser.parse_args(argv)
    if args.command == "quality":
        return _quality(args)
    if args.command == "verify":
        return _verify(args)
    return 1


if __name__ == "__main__":
    sys.exit(main())
