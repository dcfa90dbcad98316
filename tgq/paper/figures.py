"""The paper's figures 3, 4b and 8, drawn with matplotlib (Agg backend, PNG files).

Force sets are passed as objects with ``.vertices`` (m x 3, N) and ``.faces`` (vertex
index lists of the planar faces), as tgq's force-set objects provide, or as
``(vertices, faces)`` pairs. Each function writes a PNG and returns its path.
"""
from __future__ import annotations

import os
from typing import Optional, Sequence

import numpy as np

__all__ = ["fig3_force_sets", "fig4b_simplification", "fig8_histograms"]

_BLUE, _ORANGE, _GRAY = "#4c72b0", "#dd8452", "#7f7f7f"


def _figure(figsize):
    # A bare Figure (no pyplot) renders with Agg and leaves the caller's backend and
    # global figure list alone: figures are files, never windows.
    from matplotlib.figure import Figure

    return Figure(figsize=figsize)


def _polytope(obj):
    if hasattr(obj, "vertices"):
        v, f = obj.vertices, obj.faces
    else:
        v, f = obj
    v = np.asarray(v, dtype=float)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices: expected an m x 3 array, got shape {v.shape}")
    return v, [np.asarray(face, dtype=int) for face in f]


def _draw(ax, obj, color, alpha, label):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    v, faces = _polytope(obj)
    coll = Poly3DCollection([v[face] for face in faces], facecolor=color, alpha=alpha,
                            edgecolor="k", linewidth=0.6)
    # _limits sets every axis range explicitly; autoscaling on each added artist only
    # costs time and, from empty data limits, can overflow inside mplot3d.
    ax.set_autoscale_on(False)
    ax.add_collection3d(coll, autolim=False)
    ax.scatter(*v.T, color=color, s=10, depthshade=False)
    from matplotlib.patches import Patch

    return Patch(facecolor=color, edgecolor="k", alpha=max(alpha, 0.5), label=label)


def _limits(ax, *arrays):
    pts = np.vstack([a for a in arrays if len(a)])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre, half = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-9) * 1.05
    # Equal scales on all axes, or the force sets look sheared.
    for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
        setter(c - half, c + half)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("$f_x$ (N)")
    ax.set_ylabel("$f_y$ (N)")
    ax.set_zlabel("$f_z$ (N)")


def fig3_force_sets(fingertip, cut, path, *, cone_edges: Optional[np.ndarray] = None,
                    title: str = "Fingertip force set and its cut by the friction cone") -> str:
    """Fig. 3: a fingertip force set (translucent) and the part inside the friction cone.

    ``cone_edges`` (k x 3 directions, optional) draws the pyramid's edge rays from the
    origin, scaled to the plot.
    """
    fig = _figure((7, 6.5))
    ax = fig.add_subplot(projection="3d")
    v_tip, _ = _polytope(fingertip)
    v_cut, _ = _polytope(cut)
    handles = [
        _draw(ax, fingertip, _BLUE, 0.15, f"fingertip force set ({len(v_tip)} vertices)"),
        _draw(ax, cut, _ORANGE, 0.55, f"inside the friction cone ({len(v_cut)} vertices)"),
    ]
    if cone_edges is not None:
        edges = np.asarray(cone_edges, dtype=float)
        reach = np.abs(v_tip).max()
        for k, e in enumerate(edges):
            seg = np.vstack([np.zeros(3), e / np.linalg.norm(e) * reach])
            line, = ax.plot(*seg.T, color=_GRAY, linestyle="--", linewidth=1,
                            label="friction cone edges" if k == 0 else None)
            if k == 0:
                handles.append(line)
    # The origin (zero fingertip force) is the cone's apex; without a marker the eye has
    # no reference for where the cut starts.
    handles.append(ax.scatter([0], [0], [0], color="k", marker="x", s=40, depthshade=False,
                              label="zero force (cone apex)"))
    _limits(ax, v_tip, np.zeros((1, 3)))
    ax.set_title(title)
    ax.legend(handles=handles, loc="upper left")
    return _save(fig, path)


def fig4b_simplification(before, after, path, *,
                         title: str = "Object force set simplification") -> str:
    """Fig. 4b: an object force set before and after mesh simplification, side by side,
    on equal axes, with the vertex counts in the panel titles."""
    fig = _figure((12, 5.8))
    v_before, _ = _polytope(before)
    v_after, _ = _polytope(after)
    for k, (obj, v, name, color) in enumerate(((before, v_before, "original", _BLUE),
                                               (after, v_after, "simplified", _ORANGE))):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        _draw(ax, obj, color, 0.35, name)
        _limits(ax, v_before, v_after)
        ax.set_title(f"{name}: {len(v)} vertices")
    fig.suptitle(title)
    # Leave the top strip to the suptitle, or it runs into the panel titles.
    return _save(fig, path, rect=(0, 0, 1, 0.95))


def fig8_histograms(q_2n: Sequence[float], q_np1: Sequence[float], baseline_2n: float, path, *,
                    bins: int = 30,
                    title: str = "Monte Carlo grasp quality, two-finger grasp") -> str:
    """Fig. 8: histograms of the 2N and N+1 two-finger Monte Carlo qualities.

    The 2N baseline quality is a vertical line; N+1 designs above it are shaded gray
    (their count is in the legend). Both histograms share bin edges, and the baseline is
    one of the edges, so a bar is either wholly above or wholly below it.
    """
    a = np.asarray(q_2n, dtype=float)
    b = np.asarray(q_np1, dtype=float)
    a, b = a[np.isfinite(a)], b[np.isfinite(b)]
    both = np.concatenate([a, b, [baseline_2n]])
    lo, hi = both.min(), both.max()
    width = (hi - lo) / bins if hi > lo else 1.0
    # Edges on a grid through the baseline value.
    first = baseline_2n - np.ceil((baseline_2n - lo) / width) * width
    edges = np.arange(first, hi + width * 1.0001, width)
    if len(edges) < 2:
        edges = np.array([first, first + width])

    fig = _figure((8, 6.4))
    ax_a = fig.add_subplot(2, 1, 1)
    ax_b = fig.add_subplot(2, 1, 2, sharex=ax_a)
    # Two stacked panels on one x axis: overlaid histograms would hide the shaded bars.
    ax_a.hist(a, bins=edges, color=_BLUE, edgecolor="k", linewidth=0.5,
              label=f"2N ({a.size} designs)")
    above = b > baseline_2n
    ax_b.hist(b[~above], bins=edges, color=_ORANGE, edgecolor="k", linewidth=0.5,
              label=f"N+1, at or below ({int((~above).sum())} of {b.size})")
    ax_b.hist(b[above], bins=edges, color=_GRAY, edgecolor="k", linewidth=0.5,
              label=f"N+1, above ({int(above.sum())} of {b.size})")
    for ax in (ax_a, ax_b):
        ax.axvline(baseline_2n, color="k", linestyle="--", linewidth=1.5,
                   label=f"2N baseline ({baseline_2n:.4g} N)")
        ax.set_ylabel("number of designs")
        ax.legend(loc="upper right", framealpha=0.9)
        ax.grid(axis="y", alpha=0.3)
    ax_b.set_xlabel("grasp quality (N)")
    ax_a.tick_params(labelbottom=False)
    ax_a.set_title(title)
    return _save(fig, path)


def fig_optimization(curves, path, *, title="tgq optimize against the Monte Carlo study") -> str:
    """Best quality against evaluations, one panel per case: the optimiser's best so far and
    the Monte Carlo study's best so far over its designs, with the study's best of all as a
    line. ``curves``: case -> (optimizer history, Monte Carlo qualities in index order)."""
    n = len(curves)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = _figure((5.2 * cols, 3.6 * rows))
    for k, (case, (history, mc)) in enumerate(curves.items()):
        ax = fig.add_subplot(rows, cols, k + 1)
        h = np.asarray(history, dtype=float)
        q = np.asarray(mc, dtype=float)
        running = np.fmax.accumulate(np.where(np.isfinite(q), q, -np.inf)) if q.size else q
        x_h = np.arange(1, h.size + 1)
        ax.plot(x_h, h, color=_ORANGE, linewidth=2, label=f"tgq optimize ({h[-1]:.3g} N)")
        if q.size:
            ax.plot(np.arange(1, q.size + 1), running, color=_BLUE, linewidth=1.5,
                    label=f"Monte Carlo, best so far ({q.size} designs)")
            ax.axhline(np.nanmax(q), color="k", linestyle="--", linewidth=1,
                       label=f"Monte Carlo best ({np.nanmax(q):.3g} N)")
        ax.set_xscale("log")
        ax.set_xlabel("quality evaluations (designs)")
        ax.set_ylabel("best grasp quality (N)")
        ax.set_title(case)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8, framealpha=0.9)
    fig.suptitle(title)
    return _save(fig, path, rect=(0, 0, 1, 0.96))


def _save(fig, path, rect=None) -> str:
    path = os.fspath(path)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=110)
    return path
