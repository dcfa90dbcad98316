"""Stepwise regression: known elasticities come back, noise predictors stay out."""
import numpy as np
import pytest
import statsmodels.api as sm

from tgq.paper.regression import normalized_stepwise, stepwise

NAMES = [f"p{j}" for j in range(10)]
TRUE = {"p0": 1.0, "p1": -0.6, "p2": 0.3, "p3": 0.15}


def synthetic(n=1000, sd=0.01, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.8, 1.2, (n, len(NAMES)))
    b = np.array([TRUE.get(k, 0.0) for k in NAMES])
    y = 1 + (x - 1) @ b + rng.normal(0, sd, n)
    return x, y


def test_recovers_known_elasticities_and_excludes_noise():
    x, y = synthetic()
    fit = stepwise(x, y, NAMES)
    assert set(fit.selected) == set(TRUE)
    # Strongest effect enters first, as forward selection by smallest p-value must.
    assert fit.selected[0] == "p0"
    for name, b in TRUE.items():
        lo, hi = fit.conf_int[name]
        assert lo < b < hi and hi - lo < 0.02
        assert fit.coefficients[name] == pytest.approx(b, abs=0.01)
        assert fit.pvalues[name] < 1e-10
    assert fit.coefficient("p7") is None
    with pytest.raises(KeyError):
        fit.coefficient("nope")


def test_r2_ci_and_pvalues_equal_statsmodels_on_the_selected_model():
    x, y = synthetic(n=300, sd=0.05, seed=1)
    fit = stepwise(x, y, NAMES)
    cols = [NAMES.index(k) for k in fit.selected]
    ref = sm.OLS(y, sm.add_constant(x[:, cols])).fit()
    assert fit.r2 == pytest.approx(ref.rsquared, rel=1e-12)
    assert fit.intercept == pytest.approx(ref.params[0], rel=1e-12)
    for k, name in enumerate(fit.selected):
        assert fit.coefficients[name] == pytest.approx(ref.params[k + 1], rel=1e-12)
        assert fit.pvalues[name] == pytest.approx(ref.pvalues[k + 1], rel=1e-9)
        assert fit.conf_int[name] == pytest.approx(tuple(ref.conf_int()[k + 1]), rel=1e-12)
    # Every excluded predictor would enter with p >= 0.05.
    for j, name in enumerate(NAMES):
        if name not in fit.selected:
            p = sm.OLS(y, sm.add_constant(x[:, cols + [j]])).fit().pvalues[-1]
            assert p >= 0.05


def test_normalisation_makes_coefficients_elasticities():
    x, y = synthetic(sd=0.005, seed=2)
    baseline = np.linspace(0.005, 500, len(NAMES))  # units from metres to newtons
    fit = normalized_stepwise(x * baseline, 1.7 * y, NAMES, baseline)
    for name, b in TRUE.items():
        # y has mean ~1 already, so the coefficients come back up to that mean's factor.
        assert fit.coefficients[name] == pytest.approx(b / y.mean(), rel=0.02)
    # Failed designs (NaN) are dropped, not propagated.
    q = 1.7 * y
    q[:5] = np.nan
    assert normalized_stepwise(x * baseline, q, NAMES, baseline).nobs == len(y) - 5


def test_a_predictor_made_redundant_by_later_entries_is_removed():
    rng = np.random.default_rng(3)
    n = 400
    a, b = rng.normal(size=n), rng.normal(size=n)
    # s tracks a + b, so it best explains y on its own and enters first; once a and b are
    # both in, s adds nothing and must leave again.
    s = a + b + rng.normal(0, 0.3, n)
    y = a + b + rng.normal(0, 0.1, n)
    fit = stepwise(np.c_[s, a, b], y, ["s", "a", "b"])
    assert fit.steps[0] == ("enter", "s", pytest.approx(fit.steps[0][2]))
    assert ("remove", "s") in [(k, name) for k, name, _ in fit.steps]
    assert sorted(fit.selected) == ["a", "b"]


def test_empty_model_when_nothing_matters():
    rng = np.random.default_rng(4)
    x = rng.uniform(0.8, 1.2, (200, 3))
    y = 1 + rng.normal(0, 0.01, 200)  # the response ignores x
    fit = stepwise(x, y, ["a", "b", "c"], p_enter=1e-6, p_remove=1e-5)
    assert fit.selected == [] and fit.r2 == 0.0
    assert fit.intercept == pytest.approx(y.mean())


def test_bad_input_is_rejected():
    x, y = synthetic(n=50)
    with pytest.raises(ValueError, match="shape"):
        stepwise(x[:, :3], y, NAMES)
    with pytest.raises(ValueError, match="p_enter"):
        stepwise(x, y, NAMES, p_enter=0.2, p_remove=0.1)
    y[3] = np.nan
    with pytest.raises(ValueError, match="finite"):
        stepwise(x, y, NAMES)
