"""The hull's equations of motion: a rigid body pinned at its bottom end (paper eq. 30-32, 36 corrected).

Coordinates q = (X, Y, phi): hinge height above the sea floor, hinge surge,
pitch from the vertical (positive leaning toward +y). The centre of mass is
at (X + a cos phi, Y + a sin phi). Lagrange's equations give

    M (X'' - a sin phi phi'' - a cos phi phi'^2) = Fb - M g + F_fl,x - f_x
    M (Y'' + a cos phi phi'' - a sin phi phi'^2) = F_fl,y - f_y
    J_H phi'' + M a (Y'' cos phi - X'' sin phi) - M g a sin phi + Fb l_b = Q_fl

with J_H = Jcm + M a^2 and (f_x, f_y) the force of the hull on the tendon
top (the hull feels its opposite). The third is the paper's pitch equation
(32); its eq. (36) as printed has the sign of the inertia coupling term
flipped: with the hinge accelerating toward +y (Y'' > 0) a hull leaning
forward must be pushed back, so M a Y'' cos phi enters with the sign of
J_H phi''. The first two, solved for the hinge force with the hinge's
acceleration given, are the paper's hinge reactions (30)-(31).

Two ways to run it:

- ``hinge="free"``: the hinge force is an input (held over a macro step)
  and the hull moves as a free body: the partner of the force/force
  interface-Jacobian coupling. The step compliance d(hinge state)/d(force)
  is returned with every step.
- ``hinge="fixed"``: the hinge is held where it is and only the pitch moves;
  the hinge reaction comes out. Used for the closed-form checks.
- ``hinge="prescribed"``: the hinge moves along the cubic (Hermite) path
  from its state at the step's start to a given end state (position and
  velocity), only the pitch is integrated, and out come the step-average
  hinge force (the impulse over the step divided by it, as a force on the
  tendon) and its derivative in the end state (the hull's step impedance,
  2 x 4). The partner of the motion/force coupling, where the hull takes the
  tendon top's motion: the light hull of Case 1 then never moves as a free
  body, whose pitch about its centre of mass no step resolves.

Integrator: HHT-alpha (Hilber-Hughes-Taylor) on substeps of at most
``max_substep``, Newton on the nonlinear residual. It is implicit and
unconditionally stable, second order, and damps the components far above
the step's resolution (spectral radius (1 + alpha)/(1 - alpha) at infinite
frequency, 0.905 for the default alpha = -0.05): the free hull of Case 1
has a pitch mode about its centre of mass of thousands of rad/s (its
Jcm is tiny) that no step should have to follow.
"""
from __future__ import annotations

import math

import numpy as np

from fmus.common.checks import ModelAssumptionError, check_choice
from fmus.hull.column_loads import StripKinematics, column_loads, strip_positions
from fmus.hull.hydrostatics import check_submergence, hydrostatics
from fmus.hull.properties import HullProperties
from fmus.tendon.interface import StepCompliance

__all__ = ["RigidHull", "SeaAtHull"]


class SeaAtHull:
    """What the sea gives the hull over a macro step: the elevation at the hull and its rate, strip kinematics."""

    def __init__(self, eta: float = 0.0, eta_rate: float = 0.0, strips: StripKinematics | None = None,
                 n_strips: int = 10):
        self.eta, self.eta_rate = float(eta), float(eta_rate)
        self.strips = strips if strips is not None else StripKinematics.still(n_strips)

    def at(self, tau: float):
        """Elevation and strip kinematics tau [s] after the step's start (velocities extrapolated)."""
        return self.eta + self.eta_rate * tau, StripKinematics(*self.strips.at(tau))


def _hermite(s: float, H: float):
    """Cubic Hermite basis on [0, 1] and its first two derivatives in time (step H): rows value, rate, accel;
    columns the weights of (x0, v0, x1, v1)."""
    h = np.array([[2 * s**3 - 3 * s**2 + 1, (s**3 - 2 * s**2 + s) * H, -2 * s**3 + 3 * s**2, (s**3 - s**2) * H],
                  [(6 * s**2 - 6 * s) / H, 3 * s**2 - 4 * s + 1, (-6 * s**2 + 6 * s) / H, 3 * s**2 - 2 * s],
                  [(12 * s - 6) / H**2, (6 * s - 4) / H, (-12 * s + 6) / H**2, (6 * s - 2) / H]])
    return h


class RigidHull:
    """The rigid hull pinned at its bottom end. State q = (X, Y, phi) [m, m, rad], its rates and accelerations."""

    def __init__(self, props: HullProperties = HullProperties(), hinge_height: float = 470.0,
                 hinge_surge: float = 0.0, pitch: float = 0.0, hinge: str = "free"):
        self.props = props
        self.hinge = check_choice("hinge", hinge, ("free", "fixed", "prescribed"))
        self.impedance = np.zeros((2, 4))   # with a prescribed hinge: d(mean force on tendon)/d(end state)
        self.q = np.array([hinge_height, hinge_surge, pitch], dtype=float)
        self.qd = np.zeros(3)
        self.qdd = np.zeros(3)
        self.t = 0.0
        self.top_force = np.zeros(2)        # force of the hull on the tendon top, last step
        self.reaction = np.zeros(2)         # with a fixed hinge: force the hinge takes (on the tendon)
        self.max_newton = 10
        self.newton_tol = 1e-10
        self.last = None   # end-of-step evaluation (hydrostatics, forces, fluid part, mass matrix)

    # ------------------------------------------------------------------ model
    def mass_matrix(self, q, submerged_length: float) -> np.ndarray:
        p = self.props
        M, a = p.mass, p.cm_height
        s, c = math.sin(q[2]), math.cos(q[2])
        mm = np.array([[M, 0.0, -M * a * s],
                       [0.0, M, M * a * c],
                       [-M * a * s, M * a * c, p.inertia_hinge]])
        if p.CA_body > 0.0 and submerged_length > 0.0:
            # lateral added mass on the submerged column: m_a int n n^T dzeta, n = (-s, c, zeta)
            ma = p.CA_body * p.water_density * p.section_area
            L = submerged_length
            n0 = np.array([-s, c, 0.0])
            e = np.array([0.0, 0.0, 1.0])
            mm = mm + ma * (L * np.outer(n0, n0) + L**2 / 2 * (np.outer(n0, e) + np.outer(e, n0))
                            + L**3 / 3 * np.outer(e, e))
        return mm

    def forces(self, q, qd, eta: float, kin: StripKinematics):
        """Generalised forces on (X, Y, phi) except the hinge force, and their velocity derivative."""
        p = self.props
        hs = hydrostatics(p, q[0], q[2], eta)
        M, a, g = p.mass, p.cm_height, p.g
        s, c = math.sin(q[2]), math.cos(q[2])
        Q = np.array([hs.buoyancy - M * g + M * a * c * qd[2] ** 2,
                      M * a * s * qd[2] ** 2,
                      M * g * a * s + hs.moment])
        Qf, dQ = column_loads(p, q, qd, hs.submerged_length, kin)
        # centripetal terms' velocity derivative
        dQ = dQ.copy()
        dQ[0, 2] += 2 * M * a * c * qd[2]
        dQ[1, 2] += 2 * M * a * s * qd[2]
        return Q + Qf, dQ, hs, Qf

    # ------------------------------------------------------------------ outputs
    def hydrostatics(self, eta: float = 0.0):
        return hydrostatics(self.props, self.q[0], self.q[2], eta)

    def strip_positions(self, eta: float = 0.0):
        return strip_positions(self.q, self.props.n_strips, self.hydrostatics(eta).submerged_length)

    def centre_of_mass(self) -> np.ndarray:
        a = self.props.cm_height
        return np.array([self.q[0] + a * math.cos(self.q[2]), self.q[1] + a * math.sin(self.q[2])])

    def kinetic_energy(self) -> float:
        """Kinetic energy [J] of the hull (with its added mass, if any)."""
        return float(0.5 * self.qd @ self.mass_matrix(self.q, self.hydrostatics().submerged_length) @ self.qd)

    def get_state(self) -> dict:
        return {"t": self.t, "q": self.q.copy(), "qd": self.qd.copy(), "qdd": self.qdd.copy(),
                "top_force": self.top_force.copy(), "reaction": self.reaction.copy(),
                "impedance": self.impedance.copy(), "last": self.last}

    def restore(self, st: dict):
        self.t = float(st["t"])
        self.q, self.qd, self.qdd = (np.array(st[k], dtype=float) for k in ("q", "qd", "qdd"))
        self.top_force = np.array(st["top_force"], dtype=float)
        self.reaction = np.array(st["reaction"], dtype=float)
        self.impedance = np.array(st["impedance"], dtype=float)
        self.last = st.get("last")

    # ------------------------------------------------------------------ dynamics
    def _stiffness(self, q, qd, eta, kin, Q0=None):
        """-dQ/dq by forward differences (3 columns); the Newton matrix over the macro step, so first
        order suffices (it sets the convergence rate, not the answer)."""
        K = np.empty((3, 3))
        Q0 = self.forces(q, qd, eta, kin)[0] if Q0 is None else Q0
        for j, h in enumerate((1e-5, 1e-5, 1e-7)):
            e = np.zeros(3)
            e[j] = h
            K[:, j] = -(self.forces(q + e, qd, eta, kin)[0] - Q0) / h
        return K

    def advance(self, dt_macro: float, top_force=(0.0, 0.0), sea: SeaAtHull | None = None,
                hinge_end=None) -> StepCompliance:
        """Advance by ``dt_macro`` [s].

        ``hinge="free"``: the hull's force on the tendon top (fx, fy) [N] is held;
        returns the step compliance of the hinge. ``hinge="fixed"``: the force
        is ignored, the hinge reaction is computed (``self.reaction``, as a force
        on the tendon). ``hinge="prescribed"``: the hinge goes to ``hinge_end`` =
        (X, Y, X', Y') at the step's end along a cubic; ``self.reaction`` is the
        step-average force on the tendon and ``self.impedance`` its derivative in
        ``hinge_end``.
        """
        p = self.props
        sea = sea if sea is not None else SeaAtHull(n_strips=p.n_strips)
        mode = self.hinge
        free = np.array([0, 1, 2]) if mode == "free" else np.array([2])
        f = np.array([float(top_force[0]), float(top_force[1])]) if mode == "free" else np.zeros(2)
        Qh = np.array([-f[0], -f[1], 0.0])
        B = np.array([[-1.0, 0.0], [0.0, -1.0], [0.0, 0.0]])
        alpha = p.hht_alpha
        beta, gamma = (1 - alpha) ** 2 / 4, (1 - 2 * alpha) / 2
        n_sub = max(1, math.ceil(dt_macro / p.max_substep - 1e-9))
        dt = dt_macro / n_sub
        q, qd = self.q.copy(), self.qd.copy()
        if mode == "prescribed":
            ends = np.array(hinge_end, dtype=float)
            path = np.stack([np.array([q[0], qd[0], ends[0], ends[2]]),
                             np.array([q[1], qd[1], ends[1], ends[3]])])   # (2 coords, 4 weights)

            def hinge_at(tau):
                h = _hermite(tau / dt_macro, dt_macro)
                return path @ h[0], path @ h[1], path @ h[2], h
        eta0, kin0 = sea.at(0.0)
        Q0, dQ0, hs0, _ = self.forces(q, qd, eta0, kin0)
        check_submergence(p, hs0, q[2], self.t)
        Mm = self.mass_matrix(q, hs0.submerged_length)
        K = self._stiffness(q, qd, eta0, kin0, Q0)
        # consistent start acceleration for this step's force (or hinge path)
        a = np.zeros(3)
        if mode == "prescribed":
            a[:2] = hinge_at(0.0)[2]
            a[2] = (Q0[2] - Mm[2, :2] @ a[:2]) / Mm[2, 2]
        else:
            a[free] = np.linalg.solve(Mm[np.ix_(free, free)], (Q0 + Qh)[free])
        sq = np.zeros((3, 2))
        sp = np.zeros((3, 2))
        sa = np.zeros((3, 2))
        if mode == "free":
            sa = np.linalg.solve(Mm, B)
        # prescribed: sensitivities of the pitch to the end state (4 columns), and of the mean reaction
        sphi, sphid, sphia = np.zeros(4), np.zeros(4), np.zeros(4)
        if mode == "prescribed":
            react0 = Mm @ a - Q0
            impulse = 0.5 * dt * react0[:2]
            # at the start the hinge position and velocity are given, but its acceleration on the cubic
            # (and so the consistent pitch acceleration) depends on the end state
            h0 = hinge_at(0.0)[3]
            dqa0 = np.zeros((3, 4))
            dqa0[0, [0, 2]] = h0[2, 2], h0[2, 3]
            dqa0[1, [1, 3]] = h0[2, 2], h0[2, 3]
            sphia = -(Mm[2, :2] @ dqa0[:2]) / Mm[2, 2]
            dqa0[2] = sphia
            dimpulse = 0.5 * dt * (Mm @ dqa0)[:2]
        Qn = Q0 + Qh
        for k in range(n_sub):
            tau = (k + 1) * dt
            eta1, kin1 = sea.at(tau)
            qh = q + dt * qd + dt * dt * (0.5 - beta) * a
            qdh = qd + dt * (1 - gamma) * a
            a1 = a.copy()
            if mode == "prescribed":
                xh, vh, ah, hb = hinge_at(tau)
            for _ in range(self.max_newton):
                q1 = qh + beta * dt * dt * a1
                qd1 = qdh + gamma * dt * a1
                if mode == "prescribed":
                    q1[:2], qd1[:2], a1[:2] = xh, vh, ah
                Q1, dQ1, hs1, _ = self.forces(q1, qd1, eta1, kin1)
                M1 = self.mass_matrix(q1, hs1.submerged_length)
                R = M1 @ a1 - (1 + alpha) * (Q1 + Qh) + alpha * Qn
                J = M1 + (1 + alpha) * (beta * dt * dt * K - gamma * dt * dQ1)
                da = np.zeros(3)
                if mode == "free":
                    da = np.linalg.solve(J, -R)
                else:
                    da[2] = -R[2] / J[2, 2]
                a1 = a1 + da
                if np.max(np.abs(da)) <= self.newton_tol * (np.max(np.abs(a1)) + 1e-12):
                    break
            q1 = qh + beta * dt * dt * a1
            qd1 = qdh + gamma * dt * a1
            if mode == "prescribed":
                q1[:2], qd1[:2], a1[:2] = xh, vh, ah
            C = -dQ1
            if mode == "free":
                sqh = sq + dt * sp + dt * dt * (0.5 - beta) * sa
                sph = sp + dt * (1 - gamma) * sa
                rhs = B - (1 + alpha) * (K @ sqh + C @ sph) + alpha * (K @ sq + C @ sp)
                sa = np.linalg.solve(J, rhs)
                sq = sqh + beta * dt * dt * sa
                sp = sph + gamma * dt * sa
            elif mode == "prescribed":
                # d(hinge path)/d(end state) at tau: X depends on (x1, v1) of X, Y on those of Y
                dq = np.zeros((3, 4))
                dqd = np.zeros((3, 4))
                dqa = np.zeros((3, 4))
                dq[0, [0, 2]] = hb[0, 2], hb[0, 3]
                dq[1, [1, 3]] = hb[0, 2], hb[0, 3]
                dqd[0, [0, 2]] = hb[1, 2], hb[1, 3]
                dqd[1, [1, 3]] = hb[1, 2], hb[1, 3]
                dqa[0, [0, 2]] = hb[2, 2], hb[2, 3]
                dqa[1, [1, 3]] = hb[2, 2], hb[2, 3]
                sphh = sphi + dt * sphid + dt * dt * (0.5 - beta) * sphia
                sphdh = sphid + dt * (1 - gamma) * sphia
                # pitch row of the linearised residual, with the hinge terms moved to the right
                dq[2], dqd[2] = sphh, sphdh
                rhs = -(M1[2, :2] @ dqa[:2]) - (1 + alpha) * (K[2] @ dq + C[2] @ dqd)
                sphia = rhs / J[2, 2]
                sphi = sphh + beta * dt * dt * sphia
                sphid = sphdh + gamma * dt * sphia
                dq[2], dqd[2], dqa[2] = sphi, sphid, sphia
            Qend = self.forces(q1, qd1, eta1, kin1)[0]
            if mode == "prescribed":
                react = M1 @ a1 - Qend
                w = 0.5 * dt if k == n_sub - 1 else dt
                impulse = impulse + w * react[:2]
                dreact = M1 @ dqa + K @ dq + C @ dqd
                dimpulse = dimpulse + w * dreact[:2]
            Qn = Qend + Qh
            q, qd, a = q1, qd1, a1
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
            raise ModelAssumptionError("hull state is no longer finite", time=self.t + dt_macro, where="hull")
        eta_end, kin_end = sea.at(dt_macro)
        Qlast, _, hs, Qf_last = self.forces(q, qd, eta_end, kin_end)
        check_submergence(p, hs, q[2], self.t + dt_macro)
        self.q, self.qd, self.qdd = q, qd, a
        # what the outputs need at the step's end, evaluated once
        self.last = {"hydrostatics": hs, "forces": Qlast, "fluid": Qf_last,
                     "mass": self.mass_matrix(q, hs.submerged_length), "eta": eta_end}
        self.t += dt_macro
        if mode == "fixed":
            Qend = Qn - Qh
            Mend = self.mass_matrix(q, hs.submerged_length)
            # the hinge supplies what the X and Y rows lack: reaction R on the hull = M a - Q; on the tendon -R
            Rh = Mend @ a - Qend
            self.reaction = np.array([-Rh[0], -Rh[1]])
            self.top_force = self.reaction.copy()
        elif mode == "prescribed":
            # reaction on the hull R = M a - Q; the force on the tendon is -R, averaged over the step
            self.reaction = -impulse / dt_macro
            self.impedance = -dimpulse / dt_macro
            self.top_force = self.reaction.copy()
        else:
            self.top_force = f
        return StepCompliance(position=sq[:2].copy(), velocity=sp[:2].copy())

    def tension_demand(self, eta: float = 0.0, kin: StripKinematics | None = None, Q=None) -> float:
        """Vertical force [N] the hull would pull the tendon up with if its hinge stood still:
        Fb - M g + F_fl,x + M a cos(phi) phi'^2 + (M a sin phi) phi'' (paper eq. 30 with Lx'' = 0).
        ``Q``: the generalised forces at the current state, if already known."""
        p = self.props
        if Q is None:
            kin = kin if kin is not None else StripKinematics.still(p.n_strips)
            Q = self.forces(self.q, self.qd, eta, kin)[0]
        return float(Q[0] + p.mass * p.cm_height * math.sin(self.q[2]) * self.qdd[2])
