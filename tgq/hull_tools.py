"""The external hull tools tgq is checked against: lrs (lrslib, exact), pycddlib (cddlib, exact
GMP) and scipy's Qhull (float), each behind one function that takes points and returns
facets and vertices in one form, plus :func:`run_capped` to run any of them in a killable
child under a time cap. Used by :mod:`tgq.verify`, by ``benchmarks/`` and by the scripts that
derive the tests' stored oracle answers (``tests/data``).
"""
from __future__ import annotations

import math
import multiprocessing
import shutil
import subprocess
import tempfile
import time
from fractions import Fraction
from pathlib import Path

import numpy as np

__all__ = ["affine_rank", "cdd_hull", "cdd_module", "explicit_minkowski_sum", "format_v_file", "lrs_available",
           "lrs_hull", "parse_lrs_block", "qhull_hull", "run_capped"]


def run_capped(fn, args, timeout):
    """Run ``fn(*args)`` in a forked child, returning ``("ok", value)``, ``("timeout", None)`` or
    ``("error", message)``. Forking keeps a runaway exact computation killable and inherits any
    monkeypatching the caller did."""
    try:
        ctx = multiprocessing.get_context("fork")
    except ValueError:  # no fork (Windows): run inline, uncapped
        try:
            return "ok", fn(*args)
        except Exception as e:  # noqa: BLE001 - reported as the tool's error
            return "error", f"{type(e).__name__}: {e}"
    parent, child = ctx.Pipe(duplex=False)

    def target():
        try:
            child.send(("ok", fn(*args)))
        except BaseException as e:  # noqa: BLE001 - the parent reports it
            child.send(("error", f"{type(e).__name__}: {e}"))
        finally:
            child.close()

    proc = ctx.Process(target=target, daemon=True)
    proc.start()
    child.close()
    try:
        if parent.poll(timeout):
            try:
                return parent.recv()
            except EOFError:
                return "error", f"child exited with status {proc.exitcode}"
        return "timeout", None
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join()
        parent.close()


def lrs_available() -> bool:
    return shutil.which("lrs") is not None


def format_v_file(name, rows, option_lines=()) -> str:
    dim = len(rows[0])
    out = [name, "V-representation", "begin", f"{len(rows)} {dim + 1} rational"]
    for r in rows:
        out.append("1 " + " ".join(f"{x.numerator}/{x.denominator}" if x.denominator != 1 else str(x.numerator) for x in r))
    out.append("end")
    out.extend(option_lines)
    return "\n".join(out) + "\n"


def parse_lrs_block(text):
    """Rows (as Fractions) between begin/end of lrs output and the linearity row indices."""
    rows, linearity, inside = [], [], False
    for line in text.splitlines():
        s = line.strip()
        if not s:
            continue
        if s.startswith("linearity") and not inside:
            linearity = [int(t) for t in s.split()[2:]]
            continue
        if s == "begin":
            inside = True
            header = True
            continue
        if s == "end":
            inside = False
            continue
        if inside:
            if header:
                header = False
                continue
            if s.startswith("*"):
                continue
            rows.append(tuple(Fraction(t) for t in s.split()))
    return rows, linearity


def _lrs_run(text, timeout):
    with tempfile.TemporaryDirectory(prefix="tgq-lrs-") as tmp:
        path = Path(tmp) / "in.ext"
        path.write_text(text)
        proc = subprocess.run(["lrs", str(path)], capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(f"lrs exited with status {proc.returncode}: {proc.stderr.strip()[:200]}")
    return proc.stdout


def lrs_hull(rows, timeout=20.0):
    """Facets and vertices of conv(rows) (Fraction rows) with lrs.

    Returns ``(facets, equations, vertices)``: facet rows ``(b, a...)`` with b + a.x >= 0,
    linearity rows (equations of the affine hull), and the irredundant input points.
    Raises ``subprocess.TimeoutExpired`` past ``timeout`` seconds (both runs together).
    """
    start = time.perf_counter()
    out = _lrs_run(format_v_file("tgq", rows), timeout)
    block, linearity = parse_lrs_block(out)
    lin = set(i - 1 for i in linearity)
    facets = [r for i, r in enumerate(block) if i not in lin and any(x != 0 for x in r[1:])]
    equations = [r for i, r in enumerate(block) if i in lin]
    remaining = max(0.1, timeout - (time.perf_counter() - start))
    out = _lrs_run(format_v_file("tgq", rows, ["redund 0 0"]), remaining)
    vblock, _ = parse_lrs_block(out)
    vertices = [r[1:] for r in vblock]
    return facets, equations, vertices


def cdd_module():
    try:
        import cdd  # noqa: F401
    except ImportError:
        return None
    return cdd


def cdd_hull(rows):
    """Facets, equations and vertices of conv(rows) with pycddlib 3 (``cdd.gmp``) in exact
    (GMP) arithmetic, in the same form as :func:`lrs_hull`."""
    cdd = cdd_module()
    if cdd is None:
        raise ImportError("pycddlib is not installed")
    import cdd.gmp as gmp

    array = [[Fraction(1)] + list(r) for r in rows]
    mat = gmp.matrix_from_array(array, rep_type=cdd.RepType.GENERATOR)
    poly = gmp.polyhedron_from_matrix(mat)
    ineq = gmp.copy_inequalities(poly)
    h_rows = [tuple(Fraction(x) for x in r) for r in ineq.array]
    lin = set(ineq.lin_set)
    vmat = gmp.matrix_from_array(array, rep_type=cdd.RepType.GENERATOR)
    gmp.matrix_redundancy_remove(vmat)
    v_rows = [tuple(Fraction(x) for x in r) for r in vmat.array]
    facets = [r for i, r in enumerate(h_rows) if i not in lin and any(x != 0 for x in r[1:])]
    equations = [r for i, r in enumerate(h_rows) if i in lin]
    vertices = [r[1:] for r in v_rows if r[0] == 1]
    return facets, equations, vertices


def _merged_facet_count(equations, tol=1e-9) -> int:
    """Number of distinct hyperplanes among Qhull's (triangulated) facets."""
    eq = np.asarray(equations, dtype=float)
    if not len(eq):
        return 0
    scale = max(float(np.max(np.abs(eq[:, -1]))), 1e-300)
    eq = eq / np.concatenate([np.ones(eq.shape[1] - 1), [scale]])
    # Simplices of one true facet share its plane to ~1e-15; a 1e-8 grid groups them, and
    # a plane that straddles a grid line (odds ~1e-7 per coordinate) would only count twice.
    return int(len(np.unique(np.round(eq / (tol * 10)), axis=0)))


def affine_rank(points, tol=1e-12) -> int:
    points = np.asarray(points, dtype=float)
    if len(points) <= 1:
        return 0
    shifted = points - points.mean(axis=0)
    s = np.linalg.svd(shifted, compute_uv=False)
    scale = max(float(np.abs(points).max()), 1e-300)
    return int(np.sum(s > tol * scale * max(1.0, math.sqrt(len(points)))))


def qhull_hull(points, options="Qx Q12"):
    """(vertices, merged facet count, equations) of conv(points) with scipy's Qhull, or
    (points, None, None) when the points are not full-dimensional (Qhull needs that)."""
    from scipy.spatial import ConvexHull

    points = np.asarray(points, dtype=float)
    if len(points) == 0 or affine_rank(points) < points.shape[1]:
        return points, None, None
    hull = ConvexHull(points, qhull_options=options)
    return points[np.sort(hull.vertices)], _merged_facet_count(hull.equations), hull.equations


def explicit_minkowski_sum(point_sets, options="Qx Q12"):
    """Float sum of one point from each set, partial sums pruned to their Qhull vertices
    whenever they are full-dimensional."""
    total = np.zeros((1, point_sets[0].shape[1]))
    for i, pts in enumerate(point_sets):
        total = (total[:, None, :] + pts[None, :, :]).reshape(-1, pts.shape[1])
        if i < len(point_sets) - 1:
            total = qhull_hull(total, options)[0]
    return total
