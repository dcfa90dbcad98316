"""Cross-check every stage of a grasp with independent tools, as the paper did.

Inouye, Kutch & Valero-Cuevas verified their floating-point Qhull results with LRS in exact
arithmetic. :func:`verify` repeats that check for one grasp, on each fingertip force set, each
object force set and the grasp wrench set, with up to five tools:

- ``float``: tgq in double precision;
- ``exact``: tgq in exact rationals, the reference every other tool is measured against;
- ``qhull``: scipy's Qhull on tgq's float points (the explicit Minkowski sum of the float
  contact wrenches for the wrench set), options ``Qx Q12``;
- ``lrs``: Debian's ``lrs`` (lrslib, exact) on tgq's exact rational vertices, as a
  V-representation file; facets from ``lrs``, vertices from its ``redund`` option;
- ``cddlib``: pycddlib's exact (GMP) double description on the same rational vertices.

The tools themselves are in :mod:`tgq.hull_tools`.

Exact tools must agree with the reference exactly (compared as Fractions); float tools must
agree to ``tolerance`` relative (absolute ``tolerance * scale`` where the answer is 0). The
wrench set's explicit sum can be far too big for lrs or cddlib (a 900-point two-finger sum did
not finish in 300 s), so those run in a child process under ``timeout`` seconds and report
``timeout`` instead of hanging; a timeout is listed but is not a failure.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import List, Optional, Sequence

import numpy as np

from . import _core
from . import grasp_io, pipeline
# verify calls these through its own namespace, so a test can replace one (tv.lrs_hull = ...).
from .hull_tools import cdd_hull, cdd_module, explicit_minkowski_sum, lrs_available, lrs_hull, qhull_hull, run_capped

TOOLS = ("float", "exact", "qhull", "lrs", "cddlib")

# Beyond this many explicit sum points the wrench set is not even handed to lrs or cddlib:
# writing and parsing it alone would take longer than any useful time cap.
MAX_EXPLICIT_SUM = 200_000


# ----------------------------------------------------------------------------- results


@dataclass
class ToolResult:
    """One tool's answer for one stage, and how far it is from the exact reference."""

    stage: str
    tool: str
    status: str = "ok"  # ok | timeout | unavailable | skipped | error
    vertices: Optional[int] = None
    facets: Optional[int] = None
    quality: Optional[float] = None
    quality_squared: Optional[Fraction] = None
    seconds: float = 0.0
    disagreement: Optional[float] = None
    note: str = ""
    exact_tool: bool = False
    # Raw answers kept for comparison (not printed): vertex rows as Fractions or floats.
    vertex_rows: Optional[list] = field(default=None, repr=False)

    def failed(self, tolerance: float) -> bool:
        """True when this answer disagrees with the reference beyond what its arithmetic allows."""
        if self.status == "error":
            return True
        if self.status != "ok" or self.disagreement is None:
            return False
        # An exact tool has no rounding to excuse: any difference at all is a disagreement.
        if self.exact_tool:
            return self.disagreement != 0
        return not (self.disagreement <= tolerance)

    def to_dict(self) -> dict:
        """Plain-JSON form (quality_squared as "p/q")."""
        d = {
            "stage": self.stage,
            "tool": self.tool,
            "status": self.status,
            "vertices": self.vertices,
            "facets": self.facets,
            "quality": self.quality,
            "seconds": round(self.seconds, 6),
            "disagreement": _json_float(self.disagreement),
            "note": self.note,
        }
        if self.quality_squared is not None:
            d["quality_squared_exact"] = _ratio(self.quality_squared)
        return d


@dataclass
class VerifyReport:
    """All tools' answers for all stages of one grasp."""

    results: List[ToolResult]
    tolerance: float
    timeout: float
    source: str = ""

    @property
    def failures(self) -> List[ToolResult]:
        """Answers that disagree with the exact reference beyond tolerance (or crashed)."""
        return [r for r in self.results if r.failed(self.tolerance)]

    @property
    def timeouts(self) -> List[ToolResult]:
        """Answers that did not arrive within the time cap (not failures)."""
        return [r for r in self.results if r.status == "timeout"]

    @property
    def ok(self) -> bool:
        """False on any disagreement beyond tolerance; timeouts do not count."""
        return not self.failures

    def result(self, stage: str, tool: str) -> ToolResult:
        """The answer of ``tool`` for ``stage`` (KeyError if it was not run)."""
        for r in self.results:
            if r.stage == stage and r.tool == tool:
                return r
        raise KeyError((stage, tool))

    def table(self) -> str:
        """A fixed-width text table, one row per stage and tool, then a verdict line."""
        head = ("stage", "tool", "status", "verts", "facets", "quality", "time s", "disagree", "note")
        rows = [head]
        for r in self.results:
            mark = " !" if r.failed(self.tolerance) else ""
            rows.append(
                (
                    r.stage,
                    r.tool,
                    r.status,
                    "" if r.vertices is None else str(r.vertices),
                    "" if r.facets is None else str(r.facets),
                    "" if r.quality is None else f"{r.quality:.12g}",
                    f"{r.seconds:.3f}",
                    ("" if r.disagreement is None else f"{r.disagreement:.2e}") + mark,
                    r.note,
                )
            )
        widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
        lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths)).rstrip() for row in rows]
        lines.insert(1, "  ".join("-" * w for w in widths))
        verdict = "OK" if self.ok else f"DISAGREEMENT ({len(self.failures)} answer(s) beyond tolerance)"
        if self.timeouts:
            verdict += "; timed out: " + ", ".join(f"{r.stage}/{r.tool}" for r in self.timeouts)
        prefix = f"{self.source}: " if self.source else ""
        lines.append(f"{prefix}{verdict} (tolerance {self.tolerance:g}, time cap {self.timeout:g} s)")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """Plain-JSON form of the whole report."""
        return {
            "source": self.source,
            "ok": self.ok,
            "tolerance": self.tolerance,
            "timeout": self.timeout,
            "failures": [f"{r.stage}/{r.tool}" for r in self.failures],
            "timeouts": [f"{r.stage}/{r.tool}" for r in self.timeouts],
            "results": [r.to_dict() for r in self.results],
        }


def _ratio(x: Fraction) -> str:
    return f"{x.numerator}/{x.denominator}"


def _json_float(x):
    if x is None:
        return None
    if math.isinf(x) or math.isnan(x):
        return str(x)
    return x


# ----------------------------------------------------------------------------- helpers


def _as_grasp(grasp):
    if isinstance(grasp, _core.Grasp):
        return grasp
    if isinstance(grasp, dict):
        return grasp_io.parse_grasp(json.dumps(grasp), "json")
    if isinstance(grasp, (str, os.PathLike)):
        return grasp_io.read_grasp(grasp)
    raise _core.InvalidInputError(f"grasp: expected a tgq.Grasp, a tgq-grasp/1 dict or a file name, got {type(grasp).__name__}")


def _fractions(rows) -> list:
    return [tuple(Fraction(x) for x in row) for row in rows]


def _dedupe_exact(rows) -> list:
    return sorted(set(rows))


def _scale(rows) -> float:
    if not rows:
        return 0.0
    return max((abs(float(x)) for row in rows for x in row), default=0.0)


def _hausdorff(a, b) -> float:
    """Max-norm Hausdorff distance between two finite point sets (floats)."""
    if not len(a) and not len(b):
        return 0.0
    if not len(a) or not len(b):
        return math.inf
    A = np.asarray([[float(x) for x in r] for r in a], dtype=float)
    B = np.asarray([[float(x) for x in r] for r in b], dtype=float)
    d = np.max(np.abs(A[:, None, :] - B[None, :, :]), axis=2)
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


def _exact_hausdorff(a, b):
    """Max-norm Hausdorff distance between two sets of Fraction rows, exactly (0 iff equal)."""
    sa, sb = set(a), set(b)
    if sa == sb:
        return Fraction(0)
    if not sa or not sb:
        return None

    def one_way(x, y):
        return max(min(max(abs(p - q) for p, q in zip(u, v)) for v in y) for u in x)

    return max(one_way(sa, sb), one_way(sb, sa))


def _quality_squared_from_facets(facets, dim) -> Fraction:
    """Exact q^2 from facets given as rows (b, a) meaning b + a.x >= 0: the squared distance
    of the origin to the nearest facet plane, 0 unless the origin is strictly inside."""
    if not facets:
        return Fraction(0)
    best = None
    for row in facets:
        b, a = row[0], row[1:]
        if b <= 0:
            return Fraction(0)
        d2 = b * b / sum(x * x for x in a)
        best = d2 if best is None or d2 < best else best
    return best


def _sqrt_fraction(x: Fraction) -> float:
    return math.sqrt(float(x))


def _lrs_job(rows, timeout):
    try:
        return lrs_hull(rows, timeout)
    except subprocess.TimeoutExpired:
        return "timeout"


# ----------------------------------------------------------------------------- stages


def _exact_sum(point_sets):
    total = {tuple(Fraction(0) for _ in range(6))}
    for pts in point_sets:
        total = {tuple(a + b for a, b in zip(u, v)) for u in total for v in pts}
    return sorted(total)


def _compare_vertices(res: ToolResult, ref_rows, scale):
    rows = res.vertex_rows or []
    notes = []
    if res.exact_tool:
        d = _exact_hausdorff(rows, ref_rows)
        dist = math.inf if d is None else float(d / Fraction(scale)) if scale else float(d)
        if d is not None and d != 0 and dist == 0:
            dist = 5e-324  # nonzero but below double range: still a disagreement
    else:
        h = _hausdorff(rows, ref_rows)
        dist = h / scale if scale else h
    if len(rows) != len(ref_rows):
        notes.append(f"{len(rows)} vertices, exact {len(ref_rows)}")
        # Rounding the Jacobian once can split one ideal vertex into a cluster of exact ones
        # ~1e-31 apart (the N+1 baselines do), which a float hull rightly merges: for a float
        # tool the distance between the sets decides, for an exact tool any count is final.
        if res.exact_tool:
            dist = math.inf
    return dist, notes


def _polytope_stage(stage, compute, tools, timeout):
    """Rows for one 3-D force set; ``compute(exact)`` returns a Polytope3."""
    results = []
    t = time.perf_counter()
    ref = compute(True)
    ref_seconds = time.perf_counter() - t
    ref_rows = _dedupe_exact(_fractions(ref.exact_vertices))
    full = ref.dimension == 3
    ref_facets = len(ref.faces) if full else None
    scale = _scale(ref_rows)
    if "exact" in tools:
        results.append(
            ToolResult(stage, "exact", vertices=len(ref_rows), facets=ref_facets, seconds=ref_seconds,
                       disagreement=0.0, exact_tool=True, vertex_rows=ref_rows, note=f"dim {ref.dimension}")
        )
    float_poly = None
    if "float" in tools or "qhull" in tools:
        t = time.perf_counter()
        float_poly = compute(False)
        float_seconds = time.perf_counter() - t
    if "float" in tools:
        r = ToolResult(stage, "float", vertices=len(float_poly.vertices),
                       facets=len(float_poly.faces) if float_poly.dimension == 3 else None,
                       seconds=float_seconds, vertex_rows=[tuple(v) for v in np.asarray(float_poly.vertices)])
        results.append(r)
    if "qhull" in tools:
        t = time.perf_counter()
        try:
            verts, nf, _ = qhull_hull(np.asarray(float_poly.vertices))
            r = ToolResult(stage, "qhull", vertices=len(verts), facets=nf, vertex_rows=[tuple(v) for v in verts])
            if nf is None:
                r.note = "flat: not full-dimensional, points kept as given"
        except Exception as e:  # noqa: BLE001 - Qhull errors are the tool's answer
            r = ToolResult(stage, "qhull", status="error", note=str(e).splitlines()[0][:120])
        r.seconds = time.perf_counter() - t
        results.append(r)
    for tool in ("lrs", "cddlib"):
        if tool in tools:
            results.append(_exact_tool_polytope(stage, tool, ref_rows, timeout))
    for r in results:
        if r.tool == "exact" or r.status != "ok":
            continue
        dist, notes = _compare_vertices(r, ref_rows, scale)
        if full and r.facets is not None and ref_facets is not None and r.facets != ref_facets:
            notes.append(f"{r.facets} facets, exact {ref_facets}")
            if r.exact_tool:
                dist = math.inf
        r.disagreement = dist
        r.note = "; ".join(([r.note] if r.note else []) + notes)
    return results


def _exact_tool_polytope(stage, tool, rows, timeout):
    res = ToolResult(stage, tool, exact_tool=True)
    if tool == "lrs" and not lrs_available():
        res.status, res.note = "unavailable", "lrs not on PATH"
        return res
    if tool == "cddlib" and cdd_module() is None:
        res.status, res.note = "unavailable", "pycddlib not installed"
        return res
    if len(rows) <= 1:
        # A point (or nothing): no hull to enumerate, and lrs rejects such input.
        res.vertices, res.vertex_rows, res.note = len(rows), list(rows), "trivial"
        return res
    t = time.perf_counter()
    if tool == "lrs":
        status, value = run_capped(_lrs_job, (rows, timeout), timeout + 5)
        if status == "ok" and value == "timeout":
            status = "timeout"
    else:
        status, value = run_capped(cdd_hull, (rows,), timeout)
    res.seconds = time.perf_counter() - t
    if status != "ok":
        res.status = status
        res.note = value if status == "error" else f"over {timeout:g} s"
        return res
    facets, equations, vertices = value
    dim = len(rows[0]) - len(equations)
    res.vertices = len(vertices)
    res.facets = len(facets) if not equations else None
    res.vertex_rows = _dedupe_exact(vertices)
    if equations:
        res.note = f"dim {dim}"
    res._facet_rows = facets  # type: ignore[attr-defined]
    res._equations = equations  # type: ignore[attr-defined]
    return res


def _wrench_stage(grasp, tools, timeout):
    results = []
    stage = "wrench set"
    n = len(grasp.contacts)
    t = time.perf_counter()
    ref_q = pipeline.quality(grasp, exact=True)
    ref_seconds = time.perf_counter() - t
    q2 = ref_q.quality_squared_exact if ref_q.quality_squared_exact is not None else Fraction(0)
    exact_sets = [pipeline.contact_wrenches(grasp, i, exact=True) for i in range(n)]
    exact_sets = [[tuple(r) for r in s] for s in exact_sets]
    scale = sum(_scale(s) for s in exact_sets)
    ref_full = None
    if "exact" in tools:
        # The full facet enumeration gives vertex and facet counts; it is slower than the
        # quality iteration, so it runs under the same cap as the external tools.
        t = time.perf_counter()
        status, ws = run_capped(_gws_summary, (grasp, True), timeout)
        seconds = ref_seconds + time.perf_counter() - t
        r = ToolResult(stage, "exact", quality=ref_q.quality, quality_squared=q2, seconds=seconds,
                       disagreement=0.0, exact_tool=True, note=f"{ref_q.support_queries} support queries")
        if status == "ok":
            r.vertices, r.facets = ws["vertices"], ws["facets"]
            ref_full = ws
            if (ws["quality_squared"] or Fraction(0)) != q2:
                r.disagreement = math.inf
                r.note += f"; full enumeration q^2 {ws['quality_squared']} differs from the iteration"
        else:
            r.note += f"; counts: full enumeration {status}"
        results.append(r)
    if "float" in tools:
        t = time.perf_counter()
        fq = pipeline.quality(grasp)
        fws = pipeline.grasp_wrench_set(grasp)
        r = ToolResult(stage, "float", quality=fq.quality, vertices=len(fws.vertices), facets=len(fws.normals),
                       seconds=time.perf_counter() - t)
        r.note = f"full enumeration quality {fws.quality:.12g}"
        r._alt_quality = fws.quality  # type: ignore[attr-defined]
        results.append(r)
    if "qhull" in tools:
        t = time.perf_counter()
        try:
            float_sets = [pipeline.contact_wrenches(grasp, i) for i in range(n)]
            pts = explicit_minkowski_sum(float_sets)
            verts, nf, eq = qhull_hull(pts)
            qv = 0.0 if eq is None else max(0.0, float(np.min(-eq[:, -1])))
            r = ToolResult(stage, "qhull", quality=qv, vertices=None if eq is None else len(verts), facets=nf,
                           note=f"{len(pts)} sum points" + ("; flat" if eq is None else ""))
        except Exception as e:  # noqa: BLE001
            r = ToolResult(stage, "qhull", status="error", note=str(e).splitlines()[0][:120])
        r.seconds = time.perf_counter() - t
        results.append(r)
    wanted = [tool for tool in ("lrs", "cddlib") if tool in tools]
    if wanted:
        size = math.prod(len(s) for s in exact_sets)
        points = _exact_sum(exact_sets) if size <= MAX_EXPLICIT_SUM and size else None
        for tool in wanted:
            if points is None:
                res = ToolResult(stage, tool, status="skipped", exact_tool=True,
                                 note=f"explicit sum of {size} points too large")
                results.append(res)
                continue
            res = _exact_tool_polytope(stage, tool, points, timeout)
            if res.status == "ok":
                facets = getattr(res, "_facet_rows", [])
                full = not getattr(res, "_equations", [])
                res.quality_squared = _quality_squared_from_facets(facets, 6) if full else Fraction(0)
                res.quality = _sqrt_fraction(res.quality_squared)
                res.note = "; ".join(x for x in (res.note, f"{len(points)} sum points") if x)
            results.append(res)
    # Compare every answer with the exact quality, and counts with the full exact enumeration.
    for r in results:
        if r.tool == "exact" or r.status != "ok":
            continue
        notes = [r.note] if r.note else []
        if r.exact_tool:
            diff = abs(r.quality_squared - q2)
            dist = float(diff / q2) if q2 else float(diff) / (scale * scale or 1.0)
            if diff and dist == 0:
                dist = 5e-324
        else:
            qs = [r.quality] + ([getattr(r, "_alt_quality")] if hasattr(r, "_alt_quality") else [])
            qref = ref_q.quality
            # At (numerically) zero quality there is no relative scale: measure against the
            # largest wrench coordinate, the scale tgq's own force-closure test uses.
            denom = qref if qref > 1e-9 * scale else (scale or 1.0)
            dist = max(abs(q - qref) / denom for q in qs)
        if ref_full is not None:
            for name, mine, theirs in (("vertices", r.vertices, ref_full["vertices"]), ("facets", r.facets, ref_full["facets"])):
                if mine is not None and mine != theirs:
                    notes.append(f"{mine} {name}, exact {theirs}")
                    if r.exact_tool:
                        dist = math.inf
        r.disagreement = dist
        r.note = "; ".join(notes)
    return results


def _gws_summary(grasp, exact):
    ws = pipeline.grasp_wrench_set(grasp, exact=exact)
    return {
        "vertices": len(ws.vertices),
        "facets": len(ws.normals),
        "quality_squared": ws.quality_squared_exact,
        "dimension": ws.dimension,
    }


def verify(grasp, *, tolerance: float = 1e-9, tools: Sequence[str] = TOOLS, timeout: float = 20.0) -> VerifyReport:
    """Run every requested tool on every stage of ``grasp`` and compare with tgq's exact answer.

    ``grasp`` is a ``tgq.Grasp``, a ``tgq-grasp/1`` dict or a file name. Stages: the fingertip
    force set of each finger, the object force set of each contact, and the grasp wrench set.
    For each stage and tool the report holds vertex and facet counts, the quality (wrench set),
    the time, and the largest relative disagreement with the exact answer. ``timeout`` caps
    each lrs and cddlib run and the exact full wrench-set enumeration.
    """
    unknown = [t for t in tools if t not in TOOLS]
    if unknown:
        raise _core.InvalidInputError(f"tools: expected names from {', '.join(TOOLS)}, got {unknown[0]!r}")
    source = str(grasp) if isinstance(grasp, (str, os.PathLike)) else ""
    g = _as_grasp(grasp)
    tools = tuple(tools)
    results: List[ToolResult] = []
    for i, finger in enumerate(g.fingers):
        results += _polytope_stage(f"fingertip {finger.name}", lambda exact, i=i: pipeline.fingertip_force_set(g, i, exact=exact),
                                   tools, timeout)
    for j, contact in enumerate(g.contacts):
        results += _polytope_stage(f"object {j} ({contact.finger})",
                                   lambda exact, j=j: pipeline.object_force_set(g, j, exact=exact), tools, timeout)
    results += _wrench_stage(g, tools, timeout)
    return VerifyReport(results=results, tolerance=float(tolerance), timeout=float(timeout), source=source)
