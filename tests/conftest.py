"""Hypothesis profiles, chosen by the environment variable TGQ_HYPOTHESIS_PROFILE.

- ``ci`` (the default, and what scripts/test.sh runs): derandomized, so every run tries the
  same examples and a failure in CI fails the same way on a laptop; no example database, so
  nothing left over from an earlier run changes what is tried.
- ``explore``: a randomized search with ten times the examples (``strategies.examples(n)``
  scales the tests that set their own count), keeping a local example database so a failure
  found once is replayed first next time. Run it with

      TGQ_HYPOTHESIS_PROFILE=explore python3 -P -m pytest -q tests -k "scale or symmetr or hostile"

  and rerun a failure exactly with the ``--hypothesis-seed=N`` the report header prints.
"""
from __future__ import annotations

import os
import random

import pytest
from hypothesis import settings

PROFILE = os.environ.get("TGQ_HYPOTHESIS_PROFILE", "ci")

settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.register_profile("explore", derandomize=False, max_examples=1000, print_blob=True)
settings.load_profile(PROFILE)


@pytest.hookimpl(tryfirst=True)  # before Hypothesis' plugin reads the option
def pytest_configure(config):
    # A randomized run gets one seed for the whole session, chosen here so it can be printed
    # (and passed back with --hypothesis-seed to repeat the run).
    if PROFILE != "ci" and config.getoption("hypothesis_seed", None) is None:
        config.option.hypothesis_seed = random.SystemRandom().randrange(2**32)


def pytest_report_header(config):
    if PROFILE == "ci":
        return ("hypothesis: profile ci, derandomized (every test's seed is fixed by its name; "
                "a failure prints @reproduce_failure)")
    return (f"hypothesis: profile {PROFILE}, randomized, --hypothesis-seed="
            f"{config.getoption('hypothesis_seed', None)}")
