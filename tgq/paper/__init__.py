"""The paper study: Inouye, Kutch & Valero-Cuevas (IEEE T-RO 28(4), 2012) reproduced with tgq.

The library (``tgq``) never imports this package; it uses the library. ``tgq.paper`` itself
holds the paper's baseline grasps and design parameters (``baselines``); the study's
modules are imported by name: ``montecarlo`` (the Monte Carlo designs), ``regression``
(Table III), ``oat`` (Table IV), ``figures`` and ``reproduce`` (``tgq paper``).
"""
from __future__ import annotations

from .baselines import (
    BASELINE_ARM,
    BASELINE_CONE_EDGES,
    BASELINE_FRICTION,
    BASELINE_LINK,
    BASELINE_POSTURE,
    BASELINE_RADIUS,
    BASELINE_TENSION_SUM,
    DESIGNS,
    FINGER_COUNTS,
    LITERAL_GAMMA,
    PAPER_MC_ITERATIONS,
    PAPER_MC_RANGE,
    PAPER_NP1_2FINGER_BASELINE,
    PAPER_NP1_BEATING_2N,
    PAPER_NP1_BEST_QUALITY,
    PAPER_SIMPLIFICATION_MAX_ERROR,
    PAPER_SIMPLIFICATION_SECONDS,
    PAPER_SIMPLIFIED_VERTICES,
    PAPER_TABLE1,
    PAPER_TABLE2_SECONDS,
    PAPER_TABLE3,
    PAPER_TABLE3_CI,
    PAPER_TABLE3_R2,
    PAPER_TABLE4,
    POSTURE_NAMES,
    RECONSTRUCTED_GAMMA,
    PaperDesign,
    baseline,
    baseline_parameters,
    grasp_dict,
    parameter_names,
    routing_pattern,
    sensitivity,
    to_toml,
    write_baselines,
)
