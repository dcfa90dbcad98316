"""Every number the paper publishes that tgq's reproduction is compared with, in one place.

Inouye, Kutch & Valero-Cuevas, IEEE T-RO 28(4), 2012 (the text and tables as transcribed in
the project's setup notes). ``tgq paper``'s report (:mod:`tgq.paper.reproduce`) takes every
paper number it prints from here; the grasps' design values are in :mod:`tgq.paper.baselines`.
"""
from __future__ import annotations

#: Table I, baseline qualities (N), keyed by (design, fingers).
PAPER_TABLE1 = {("2N", 2): 2.59, ("N+1", 2): 1.71, ("2N", 3): 8.66, ("N+1", 3): 5.60}
#: Table IV prints the N+1 two-finger baseline with one more digit.
PAPER_NP1_2FINGER_BASELINE = 1.709
#: Table II: mean and SD seconds per Monte Carlo evaluation (object force sets simplified to
#: 12 vertices; MATLAB + Qhull/LRS/QSlim binaries on a 2 x 2.66 GHz Xeon), keyed as Table I.
PAPER_TABLE2_SECONDS = {
    ("2N", 2): (1.46, 0.30),
    ("N+1", 2): (1.29, 0.42),
    ("2N", 3): (9.79, 1.98),
    ("N+1", 3): (9.77, 2.66),
}
#: Unsimplified vs simplified baseline times (s) quoted in Section III-B.
PAPER_SIMPLIFICATION_SECONDS = {("N+1", 3): (23.7, 12.7), ("2N", 3): (39.9, 9.10)}
PAPER_SIMPLIFIED_VERTICES = 12
PAPER_SIMPLIFICATION_MAX_ERROR = 0.02
#: Table III: significant elasticities of the N+1 two-finger quality (stepwise regression),
#: keyed by parameter_names("N+1"); all other parameters were not significant.
PAPER_TABLE3 = {
    "link2": -0.436,
    "link1": -0.333,
    "link3": -0.290,
    "tension1": 0.995,
    "arm1,1": 1.01,
    "arm1,5": -0.593,
    "arm2,5": 0.553,
    "arm2,4": 0.272,
    "arm1,4": -0.259,
    "arm2,3": 0.159,
    "arm1,3": -0.143,
}
#: 95 % confidence intervals of Table III ("tension1" is printed (0.265, 1.03), almost surely
#: a typo for about (0.965, 1.03)).
PAPER_TABLE3_CI = {
    "link2": (-0.466, -0.406),
    "link1": (-0.363, -0.302),
    "link3": (-0.320, -0.260),
    "tension1": (0.265, 1.03),
    "arm1,1": (0.975, 1.04),
    "arm1,5": (-0.623, -0.564),
    "arm2,5": (0.522, 0.583),
    "arm2,4": (0.243, 0.302),
    "arm1,4": (-0.289, -0.228),
    "arm2,3": (0.128, 0.190),
    "arm1,3": (-0.174, -0.112),
}
PAPER_TABLE3_R2 = 0.930
#: Table IV (N+1, two fingers): parameter -> (relative change, quality, actual increase).
PAPER_TABLE4 = {
    "arm1,1": (+0.10, 1.880, 0.100),
    "arm1,5": (-0.10, 1.812, 0.0603),
    "arm2,5": (+0.10, 1.809, 0.0588),
    "arm2,4": (+0.10, 1.756, 0.0279),
    "arm1,4": (-0.10, 1.758, 0.0286),
    "arm2,3": (+0.10, 1.733, 0.0140),
    "arm1,3": (-0.10, 1.734, 0.0147),
}
#: Monte Carlo study: designs per case, uniform perturbation range, N+1 two-finger designs
#: that beat the 2N two-finger baseline, and the best of them (N).
PAPER_MC_ITERATIONS = 1000
PAPER_MC_RANGE = (0.8, 1.2)
PAPER_NP1_BEATING_2N = 19
PAPER_NP1_BEST_QUALITY = 3.31
#: The best N+1 two-finger Monte Carlo design, relative to the baseline (Section III-B).
PAPER_NP1_BEST_RELATIVE = {"tension1": 0.15, "arm1,1": 0.16}
#: The two-finger 2N and N+1 Monte Carlo qualities have different means, p below this.
PAPER_MEANS_DIFFER_P = 1e-5
#: Convergence criterion: running mean and coefficient of variation change by less than
#: ``tolerance`` over the last ``tail`` of the designs.
PAPER_MC_CONVERGENCE = {"tolerance": 0.02, "tail": 0.2}
#: Stepwise regression: a predictor enters below this p-value.
PAPER_STEPWISE_P_ENTER = 0.05
#: The interval Table III most likely means for tension 1 (it prints PAPER_TABLE3_CI's).
PAPER_TABLE3_CI_INTENDED = {"tension1": (0.965, 1.03)}
#: What the paper's times (Table II, Section III-B) were measured on.
PAPER_MACHINE = "MATLAB R2010a calling Qhull, LRS and QSlim binaries on a 2 x 2.66 GHz Xeon"
