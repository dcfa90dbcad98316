"""``tgq plot``: one contact of a grasp, drawn in force space (matplotlib, Agg, PNG).

The picture shows, in the object frame and in newtons: the finger's fingertip force set, the
part of it inside the friction pyramid (the contact's object force set), the pyramid's edge
rays from the origin, and the contact's wrenches that span the grasp's binding facet (the facet of
the grasp wrench set nearest the origin, which sets the quality), drawn as their force parts.
It is meant for looking at an imported finger instead of reading vertex lists.
"""
from __future__ import annotations

import os
from typing import Optional

import numpy as np

from . import pipeline

__all__ = ["plot_contact"]

_RED = "#c44e52"
BLUE, ORANGE, GRAY = "#4c72b0", "#dd8452", "#7f7f7f"


def new_figure(figsize):
    # A bare Figure (no pyplot) renders with Agg and leaves the caller's backend and
    # global figure list alone: figures are files, never windows.
    from matplotlib.figure import Figure

    return Figure(figsize=figsize)


def polytope_arrays(obj):
    if hasattr(obj, "vertices"):
        v, f = obj.vertices, obj.faces
    else:
        v, f = obj
    v = np.asarray(v, dtype=float)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices: expected an m x 3 array, got shape {v.shape}")
    return v, [np.asarray(face, dtype=int) for face in f]


def draw_polytope(ax, obj, color, alpha, label):
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    v, faces = polytope_arrays(obj)
    coll = Poly3DCollection([v[face] for face in faces], facecolor=color, alpha=alpha,
                            edgecolor="k", linewidth=0.6)
    # set_equal_limits sets every axis range explicitly; autoscaling on each added artist only
    # costs time and, from empty data limits, can overflow inside mplot3d.
    ax.set_autoscale_on(False)
    ax.add_collection3d(coll, autolim=False)
    ax.scatter(*v.T, color=color, s=10, depthshade=False)
    from matplotlib.patches import Patch

    return Patch(facecolor=color, edgecolor="k", alpha=max(alpha, 0.5), label=label)


def set_equal_limits(ax, *arrays):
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




def plot_contact(grasp, contact, path, *, quality=None, title: Optional[str] = None) -> str:
    """Draw contact ``contact`` (an index or its finger's name) of ``grasp`` into a PNG and return the path written
    (``png_path(path)``: ``.png`` is appended when ``path`` does not end in it).

    ``quality``: a ``tgq.QualityResult`` of this grasp to take the binding facet from
    (computed when omitted). A grasp without force closure has no binding facet; the title
    says so and no wrenches are marked.
    """
    c = pipeline.contact_index(grasp, contact)
    finger = grasp.contacts[c].finger
    tip = pipeline.fingertip_force_set(grasp, finger)
    cut = pipeline.object_force_set(grasp, c)
    cone = pipeline.friction_cone(grasp, c)
    r = quality if quality is not None else pipeline.quality(grasp)

    fig = new_figure((7.5, 7))
    # Draw in the order added (sets, pyramid, then markers): mplot3d's depth sorting would
    # otherwise hide the binding wrenches, which lie on the sets' surfaces, behind the faces.
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    v_tip = np.asarray(tip.vertices, dtype=float)
    v_cut = np.asarray(cut.vertices, dtype=float)
    handles = []
    # Sets of dimension < 3 have no faces to shade; their points still show.
    for obj, v, color, alpha, what in ((tip, v_tip, BLUE, 0.12, "fingertip force set"),
                                       (cut, v_cut, ORANGE, 0.5, "inside the friction pyramid")):
        if len(obj.faces):
            handles.append(draw_polytope(ax, obj, color, alpha, f"{what} ({len(v)} vertices)"))
        elif len(v):
            handles.append(ax.scatter(*v.T, color=color, s=12, label=f"{what} ({len(v)} points, flat)"))
    reach = float(np.abs(v_tip).max()) if len(v_tip) else 1.0
    for k, e in enumerate(np.asarray(cone, dtype=float)):
        seg = np.vstack([np.zeros(3), e / np.linalg.norm(e) * reach])
        line, = ax.plot(*seg.T, color=GRAY, linestyle="--", linewidth=1,
                        label=f"friction pyramid ({len(cone)} edges)" if k == 0 else None)
        if k == 0:
            handles.append(line)

    # Each of the binding facet's support points is a Minkowski-sum point: one wrench index
    # per contact. This contact's share of the facet is the set of its indices.
    binding = [int(point[c]) for point in r.binding_support] if r.force_closure else []
    if binding:
        w = pipeline.contact_wrenches(grasp, c)
        f = w[sorted(set(binding)), :3]
        handles.append(ax.scatter(*f.T, color=_RED, marker="*", s=140, depthshade=False, edgecolor="k",
                                  label=f"on the binding facet ({len(set(binding))} wrenches)"))
    handles.append(ax.scatter([0], [0], [0], color="k", marker="x", s=40, depthshade=False, label="zero force"))
    set_equal_limits(ax, v_tip if len(v_tip) else np.zeros((1, 3)), np.zeros((1, 3)))
    status = (f"quality {r.quality:.4g} N" if r.force_closure else "no force closure (quality 0)")
    ax.set_title(title or f"contact {c} (finger {finger!r}): {status}")
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    return save_png(fig, path)


def png_path(path, field: str = "path") -> str:
    """The file a figure asked for at ``path`` is written to: ``path`` itself when it ends in
    ``.png`` (any case), else ``path`` with ``.png`` appended. A directory is refused
    (``InvalidInputError`` naming ``field``), so the path returned is always the file written."""
    from . import _core

    path = os.fspath(path)
    if not path.lower().endswith(".png"):
        path += ".png"
    if os.path.isdir(path):
        raise _core.InvalidInputError(f"{field}: expected a PNG file to write, got the directory {path!r}")
    return path


def save_png(fig, path, rect=None, tight: bool = True) -> str:
    """Write ``fig`` as a PNG to ``png_path(path)`` (directories made as needed), laid out
    tightly within ``rect`` unless ``tight`` is False (the figure's own margins then stand),
    and return that path. A file that cannot be written raises ``OSError``."""
    path = png_path(path)
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    if tight:
        fig.tight_layout(rect=rect)
    fig.savefig(path, dpi=110, format="png")
    return path
