"""The paper study: Inouye, Kutch & Valero-Cuevas (IEEE T-RO 28(4), 2012) reproduced with tgq.

The library (``tgq``) never imports this package; it uses the library. ``tgq.paper`` itself
holds the paper's baseline grasps and design parameters (``baselines``) and every number the
paper publishes (``published``), and its design families as search spaces of ``tgq optimize``
(``design``, ``PaperDesign``); the study's modules are imported by name: ``montecarlo``
(the Monte Carlo designs), ``regression`` (Table III), ``oat`` (Table IV), ``figures`` and
``reproduce`` (``tgq paper``).
"""
from __future__ import annotations

from ..grasp_io import to_toml  # the study's files in TOML: tgq.paper.to_toml is the library's writer
from .published import (
    PAPER_MACHINE,
    PAPER_MC_CONVERGENCE,
    PAPER_MC_ITERATIONS,
    PAPER_MC_RANGE,
    PAPER_MEANS_DIFFER_P,
    PAPER_NP1_2FINGER_BASELINE,
    PAPER_NP1_BEATING_2N,
    PAPER_NP1_BEST_QUALITY,
    PAPER_NP1_BEST_RELATIVE,
    PAPER_SIMPLIFICATION_MAX_ERROR,
    PAPER_SIMPLIFICATION_SECONDS,
    PAPER_SIMPLIFIED_VERTICES,
    PAPER_STEPWISE_P_ENTER,
    PAPER_TABLE1,
    PAPER_TABLE2_SECONDS,
    PAPER_TABLE3,
    PAPER_TABLE3_CI,
    PAPER_TABLE3_CI_INTENDED,
    PAPER_TABLE3_R2,
    PAPER_TABLE4,
)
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
    POSTURE_NAMES,
    RECONSTRUCTED_GAMMA,
    baseline,
    baseline_parameters,
    grasp_dict,
    parameter_names,
    routing_pattern,
    sensitivity,
    write_baselines,
)
from .design import PaperDesign

__all__ = [
    "baseline",
    "BASELINE_ARM",
    "BASELINE_CONE_EDGES",
    "BASELINE_FRICTION",
    "BASELINE_LINK",
    "baseline_parameters",
    "BASELINE_POSTURE",
    "BASELINE_RADIUS",
    "BASELINE_TENSION_SUM",
    "DESIGNS",
    "FINGER_COUNTS",
    "grasp_dict",
    "LITERAL_GAMMA",
    "PAPER_MACHINE",
    "PAPER_MC_CONVERGENCE",
    "PAPER_MC_ITERATIONS",
    "PAPER_MC_RANGE",
    "PAPER_MEANS_DIFFER_P",
    "PAPER_NP1_2FINGER_BASELINE",
    "PAPER_NP1_BEATING_2N",
    "PAPER_NP1_BEST_QUALITY",
    "PAPER_NP1_BEST_RELATIVE",
    "PAPER_SIMPLIFICATION_MAX_ERROR",
    "PAPER_SIMPLIFICATION_SECONDS",
    "PAPER_SIMPLIFIED_VERTICES",
    "PAPER_STEPWISE_P_ENTER",
    "PAPER_TABLE1",
    "PAPER_TABLE2_SECONDS",
    "PAPER_TABLE3",
    "PAPER_TABLE3_CI",
    "PAPER_TABLE3_CI_INTENDED",
    "PAPER_TABLE3_R2",
    "PAPER_TABLE4",
    "PaperDesign",
    "parameter_names",
    "POSTURE_NAMES",
    "RECONSTRUCTED_GAMMA",
    "routing_pattern",
    "sensitivity",
    "to_toml",
    "write_baselines",
]
