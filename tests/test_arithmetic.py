"""The number types at the Python boundary: ``tgq.Arithmetic`` and exact results as Fractions.

Every exact number the core returns (``value_squared``, ``exact_vertices``,
``exact_wrenches``, ``volume_exact``, ``quality_squared_exact``) arrives as a
``fractions.Fraction`` (one caster, cpp/bindings/rational.hpp), or None when the
computation had none; the arithmetic argument takes the enum or its spelling.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

import tgq
import tgq.paper as paper
from tgq import _core


@pytest.fixture(scope="module")
def grasp():
    return paper.baseline("N+1", 2)


def test_every_exact_result_is_a_fraction(grasp):
    E = tgq.Arithmetic.EXACT
    q = _core.quality(grasp, E)
    assert isinstance(q.value_squared, Fraction)
    assert float(q.value_squared) == pytest.approx(q.value ** 2, rel=1e-15)

    tip = _core.fingertip_force_set(grasp, 0, E)
    exact = np.array(tip.exact_vertices, dtype=object)
    assert exact.shape == tip.vertices.shape and all(isinstance(x, Fraction) for x in exact.ravel())
    # The float vertices are the exact ones rounded.
    assert np.array_equal(exact.astype(float), tip.vertices)

    w = _core.contact_wrenches(grasp, 0, E)
    assert all(isinstance(x, Fraction) for row in w.exact_wrenches for x in row)
    assert np.array_equal(np.array(w.exact_wrenches, dtype=object).astype(float), w.wrenches)

    # The exact full enumeration of the baseline takes a minute; a 3-edge pyramid with less
    # friction keeps 6 object vertices per contact and the set full-dimensional (about 1 s).
    small = paper.baseline("N+1", 2, cone_edges=3, friction=0.2)
    ws = _core.grasp_wrench_set(small, E)
    assert ws.dimension == 6 and isinstance(ws.volume_exact, Fraction) and ws.volume_exact > 0
    assert float(ws.volume_exact) == pytest.approx(_core.grasp_wrench_set(small).volume, rel=1e-9)
    # Two routes to q^2 (the full facet enumeration and the quality iteration) agree exactly.
    assert isinstance(ws.quality_squared_exact, Fraction)
    assert ws.quality_squared_exact == _core.quality(small, E).value_squared


def test_float_results_have_no_exact_numbers(grasp):
    F = tgq.Arithmetic.FLOAT
    assert _core.quality(grasp, F).value_squared is None
    assert _core.fingertip_force_set(grasp, 0, F).exact_vertices == []
    assert _core.contact_wrenches(grasp, 0, F).exact_wrenches == []
    ws = _core.grasp_wrench_set(grasp, F)
    assert ws.volume_exact is None and ws.quality_squared_exact is None


def test_python_layer_passes_the_fractions_on(grasp):
    r = tgq.quality(grasp, exact=True)
    assert isinstance(r.quality_squared_exact, Fraction) and math.isclose(math.sqrt(r.quality_squared_exact), r.quality)
    assert r.to_dict()["quality_squared_exact"] == f"{r.quality_squared_exact.numerator}/{r.quality_squared_exact.denominator}"
    w = tgq.contact_wrenches(grasp, 1, exact=True)
    assert w.dtype == object and w.shape[1] == 6 and isinstance(w[0, 0], Fraction)


def test_arithmetic_enum_and_its_spelling_are_the_same(grasp):
    assert [a.name for a in tgq.Arithmetic.__members__.values()] == ["FLOAT", "EXACT"]
    for a, s in ((tgq.Arithmetic.FLOAT, "float"), (tgq.Arithmetic.EXACT, "exact")):
        by_enum, by_name = _core.fingertip_force_set(grasp, 1, a), _core.fingertip_force_set(grasp, 1, s)
        assert np.array_equal(by_enum.vertices, by_name.vertices)
        assert by_enum.exact_vertices == by_name.exact_vertices
    assert _core.quality(grasp).value == _core.quality(grasp, tgq.Arithmetic.FLOAT).value


@pytest.mark.parametrize("bad,got", [("fast", '"fast"'), (1, "1"), (None, "None")])
def test_bad_arithmetic_is_a_typed_error(grasp, bad, got):
    with pytest.raises(tgq.InvalidInputError) as info:
        _core.object_force_set(grasp, 0, bad)
    assert info.value.field == "arithmetic"
    assert str(info.value) == f'arithmetic: expected tgq.Arithmetic, "float" or "exact", got {got}'
