"""The massless spring tendon: the pendulum, exactly."""
import math

import numpy as np
import pytest

from fmus.common.checks import ModelAssumptionError
from fmus.tendon.spring import SpringTendon


@pytest.mark.parametrize("surge", [0.0, 1.0, 10.0, 60.0])
def test_pendulum_restoring_force_and_setdown_exact(surge):
    L, Tx = 470.0, 5.3303e7
    s = SpringTendon(L)
    fy = s.restoring_force(surge, Tx)
    assert fy == pytest.approx(Tx * surge / math.sqrt(L**2 - surge**2), rel=1e-15)
    s.advance(0.05, (Tx, fy))
    assert s.top_position[1] == pytest.approx(surge, rel=1e-14, abs=1e-12)
    assert s.setdown == pytest.approx(L - math.sqrt(L**2 - surge**2), rel=1e-12, abs=1e-12)
    # the chord keeps its length: inextensible
    assert math.hypot(*s.top_position) == pytest.approx(L, rel=1e-15)
    # small-offset stiffness T / l
    if surge == 1.0:
        assert fy / surge == pytest.approx(Tx / L, rel=1e-5)


def test_elastic_spring_stretches_by_T_over_EA():
    s = SpringTendon(470.0, EA=4.0e9)
    s.advance(0.05, (5.0e7, 0.0))
    assert s.top_position[0] == pytest.approx(470.0 * (1 + 5.0e7 / 4.0e9), rel=1e-15)


def test_velocity_is_position_change_over_step_and_compliance_is_derivative():
    s = SpringTendon(470.0, EA=4.0e9)
    s.advance(0.05, (5.0e7, 1.0e5))
    x0 = s.top_position
    st = s.get_state()
    f = np.array([5.1e7, 3.0e5])
    c = s.advance(0.1, f)
    np.testing.assert_allclose(s.top_velocity, (s.top_position - x0) / 0.1, rtol=1e-14)
    for j, df in ((0, 1e2), (1, 1e1)):
        out = []
        for sign in (1, -1):
            s.restore(st)
            g = f.copy()
            g[j] += sign * df
            s.advance(0.1, g)
            out.append(s.top_position)
        np.testing.assert_allclose(c.position[:, j], (out[0] - out[1]) / (2 * df), rtol=1e-6, atol=1e-18)
        np.testing.assert_allclose(c.velocity[:, j], c.position[:, j] / 0.1, rtol=1e-15)


def test_spring_refuses_compression():
    s = SpringTendon()
    with pytest.raises(ModelAssumptionError, match="slack"):
        s.advance(0.05, (-1.0, 0.0))


def test_nodes_lie_on_the_chord():
    s = SpringTendon(470.0, n_nodes=10)
    s.place(20.0, 5.0e7)
    np.testing.assert_allclose(s.v / s.node_heights(), 20.0 / s.top_position[0], rtol=1e-14)
    assert s.displacement_at(282.0) == pytest.approx(282.0 * 20.0 / s.top_position[0], rel=1e-14)
