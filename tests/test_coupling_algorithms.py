"""Coupling algorithms against the two-mass oscillator of the co-simulation literature, with fake bodies.

m1 = m2 = 1, k1 = 10 (m1 to the wall), kc = 100 (m1 to m2), k2 = 1000 (m2 to the wall). The partition
of the motion/force scheme: body A (the "hull" role) is m1 with k1 and the coupling spring kc, whose
far end follows the joint motion it is given; body B (the "tendon" role) is m2 with k2, pushed by
the joint force. Exact solution by the matrix exponential of the whole system. Both components of
the planar interface carry an independent copy of the oscillator, with different initial states.
"""
import numpy as np
import pytest
from scipy.linalg import expm

from orchestrator.engine.coupling import Body, ExplicitMotionForce, Ijcsa, MotionBody, MotionForceNewton

M1, M2, K1, KC, K2 = 1.0, 1.0, 10.0, 100.0, 1000.0
X0 = np.array([[1.0, 0.0, 0.0, 0.0],      # component x: x1, v1, x2, v2 at t = 0
               [0.0, 0.0, 0.5, 0.0]])     # component y


def exact(t):
    A = np.array([[0, 1, 0, 0],
                  [-(K1 + KC) / M1, 0, KC / M1, 0],
                  [0, 0, 0, 1],
                  [KC / M2, 0, -(KC + K2) / M2, 0]])
    E = expm(A * t)
    return np.array([E @ X0[c] for c in range(2)])   # (component, state)


class SpringMass(Body):
    """m2 with k2, pushed by the joint force held over the step: exact step by the matrix exponential."""

    def __init__(self, x, v):
        self.s = np.stack([x, v], axis=1).astype(float)  # (component, [x, v])

    def save(self):
        return self.s.copy()

    def restore(self, st):
        self.s = st.copy()

    def _propagate(self, s, h, f):
        A = np.array([[0, 1, 0], [-K2 / M2, 0, 1 / M2], [0, 0, 0]])
        E = expm(A * h)
        return np.array([(E @ np.array([s[c, 0], s[c, 1], f[c]]))[:2] for c in range(2)])

    def step(self, t, h, lam):
        new = self._propagate(self.s, h, lam)
        # compliance: response to a unit force from rest (linear system)
        unit = self._propagate(np.zeros((2, 2)), h, np.ones(2))
        self.s = new
        return new[:, 0], new[:, 1], np.diag(unit[:, 0]), np.diag(unit[:, 1])


class MassWithCouplingSpring(MotionBody):
    """m1 with k1 and kc; the far end of kc follows a cubic path to the joint's end state. Returns the
    step-average force of kc on the joint (on body B) and its derivative in the end state."""

    def __init__(self, x1, v1, xj, vj, substeps=20):
        self.s = np.stack([x1, v1], axis=1).astype(float)
        self.j = np.stack([xj, vj], axis=1).astype(float)   # joint state at the step's start
        self.n = substeps

    def save(self):
        return self.s.copy(), self.j.copy()

    def restore(self, st):
        self.s, self.j = st[0].copy(), st[1].copy()

    def _run(self, h, end):
        s = self.s.copy()
        dt = h / self.n
        impulse = np.zeros(2)

        def joint(tau):
            u = tau / h
            h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
            return h00 * self.j[:, 0] + h10 * h * self.j[:, 1] + h01 * end[:, 0] + h11 * h * end[:, 1]

        def rhs(tau, y):
            return np.stack([y[:, 1], (-K1 * y[:, 0] + KC * (joint(tau) - y[:, 0])) / M1], axis=1)

        for k in range(self.n):
            tau = k * dt
            k1 = rhs(tau, s)
            k2 = rhs(tau + dt / 2, s + dt / 2 * k1)
            k3 = rhs(tau + dt / 2, s + dt / 2 * k2)
            k4 = rhs(tau + dt, s + dt * k3)
            f0 = KC * (s[:, 0] - joint(tau))
            s = s + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            f1 = KC * (s[:, 0] - joint(tau + dt))
            impulse += 0.5 * dt * (f0 + f1)
        return s, impulse / h

    def step_motion(self, t, h, end_state):
        end = np.array([[end_state[0], end_state[2]], [end_state[1], end_state[3]]])
        s, f = self._run(h, end)
        Z = np.zeros((2, 4))
        for j in range(4):
            e = end.copy()
            comp, kind = j % 2, j // 2
            e[comp, kind] += 1e-6
            Z[:, j] = (self._run(h, e)[1] - f) / 1e-6
        self.s, self.j = s, end
        return f, Z


def run(algo_cls, H, T=2.0, **kw):
    ex0 = exact(0.0)
    a = MassWithCouplingSpring(ex0[:, 0], ex0[:, 1], ex0[:, 2], ex0[:, 3])
    b = SpringMass(ex0[:, 2], ex0[:, 3])
    lam0 = KC * (ex0[:, 0] - ex0[:, 2])
    algo = algo_cls(a, b, lam0, **kw)
    n = int(round(T / H))
    for k in range(n):
        algo.step(k * H, H)
    return np.concatenate([a.s[:, 0], b.s[:, 0]]), exact(n * H)


def test_motion_force_newton_converges_to_the_exact_two_mass_oscillator():
    errs = []
    Hs = (0.02, 0.01, 0.005)
    for H in Hs:
        got, ex = run(MotionForceNewton, H)
        want = np.concatenate([ex[:, 0], ex[:, 2]])
        errs.append(np.max(np.abs(got - want)))
    order = np.log(errs[0] / errs[1]) / np.log(2), np.log(errs[1] / errs[2]) / np.log(2)
    # the force is held over each step (zero-order hold against a cubic motion): first order at least
    assert min(order) > 0.9, (errs, order)
    assert errs[-1] < 2e-2


def test_explicit_exchange_goes_unstable_where_the_corrected_one_does_not():
    """kc = 100 against m2 = 1: at H = 0.02 the explicit hold of the spring force diverges (its loop gain
    kc H^2 / m2 scaled by the step response exceeds one), the Newton-corrected scheme does not."""
    got, ex = run(ExplicitMotionForce, 0.02, T=5.0)
    assert not np.all(np.isfinite(got)) or np.max(np.abs(got)) > 10.0
    got, ex = run(MotionForceNewton, 0.02, T=5.0)
    assert np.max(np.abs(got)) < 1.5


def test_force_force_ijcsa_scalar_reduced_mass_update():
    """For two free masses each body's velocity compliance is H/m, so one interface-Jacobian
    correction is d lam = (v_A - v_B) / (H/m_A + H/m_B)."""

    class FreeMass(Body):
        def __init__(self, m, v, sign):
            self.m, self.v, self.x, self.sign = m, np.array(v, float), np.zeros(2), sign

        def save(self):
            return self.x.copy(), self.v.copy()

        def restore(self, st):
            self.x, self.v = st[0].copy(), st[1].copy()

        def step(self, t, h, lam):
            f = self.sign * lam
            self.x = self.x + self.v * h + 0.5 * f / self.m * h * h
            self.v = self.v + f / self.m * h
            c = self.sign * h / self.m
            return self.x, self.v, np.eye(2) * 0.5 * c * h, np.eye(2) * c

    a, b = FreeMass(3.0, [1.0, 0.0], -1.0), FreeMass(7.0, [0.0, 0.0], +1.0)
    algo = Ijcsa(a, b, np.zeros(2), beta=0.0)
    rep = algo.step(0.0, 0.1)
    # after one correction the joint velocities agree (plastic impact of the two masses)
    assert a.v[0] == pytest.approx(b.v[0], abs=1e-14)
    assert rep.force[0] * 0.1 == pytest.approx(3.0 * 7.0 / 10.0 * 1.0, rel=1e-12)   # impulse = reduced mass * dv
