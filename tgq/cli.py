"""The ``tgq`` command line: ``tgq quality``, ``tgq sensitivity``, ``tgq verify``, ``tgq paper``,
``tgq import-mjcf``, ``tgq plot``, ``tgq optimize``."""
from __future__ import annotations

import argparse
import json
import os
import sqlite3
import sys
from pathlib import Path

from . import _core
from .grasp_io import read_grasp
from .pipeline import quality
from .sensitivities import input_paths, sensitivity


def _print_json(obj) -> None:
    # Strict JSON: null, never NaN or Infinity, where a number has no value.
    from .result_json import dumps

    print(dumps(obj, indent=2))


def _error(where, e=None) -> int:
    """Print ``tgq: error: WHERE: E`` (or ``tgq: error: WHERE`` alone) and return status 2."""
    print(f"tgq: error: {where}" + ("" if e is None else f": {e}"), file=sys.stderr)
    return 2


def _os_error(option: str, e: OSError, requested) -> str:
    """One line for an output path the system refused: the option, the path asked for, the
    reason, and the path the system named where that is another one (a parent directory)."""
    def shown(path):
        return os.fsencode(path).decode("utf-8", "backslashreplace") if isinstance(path, (str, bytes)) else str(path)

    # Making a directory where a file stands fails with EEXIST, whose words mislead here.
    reason = "a file, not a directory, is there" if isinstance(e, FileExistsError) else (e.strerror or str(e))
    if e.filename is not None and shown(e.filename) != shown(os.fspath(requested)):
        reason += f": {shown(e.filename)!r}"
    return f"{option}: expected a place that can be written, got {shown(os.fspath(requested))!r} ({reason})"


def _quality(args) -> int:
    status = 0
    outputs = []
    for path in args.files:
        try:
            g = read_grasp(path)
            r = quality(g, exact=args.exact, certified=args.certified, simplify=args.simplify)
        except _core.TgqError as e:
            # A file name that is not UTF-8 is shown as the core shows it: \xNN per bad byte.
            shown = os.fsencode(path).decode("utf-8", "backslashreplace")
            print(f"tgq: error: {shown}: {e}", file=sys.stderr)
            status = 2
            continue
        d = r.to_dict()
        d["file"] = path
        outputs.append(d)
        if not args.json:
            extra = f"  (q^2 = {d['quality_squared_exact']})" if "quality_squared_exact" in d and args.verbose else ""
            cert = f"  [{r.certificate}]" if r.certificate else ""
            print(f"{path}: quality {r.quality:.10g} N, force closure {'yes' if r.force_closure else 'no'}{cert}{extra}")
    if args.json:
        _print_json(outputs[0] if len(outputs) == 1 and len(args.files) == 1 else outputs)
    return status


def _sensitivity(args) -> int:
    status = 0
    outputs = []
    for path in args.files:
        try:
            r = _sensitivity_of(path, args)
        except (_core.TgqError, ValueError) as e:
            shown = os.fsencode(path).decode("utf-8", "backslashreplace")
            print(f"tgq: error: {shown}: {e}", file=sys.stderr)
            status = 2
            continue
        if args.json:
            d = r.to_dict()
            d["file"] = path
            outputs.append(d)
        else:
            _print_sensitivity(path, r, args.all)
    if args.json:
        _print_json(outputs[0] if len(outputs) == 1 and len(args.files) == 1 else outputs)
    return status


def _sensitivity_of(path, args):
    from .paths import expand_pattern

    g = read_grasp(path)
    paths = None
    if args.paths:
        known, data = set(input_paths(g)), json.loads(g.to_json())
        paths = []
        for pattern in args.paths:
            found = [p for p in expand_pattern(data, pattern, "--paths") if p in known]
            if not found:
                raise _core.InvalidInputError(f"--paths: expected a pattern matching design inputs of the file "
                                            f"(e.g. 'fingers[*].max_tensions'), got {pattern!r}")
            paths += [p for p in found if p not in paths]
    return sensitivity(g, paths=paths, exact=args.exact, certified=args.certified)


def _print_sensitivity(path, r, show_all: bool) -> None:
    cert = f"  [{r.certificate}]" if r.certificate else ""
    print(f"{path}: quality {r.quality:.10g} N, force closure {'yes' if r.force_closure else 'no'}, "
          f"{len(r.binding_normals)} binding facet(s){cert}")
    rows = sorted(r.inputs.values(), key=lambda s: -max(abs(s.elasticity_plus), abs(s.elasticity_minus))
                  if r.quality else -max(abs(s.d_plus), abs(s.d_minus)))
    shown = rows if show_all else [s for s in rows if s.d_plus != 0 or s.d_minus != 0]
    width = max([len(s.path) for s in shown] + [5])
    print(f"{'input':<{width}}  {'value':>12}  {'d+ (N/unit)':>13}  {'d- (N/unit)':>13}  {'elast. +':>9}  {'elast. -':>9}")
    for s in shown:
        exact = "  exact" if s.exact else ""
        print(f"{s.path:<{width}}  {s.value:>12.6g}  {s.d_plus:>13.6g}  {s.d_minus:>13.6g}  "
              f"{s.elasticity_plus:>9.4f}  {s.elasticity_minus:>9.4f}{exact}")
    if len(shown) < len(rows):
        print(f"({len(rows) - len(shown)} inputs with zero derivative on both sides not shown; --all shows them)")


def _verify(args) -> int:
    from tgq.verify import verify

    status = 0
    reports = []
    for path in args.files:
        try:
            report = verify(path, tolerance=args.tolerance, timeout=args.timeout)
        except (_core.TgqError, OSError) as e:
            print(f"tgq: error: {path}: {e}", file=sys.stderr)
            status = 2
            continue
        d = report.to_dict()
        d["file"] = path
        reports.append(d)
        if not args.json:
            print(report.table())
            print()
        if not report.ok and status == 0:
            status = 1
    if args.json:
        _print_json(reports[0] if len(reports) == 1 and len(args.files) == 1 else reports)
    return status


def _import_mjcf(args) -> int:
    try:
        from tgq.mjcf import write_hand

        path = write_hand(args.model, args.finger, args.out, posture=args.posture, hold_fixed=args.hold_fixed,
                          obj=args.object, friction=args.friction, tendons=args.tendons)
    except (_core.TgqError, ImportError) as e:
        return _error(args.model, e)
    except OSError as e:
        return _error(_os_error("-o", e, args.out))
    print(f"{path}: written from {args.model}")
    return 0


def _plot(args) -> int:
    try:
        from tgq.plot import plot_contact, png_path

        out = png_path(args.out, "-o")
    except _core.TgqError as e:
        return _error(e)
    except ImportError as e:
        return _error(args.file, e)
    try:
        contact = int(args.contact) if args.contact.lstrip("-").isdigit() else args.contact
        path = plot_contact(read_grasp(args.file), contact, out)
    except (_core.TgqError, ImportError) as e:
        return _error(args.file, e)
    except OSError as e:
        return _error(_os_error("-o", e, out))
    print(path)
    return 0


def _floats(text: str, what: str, count: int):
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        values = []
    if len(values) != count:
        raise ValueError(f"{what}: expected {count} comma-separated numbers, got {text!r}")
    return values


def _optimize(args) -> int:
    from tgq.optimize import GraspInputs, optimize, write_result

    try:
        box = _floats(args.box, "--box", 2)
        if args.case:
            from tgq.paper import PaperDesign

            if args.grasp or args.vary:
                raise ValueError("--case: expected either --case or a grasp file with --vary, got both")
            design, _, fingers = args.case.partition("/")
            if not fingers.isdigit():
                raise ValueError(f"--case: expected DESIGN/FINGERS such as N+1/2, got {args.case!r}")
            names = args.params or None
            space = PaperDesign(design, int(fingers), names, box=box, budget=args.budget,
                                posture_range=args.posture_range * 3.141592653589793 / 180.0)
        else:
            if not args.grasp:
                raise ValueError("grasp: expected a grasp file (with --vary) or --case, got neither")
            if not args.vary:
                raise ValueError("--vary: expected at least one input pattern, e.g. 'fingers[*].max_tensions'")
            space = GraspInputs(read_grasp(args.grasp), args.vary, box=box, budget=args.budget)
        out = Path(args.out)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ValueError(_os_error("--out", e, args.out)) from None
        if not out.is_dir():
            raise ValueError(f"--out: expected a directory, got the file {str(out)!r}")
        result = optimize(space, evaluations=args.evaluations, seed=args.seed, workers=args.workers,
                          dask=args.dask, store=str(out / "optimize.sqlite"), resume=not args.no_resume)
        paths = write_result(result, space, out)
    except (_core.TgqError, ValueError) as e:
        return _error(e)
    except sqlite3.DatabaseError as e:  # a store damaged past its header
        return _error(f"--out: expected a usable store {str(Path(args.out) / 'optimize.sqlite')!r}, got {e}")
    except OSError as e:
        return _error(_os_error("--out", e, args.out))
    if args.json:
        d = result.to_dict()
        d["space"] = space.label
        d["files"] = paths
        _print_json(d)
        return 0
    print(f"{space.label}: quality {result.quality:.6g} N (start {result.start_quality:.6g} N) after "
          f"{result.evaluations} evaluations and {result.gradients} gradients in {result.seconds:.1f} s; "
          f"locally optimal: {'yes' if result.locally_optimal else 'no, ' + ', '.join(result.improving_directions)}")
    for p in paths:
        print(p)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The parser of every ``tgq`` command but ``tgq paper``, whose options are the study's
    (``tgq.paper.reproduce``) and are parsed there."""
    from ._version import __version__

    parser = argparse.ArgumentParser(prog="tgq", description="Grasp quality of tendon-driven hands (float and exact).")
    parser.add_argument("--version", action="version", version=f"tgq {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    q = sub.add_parser("quality", help="grasp quality of grasp files")
    q.set_defaults(func=_quality)
    q.add_argument("files", nargs="+", help="tgq-grasp/1 files (.json or .toml)")
    q.add_argument("--json", action="store_true", help="print the spec's result object(s) as JSON")
    q.add_argument("--exact", action="store_true", help="exact rational arithmetic (adds quality_squared_exact)")
    q.add_argument("--certified", action="store_true", help="float answer checked exactly")
    q.add_argument("--simplify", type=int, metavar="K", help="simplify every object force set to at most K "
                   "vertices first, as the paper does for speed (K >= 4)")
    q.add_argument("-v", "--verbose", action="store_true")
    se = sub.add_parser("sensitivity", help="one-sided derivatives and elasticities of the quality",
                        description="The right and left derivatives of the quality with respect to the grasp "
                        "file's inputs, from the binding facets' first-order programs (no finite "
                        "differences), sorted by elasticity.")
    se.set_defaults(func=_sensitivity)
    se.add_argument("files", nargs="+", help="tgq-grasp/1 files (.json or .toml)")
    se.add_argument("--paths", nargs="+", metavar="PATTERN",
                    help="inputs to differentiate, [*] for any index (e.g. 'fingers[*].max_tensions'; default all)")
    se.add_argument("--exact", action="store_true", help="solve the programs in rationals: exact elasticities "
                    "for tensions, moment arms, base position, torsion and torque scale (slower)")
    se.add_argument("--certified", action="store_true", help="also check the float quality exactly "
                    "(adds certificate and quality_squared_exact)")
    se.add_argument("--all", action="store_true", help="also list inputs whose derivatives are zero")
    se.add_argument("--json", action="store_true", help="print the result(s) as JSON (exact values as p/q strings)")
    v = sub.add_parser("verify", help="cross-check every stage with Qhull, lrs and cddlib against the exact answer")
    v.set_defaults(func=_verify)
    v.add_argument("files", nargs="+", help="tgq-grasp/1 files (.json or .toml)")
    v.add_argument("--tolerance", type=float, default=1e-9, help="relative tolerance for float tools (default 1e-9)")
    v.add_argument("--timeout", type=float, default=20.0, help="time cap (s) per lrs/cddlib run (default 20)")
    v.add_argument("--json", action="store_true", help="print the report(s) as JSON")
    sub.add_parser("paper", help="reproduce the paper (see tgq paper --help)", add_help=False)
    im = sub.add_parser("import-mjcf", help="tendon-driven fingers from a MuJoCo model into a grasp file")
    im.set_defaults(func=_import_mjcf)
    im.add_argument("model", help="MJCF file (or URDF with --tendons)")
    im.add_argument("--finger", action="append", metavar="NAME=JOINT,JOINT,...:SITE",
                    help="a finger: its hinge joints proximal first and its fingertip site (repeatable)")
    im.add_argument("--tendons", metavar="TABLE", help="side table (TOML/JSON) of fingers, moment arms and "
                    "tension limits, for a URDF that has no tendons")
    im.add_argument("--posture", nargs="+", action="extend", default=[], metavar="JOINT=ANGLE",
                    help="joint angles in rad (others stay at the model's qpos0)")
    im.add_argument("--hold-fixed", choices=["upstream", "none"], default="upstream",
                    help="hold joints upstream of each finger fixed (default) or refuse them")
    im.add_argument("--object", metavar="sphere:X,Y,Z[,R] | geom:NAME",
                    help="object the contacts lie on (default: a sphere at the fingertips' centroid)")
    im.add_argument("--friction", type=float, default=0.5, help="contact friction coefficient (default 0.5)")
    _out_option(im, "grasp file to write (.toml or .json)")
    pl = sub.add_parser("plot", help="draw one contact's force sets, friction pyramid and binding wrenches")
    pl.set_defaults(func=_plot)
    pl.add_argument("file", help="tgq-grasp/1 file")
    pl.add_argument("--contact", default="0", help="contact index, or the name of its finger (default 0)")
    _out_option(pl, "PNG file to write (.png is appended when PATH does not end in it; not a directory)")
    op = sub.add_parser("optimize", help="maximise the quality over design parameters in a box",
                        description="Maximise the quality of one of the paper's design families (--case) or "
                        "of a grasp file over some of its inputs (--vary): CMA-ES, then SLSQP with the exact "
                        "one-sided derivatives. Writes OUT/optimized.json (tgq-grasp/1) and OUT/result.json; "
                        "OUT/optimize.sqlite keeps every evaluation, so a killed run resumes.")
    op.set_defaults(func=_optimize)
    op.add_argument("grasp", nargs="?", help="tgq-grasp/1 file to optimise (with --vary)")
    op.add_argument("--case", help="a paper case, DESIGN/FINGERS: 2N/2, N+1/2, 2N/3 or N+1/3")
    op.add_argument("--vary", action="append", default=[], metavar="PATTERN",
                    help="input paths of the grasp file to vary, [*] for any index "
                    "(e.g. 'fingers[*].max_tensions'; repeatable)")
    op.add_argument("--params", nargs="+", metavar="NAME", help="--case: the parameters to vary (default all: "
                    "link1.., tension1.., arm1,1..; also q1..q4, the joint angles)")
    op.add_argument("--box", default="0.8,1.2", help="LOWER,UPPER factors of each start value (default 0.8,1.2)")
    op.add_argument("--posture-range", type=float, default=20.0, help="--case: joint angles vary by +- this many "
                    "degrees (default 20)")
    op.add_argument("--budget", type=float, help="sum of each finger's maximal tensions <= BUDGET (N)")
    op.add_argument("--evaluations", type=int, default=2000, help="quality evaluations at most (default 2000)")
    op.add_argument("--seed", type=int, default=2012)
    op.add_argument("--workers", type=int, default=1, help="local processes evaluating CMA-ES populations")
    op.add_argument("--dask", help="Dask scheduler address, instead of local processes")
    op.add_argument("--no-resume", action="store_true", help="start afresh instead of continuing OUT's store")
    op.add_argument("-o", "--out", required=True, metavar="DIR", help="output directory (created when missing)")
    op.add_argument("--json", action="store_true", help="print result.json's summary and the files written "
                    "as JSON")
    return parser


class _DeprecatedOutput(argparse.Action):
    """``--output``, the old spelling of ``-o/--out``: still stored, with a warning on stderr."""

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"tgq: warning: {option_string} is deprecated; use -o/--out", file=sys.stderr)
        setattr(namespace, self.dest, values)


def _out_option(p: argparse.ArgumentParser, what: str) -> None:
    """``-o/--out PATH``, required, and the deprecated ``--output`` (hidden from --help)."""
    group = p.add_mutually_exclusive_group(required=True)
    group.add_argument("-o", "--out", metavar="PATH", help=what)
    group.add_argument("--output", dest="out", action=_DeprecatedOutput, help=argparse.SUPPRESS)


#: the status of a command whose reader closed the pipe, as a shell reports a process ended by
#: SIGPIPE (128 + 13): ``tgq quality *.json | head`` then stops quietly, like any Unix tool
EXIT_BROKEN_PIPE = 141


def main(argv=None) -> int:
    """Run the ``tgq`` command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    try:
        status = _main(argv)
        sys.stdout.flush()
        return status
    except BrokenPipeError:
        # Nothing more can reach the reader; point stdout at /dev/null so that the
        # interpreter's own flush at exit does not fail on the closed pipe again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_BROKEN_PIPE


def _main(argv) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    if argv[:1] == ["paper"]:
        from .paper import reproduce

        return reproduce.main(argv[1:])
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
