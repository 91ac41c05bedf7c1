"""The hull's strips: the default rule and count give the converged wave-frequency response.

The load on the column is an integral along its wet length of Morison's force on kinematics that decay
as exp(k z); equal strips (the midpoint rule) converge as (k L / n)^2, and 10 of them left the pitch
1.2 % low at 7 s and 2.2 % low at 5 s (docs/hull.md). The default is 10 points of a Gauss-Legendre rule.
"""
import math

import numpy as np
import pytest

from fmus.hull.column_loads import StripKinematics, column_loads, strip_positions
from fmus.hull.hydrostatics import hydrostatics, waterline_surge
from fmus.hull.properties import HullProperties
from fmus.waves.wave_field import regular_wave
from orchestrator.app.scenario import load_scenario
from orchestrator.reference.monolithic import MonolithicTLP


def _amplitudes(case, T, hull):
    """The wave-frequency amplitudes of pitch [rad] and surge [m] in a regular wave of 2 m and period
    T [s] on the hull (the monolithic reference, 0.05 s), fitted over the last 6 of 20 periods."""
    n = hull.pop("n_strips", None)
    over = {"waves": {"spectrum": "regular", "Hs": 2.0, "Tp": T}, "hull": hull, "run": {"forcing": "hull"}}
    if n:
        over["build"] = {"hull_strips": n}
    m = MonolithicTLP.from_scenario(load_scenario(case).with_overrides(over), dt=0.05)
    w = 2 * math.pi / T
    rows = []
    for _ in range(int(round(20 * T / 0.05))):
        m.step()
        rows.append((m.t, m.phi, m.v[-1]))
    t, phi, y = np.array(rows).T
    sel = t > t[-1] - 6 * T
    A = np.c_[np.cos(w * t[sel]), np.sin(w * t[sel]), np.ones(sel.sum()), t[sel]]
    return [math.hypot(*np.linalg.lstsq(A, s[sel], rcond=None)[0][:2]) for s in (phi, y)]


@pytest.mark.slow
@pytest.mark.parametrize("case,T", [("case2", 7.0), ("case1", 5.0)])
def test_default_strips_give_the_80_strip_wave_frequency_response(case, T):
    """Pitch and surge at the wave frequency with the default strips within 0.5 % of 80 equal strips
    (whose own error, (k L / 80)^2 / 24, is below 0.02 % at these periods); 10 equal strips are not."""
    ref = _amplitudes(case, T, {"strip_rule": "midpoint", "n_strips": 80})
    got = _amplitudes(case, T, {})
    assert got == pytest.approx(ref, rel=5e-3)
    coarse = _amplitudes(case, T, {"strip_rule": "midpoint", "n_strips": 10})
    assert abs(coarse[0] / ref[0] - 1) > 5e-3


def test_gauss_strips_converge_on_the_column_load_of_a_wave():
    """The column's load in a regular wave at three instants: 10 Gauss points within 1e-5 of 640 equal
    strips, where 80 equal strips are 1e-4 off (their error falls as 1/n^2)."""
    wf = regular_wave(2.0, 7.0, depth=500.0, stretching="wheeler")
    q = np.array([470.0, 0.0, 0.4627])
    for t in (3.0, 4.0, 5.5):
        eta = float(wf.elevation(waterline_surge(500.0, q[0], q[1], q[2]), t))
        L = hydrostatics(HullProperties(), q[0], q[2], eta).submerged_length

        def load(n, rule):
            sx, sy = strip_positions(q, n, L, 50.0, rule)
            k = wf.kinematics(sx, sy, np.full(n, t))
            return column_loads(HullProperties(strip_rule=rule, n_strips=n), q, np.zeros(3), L,
                                StripKinematics(k.u, k.w, k.du, k.dw))[0]
        ref = load(640, "midpoint")
        scale = np.abs(ref).max()
        assert np.abs(load(10, "gauss") - ref).max() <= 1e-5 * scale
        assert np.abs(load(80, "midpoint") - ref).max() >= 2e-5 * scale
