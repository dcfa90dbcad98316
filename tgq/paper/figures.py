"""The paper's figures 3, 4b and 8, drawn with matplotlib (Agg backend, PNG files).

Force sets are passed as objects with ``.vertices`` (m x 3, N) and ``.faces`` (vertex
index lists of the planar faces), as tgq's force-set objects provide, or as
``(vertices, faces)`` pairs. Each function writes a PNG and returns its path.
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ..plot import BLUE, GRAY, ORANGE, draw_polytope, new_figure, polytope_arrays, save_png, set_equal_limits

__all__ = ["fig3_force_sets", "fig4b_simplification", "fig8_histograms", "fig_optimization"]


def fig3_force_sets(fingertip, cut, path, *, cone_edges: Optional[np.ndarray] = None,
                    title: str = "Fingertip force set and its cut by the friction cone") -> str:
    """Fig. 3: a fingertip force set (translucent) and the part inside the friction cone.

    ``cone_edges`` (k x 3 directions, optional) draws the pyramid's edge rays from the
    origin, scaled to the plot.
    """
    fig = new_figure((7, 6.5))
    ax = fig.add_subplot(projection="3d")
    v_tip, _ = polytope_arrays(fingertip)
    v_cut, _ = polytope_arrays(cut)
    handles = [
        draw_polytope(ax, fingertip, BLUE, 0.15, f"fingertip force set ({len(v_tip)} vertices)"),
        draw_polytope(ax, cut, ORANGE, 0.55, f"inside the friction cone ({len(v_cut)} vertices)"),
    ]
    if cone_edges is not None:
        edges = np.asarray(cone_edges, dtype=float)
        reach = np.abs(v_tip).max()
        for k, e in enumerate(edges):
            seg = np.vstack([np.zeros(3), e / np.linalg.norm(e) * reach])
            line, = ax.plot(*seg.T, color=GRAY, linestyle="--", linewidth=1,
                            label="friction cone edges" if k == 0 else None)
            if k == 0:
                handles.append(line)
    # The origin (zero fingertip force) is the cone's apex; without a marker the eye has
    # no reference for where the cut starts.
    handles.append(ax.scatter([0], [0], [0], color="k", marker="x", s=40, depthshade=False,
                              label="zero force (cone apex)"))
    set_equal_limits(ax, v_tip, np.zeros((1, 3)))
    ax.set_title(title)
    ax.legend(handles=handles, loc="upper left")
    # Fixed margins: tight_layout measured the 3-D axes by drawing them (a third of this
    # figure's CPU), and the figures are drawn while the optimisation workers run.
    fig.subplots_adjust(left=0.0, right=1.0, bottom=0.03, top=0.94)
    return save_png(fig, path, tight=False)


def fig4b_simplification(before, after, path, *,
                         title: str = "Object force set simplification") -> str:
    """Fig. 4b: an object force set before and after mesh simplification, side by side,
    on equal axes, with the vertex counts in the panel titles."""
    fig = new_figure((12, 5.8))
    v_before, _ = polytope_arrays(before)
    v_after, _ = polytope_arrays(after)
    for k, (obj, v, name, color) in enumerate(((before, v_before, "original", BLUE),
                                               (after, v_after, "simplified", ORANGE))):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        draw_polytope(ax, obj, color, 0.35, name)
        set_equal_limits(ax, v_before, v_after)
        ax.set_title(f"{name}: {len(v)} vertices")
    fig.suptitle(title)
    # Fixed margins (as in fig3_force_sets), with the top strip left to the suptitle, or
    # it runs into the panel titles.
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.06, top=0.86, wspace=0.08)
    return save_png(fig, path, tight=False)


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

    fig = new_figure((8, 6.4))
    ax_a = fig.add_subplot(2, 1, 1)
    ax_b = fig.add_subplot(2, 1, 2, sharex=ax_a)
    # Two stacked panels on one x axis: overlaid histograms would hide the shaded bars.
    ax_a.hist(a, bins=edges, color=BLUE, edgecolor="k", linewidth=0.5,
              label=f"2N ({a.size} designs)")
    above = b > baseline_2n
    ax_b.hist(b[~above], bins=edges, color=ORANGE, edgecolor="k", linewidth=0.5,
              label=f"N+1, at or below ({int((~above).sum())} of {b.size})")
    ax_b.hist(b[above], bins=edges, color=GRAY, edgecolor="k", linewidth=0.5,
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
    # Margins in inches, fixed (as in fig_optimization): tight_layout drew the figure once
    # more to measure it.
    w, h = fig.get_size_inches()
    fig.subplots_adjust(left=0.8 / w, right=1 - 0.2 / w, bottom=0.6 / h, top=1 - 0.45 / h, hspace=0.08)
    return save_png(fig, path, tight=False)


def fig_optimization(curves, path, *, title="tgq optimize against the Monte Carlo study") -> str:
    """Best quality against evaluations, one panel per case: the optimiser's best so far and
    the Monte Carlo study's best so far over its designs, with the study's best of all as a
    line. ``curves``: case -> (optimizer history, Monte Carlo qualities in index order)."""
    from matplotlib.ticker import NullLocator

    n = len(curves)
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig = new_figure((5.2 * cols, 3.6 * rows))
    for k, (case, (history, mc)) in enumerate(curves.items()):
        ax = fig.add_subplot(rows, cols, k + 1)
        h = np.asarray(history, dtype=float)
        q = np.asarray(mc, dtype=float)
        running = np.fmax.accumulate(np.where(np.isfinite(q), q, -np.inf)) if q.size else q
        x_h = np.arange(1, h.size + 1)
        ax.plot(x_h, h, color=ORANGE, linewidth=2, label=f"tgq optimize ({h[-1]:.3g} N)")
        if q.size:
            ax.plot(np.arange(1, q.size + 1), running, color=BLUE, linewidth=1.5,
                    label=f"Monte Carlo, best so far ({q.size} designs)")
            ax.axhline(np.nanmax(q), color="k", linestyle="--", linewidth=1,
                       label=f"Monte Carlo best ({np.nanmax(q):.3g} N)")
        ax.set_xscale("log")
        # Minor ticks on a log axis were half the figure's drawing time, and the grid and
        # the decades say enough.
        ax.xaxis.set_minor_locator(NullLocator())
        ax.set_xlabel("quality evaluations (designs)")
        ax.set_ylabel("best grasp quality (N)")
        ax.set_title(case)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8, framealpha=0.9)
    fig.suptitle(title)
    # Margins in inches, fixed: tight_layout drew the figure once more to measure it (40 %
    # of the drawing time); the panels here all have the same labels.
    w, h = fig.get_size_inches()
    left, right, bottom, top, gap_w, gap_h = 0.85, 0.15, 0.6, 0.85, 1.05, 1.0
    panel_w = (w - left - right - (cols - 1) * gap_w) / cols
    panel_h = (h - bottom - top - (rows - 1) * gap_h) / rows
    fig.subplots_adjust(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                        wspace=gap_w / panel_w, hspace=gap_h / panel_h)
    return save_png(fig, path, tight=False)
