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

Four ways to run it:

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
- ``hinge="mixed"``: the hinge height follows the cubic path to a given end
  height, the lateral hinge force is held; surge and pitch are integrated,
  and out comes the step-average top tension. The partner of a tendon that
  takes the hull's lateral motion and its tension: the explicit exchange a
  generic FMI master can run stably for a heavy hull (docs/coupling.md).

Integrator: HHT-alpha (Hilber-Hughes-Taylor) on substeps of at most
``max_substep``, Newton on the nonlinear residual with the analytic tangent
of the forces (hydrostatics, gravity, centripetal and Morison terms, in
``hull_forces``): quadratic convergence, and the step compliance and
impedance come from the same consistent tangent. A substep whose Newton
iteration ends above ``newton_tol`` after ``max_newton`` passes is counted
(``newton_unconverged``), and when its last update is above
``newton_fail_tol`` the step raises ``ConvergenceError`` instead of going on.
The step runs as one compiled kernel (``hull_step``, numba), which calls each
hinge mode's strategies (``fmus/hull/hinge_modes.py``: start, update,
sensitivities, reaction) and the Newmark/HHT predictor
(``fmus/common/time_integration.py``). It is implicit and
unconditionally stable, second order, and damps the components far above
the step's resolution (spectral radius (1 + alpha)/(1 - alpha) at infinite
frequency, 0.905 for the default alpha = -0.05): the free hull of Case 1
has a pitch mode about its centre of mass of thousands of rad/s (its
Jcm is tiny) that no step should have to follow.
"""
from __future__ import annotations

import math

import numpy as np

from fmus.common.checks import ConvergenceError, ModelAssumptionError, check_choice
from fmus.common.hinge import StepCompliance
from fmus.common.jit import kernel
from fmus.common.time_integration import hht_coefficients, newmark_predictor
from fmus.hull.hinge_modes import (FIXED, FREE, HINGE_MODES, MIXED, PRESCRIBED, PRESCRIBED_COORDINATES,
                                   fixed_reaction, fixed_start, free_sensitivities, free_start, free_update,
                                   mixed_impulse, mixed_start, mixed_update, pitch_update, prescribed_path,
                                   prescribed_reaction, prescribed_sensitivities, prescribed_start)
from fmus.hull.column_loads import (StripKinematics, column_loads_kernel, morison_constants, strip_centres,
                                   strip_positions, strip_rule)
from fmus.hull.hydrostatics import (buoyancy, check_submergence_length, face_flags, hydrostatics, submergence_code,
                                    wet_length)
from fmus.hull.properties import HullProperties
from fmus.hull.small_linalg import matmul

__all__ = ["RigidHull", "SeaAtHull", "hull_forces", "hull_mass", "hull_step", "kernel_parameters",
           "HINGE_MODES"]


# layout of the parameter vector the kernels take (kernel_parameters)
_M, _A, _JH, _G, _DEPTH, _RGFA, _RAD, _KD, _KI, _MA, _ALPHA, _LENGTH, _MAXPITCH, _LUMPED, _STRICT = range(15)
_RULE = 15      # then the strips' points and weights (n_strips each), as fractions of the wet length


def kernel_parameters(p: HullProperties) -> np.ndarray:
    """The hull's properties as the float vector the compiled kernels take."""
    kd, ki = morison_constants(p)
    xs, ws = strip_rule(p.n_strips, p.strip_rule)
    return np.concatenate([[p.mass, p.cm_height, p.inertia_hinge, p.g, p.water_depth,
                     p.water_density * p.g * p.volume_factor * p.section_area, p.radius,
                     kd, ki, p.added_mass_per_length, p.hht_alpha, p.length, p.max_pitch,
                     1.0 if p.added_mass == "lumped" else 0.0, 1.0 if p.stop_on_submergence else 0.0], xs, ws])


class SeaAtHull:
    """What the sea gives the hull over a macro step: the elevation at the hull and its rate, strip kinematics."""

    def __init__(self, eta: float = 0.0, eta_rate: float = 0.0, strips: StripKinematics | None = None,
                 n_strips: int = 10):
        self.eta, self.eta_rate = float(eta), float(eta_rate)
        self.strips = strips if strips is not None else StripKinematics.still(n_strips)

    def at(self, tau: float):
        """Elevation and strip kinematics tau [s] after the step's start (velocities extrapolated)."""
        return self.eta + self.eta_rate * tau, StripKinematics(*self.strips.at(tau))

    def arrays(self):
        """(u, w, du, dw, ddu, ddw) as contiguous float arrays, the rates zero where not given."""
        k = self.strips
        f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
        z = np.zeros(np.size(k.u))
        return (f(k.u), f(k.w), f(k.du), f(k.dw), z if k.ddu is None else f(k.ddu),
                z if k.ddw is None else f(k.ddw))


# ---------------------------------------------------------------------- kernels
@kernel
def hull_forces(hp, q, qd, eta, u, w, du, dw, Q, Qf, C, K, Kf):
    """Generalised forces on (X, Y, phi) except the hinge force, and their tangents.

    Writes Q (3) [N, N, N m], its fluid part Qf (3), C = dQ/dq' (3 x 3) and K = -dQ/dq (3 x 3);
    ``Kf`` is work space. Returns (L_HS, buoyancy, arm).
    """
    L, Fb, arm, _, _, dL_dX, dL_dphi, dFb_dX, dFb_dphi, dM_dX, dM_dphi = buoyancy(
        hp[_DEPTH], eta, hp[_RGFA], hp[_RAD], hp[_LENGTH], q[0], q[2])
    # the strips cover the wet part of the axis: all of it once the top is under
    Lw, dLw = wet_length(hp[_LENGTH], L)
    n = u.size
    column_loads_kernel(hp[_KD], hp[_KI], q[2], qd, Lw, dL_dX * dLw, dL_dphi * dLw, u, w, du, dw, Qf, C, Kf,
                        hp[_RULE:_RULE + n], hp[_RULE + n:_RULE + 2 * n])
    M, a, g = hp[_M], hp[_A], hp[_G]
    # the centripetal terms of the inertia: the hull's mass, and a lumped added mass at its centre
    Mi = M + (hp[_MA] * Lw if hp[_LUMPED] > 0.0 else 0.0)
    dMi_dX = hp[_MA] * dLw * dL_dX if hp[_LUMPED] > 0.0 else 0.0
    dMi_dphi = hp[_MA] * dLw * dL_dphi if hp[_LUMPED] > 0.0 else 0.0
    s, c = math.sin(q[2]), math.cos(q[2])
    p2 = qd[2] ** 2
    Q[0] = (Fb - M * g + Mi * a * c * p2) + Qf[0]
    Q[1] = Mi * a * s * p2 + Qf[1]
    Q[2] = (M * g * a * s + -Fb * arm) + Qf[2]
    # centripetal terms' velocity derivative
    C[0, 2] += 2 * Mi * a * c * qd[2]
    C[1, 2] += 2 * Mi * a * s * qd[2]
    for i in range(3):
        for j in range(3):
            K[i, j] = -Kf[i, j]
    K[0, 0] -= dFb_dX + dMi_dX * a * c * p2
    K[0, 2] -= dFb_dphi - Mi * a * s * p2 + dMi_dphi * a * c * p2
    K[1, 0] -= dMi_dX * a * s * p2
    K[1, 2] -= Mi * a * c * p2 + dMi_dphi * a * s * p2
    K[2, 0] -= dM_dX
    K[2, 2] -= M * g * a * c + dM_dphi
    return L, Fb, arm


@kernel
def hull_mass(hp, q, L, Mm):
    """Mass matrix of (X, Y, phi) [kg, kg m, kg m2] into Mm, with the added mass of the wet column
    (L: L_HS [m]): spread along it normal to the axis, or lumped at the centre of mass."""
    M, a = hp[_M], hp[_A]
    s, c = math.sin(q[2]), math.cos(q[2])
    Lw = wet_length(hp[_LENGTH], L)[0]
    ma = hp[_MA]
    Mt = M + ma * Lw if hp[_LUMPED] > 0.0 else M
    Mm[0, 0] = Mt
    Mm[0, 1] = 0.0
    Mm[0, 2] = -Mt * a * s
    Mm[1, 0] = 0.0
    Mm[1, 1] = Mt
    Mm[1, 2] = Mt * a * c
    Mm[2, 0] = -Mt * a * s
    Mm[2, 1] = Mt * a * c
    Mm[2, 2] = hp[_JH] + (Mt - M) * a * a
    if ma > 0.0 and Lw > 0.0 and hp[_LUMPED] == 0.0:
        # lateral added mass on the wet column: m_a int n n^T dzeta, n = (-s, c, zeta)
        n0 = (-s, c, 0.0)
        for i in range(3):
            for j in range(3):
                e_i = 1.0 if i == 2 else 0.0
                e_j = 1.0 if j == 2 else 0.0
                Mm[i, j] += ma * (Lw * n0[i] * n0[j] + Lw * Lw / 2 * (n0[i] * e_j + e_i * n0[j])
                                  + Lw ** 3 / 3 * e_i * e_j)


@kernel
def _hht_state(qh, qdh, a1, cq, cv, prescribed, xh, vh, ah, q1, qd1):
    """Newmark's update q1 = qh + cq a1, qd1 = qdh + cv a1 (cq = beta dt^2, cv = gamma dt); the first
    ``prescribed`` coordinates (0, 1: the height, 2: the height and the surge) are the path's."""
    for i in range(3):
        q1[i] = qh[i] + cq * a1[i]
        qd1[i] = qdh[i] + cv * a1[i]
    for i in range(prescribed):
        q1[i], qd1[i], a1[i] = xh[i], vh[i], ah[i]


@kernel
def _newton_matrix(M1, K, C, alpha, cq, cv, J):
    """J = M + (1 + alpha) (beta dt^2 K - gamma dt C): the HHT residual's derivative in the accelerations
    (the mass matrix's own dependence on q left out)."""
    for i in range(3):
        for j in range(3):
            J[i, j] = M1[i, j] + (1 + alpha) * (cq * K[i, j] - cv * C[i, j])


@kernel
def _kin_at(tau, u, w, du, dw, ddu, ddw, ut, wt, dut, dwt):
    h = 0.5 * tau * tau
    for i in range(u.size):
        ut[i] = u[i] + du[i] * tau + ddu[i] * h
        wt[i] = w[i] + dw[i] * tau + ddw[i] * h
        dut[i] = du[i] + ddu[i] * tau
        dwt[i] = dw[i] + ddw[i] * tau


@kernel
def hull_step(mode, hp, q0, qd0, dt_macro, n_sub, f, eta0, eta_rate, u, w, du, dw, ddu, ddw, ends,
              max_newton, newton_tol, q_out, qd_out, a_out, reaction, impedance, sq_out, sp_out, end_eval, M_end,
              strip_x, strip_y):
    """One macro step of ``RigidHull.advance`` (see there), compiled.

    Writes the end state (q_out, qd_out, a_out), the hinge reaction and impedance, the step
    compliance (sq_out, sp_out: 2 x 2), the end-of-step evaluation end_eval = (L_HS, buoyancy, arm,
    Q (3), Q_fluid (3)) with its mass matrix M_end, and the strip centres (heights, surges) at the
    end. Returns (substeps whose Newton did not reach newton_tol, the largest last relative update
    among them, L_HS at the start, whether the end state is finite).
    """
    alpha = hp[_ALPHA]
    beta, gamma = hht_coefficients(alpha)
    dt = dt_macro / n_sub
    cq, cv = beta * dt * dt, gamma * dt
    prescribed = PRESCRIBED_COORDINATES[mode]
    n = u.size
    ut, wt, dut, dwt = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    Q0, Qf, C, K, Kf = np.empty(3), np.empty(3), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    Mm = np.empty((3, 3))
    q, qd = q0.copy(), qd0.copy()
    Qh = np.zeros(3)
    if mode == FREE:
        Qh[0] = -f[0]
        Qh[1] = -f[1]
    elif mode == MIXED:
        Qh[1] = -f[1]
    B = np.zeros((3, 2))
    B[0, 0] = -1.0
    B[1, 1] = -1.0
    path = np.empty((2, 4))
    path[0, 0], path[0, 1], path[0, 2], path[0, 3] = q[0], qd[0], ends[0], ends[2]
    path[1, 0], path[1, 1], path[1, 2], path[1, 3] = q[1], qd[1], ends[1], ends[3]
    hb = np.empty((3, 4))
    _kin_at(0.0, u, w, du, dw, ddu, ddw, ut, wt, dut, dwt)
    L0 = hull_forces(hp, q, qd, eta0, ut, wt, dut, dwt, Q0, Qf, C, K, Kf)[0]
    hull_mass(hp, q, L0, Mm)
    # free: the state's sensitivity to the hinge force; prescribed: the pitch's to the end state (4
    # columns), and the impulse with its derivative
    a = np.zeros(3)
    sq, sp, sa = np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 2))
    sphi, sphid, sphia = np.zeros(4), np.zeros(4), np.zeros(4)
    impulse = np.zeros(2)
    dimpulse = np.zeros((2, 4))
    dq, dqd, dqa = np.zeros((3, 4)), np.zeros((3, 4)), np.zeros((3, 4))
    # the consistent start acceleration for this step's force (or hinge path)
    if mode == FREE:
        free_start(Mm, Q0, Qh, B, a, sa)
    elif mode == PRESCRIBED:
        prescribed_start(Mm, Q0, path, hb, dt, dt_macro, a, impulse, dimpulse, sphia, dqa)
    elif mode == MIXED:
        mixed_start(Mm, Q0, Qh, path, hb, dt, dt_macro, a, impulse)
    else:
        fixed_start(Mm, Q0, Qh, a)
    Qn = Q0 + Qh
    Q1, M1, J, R, da = np.empty(3), np.empty((3, 3)), np.empty((3, 3)), np.empty(3), np.zeros(3)
    q1, qd1 = np.empty(3), np.empty(3)
    xh, vh, ah = np.zeros(2), np.zeros(2), np.zeros(2)
    unconverged = 0
    worst = 0.0
    for k in range(n_sub):
        tau = (k + 1) * dt
        eta1 = eta0 + eta_rate * tau
        _kin_at(tau, u, w, du, dw, ddu, ddw, ut, wt, dut, dwt)
        qh, qdh = newmark_predictor(q, qd, a, dt, beta, gamma)
        a1 = a.copy()
        if prescribed:
            prescribed_path(path, hb, tau, dt_macro, xh, vh, ah)
        converged = False
        rel = 0.0
        for _ in range(max_newton):
            _hht_state(qh, qdh, a1, cq, cv, prescribed, xh, vh, ah, q1, qd1)
            L1 = hull_forces(hp, q1, qd1, eta1, ut, wt, dut, dwt, Q1, Qf, C, K, Kf)[0]
            hull_mass(hp, q1, L1, M1)
            ma1 = matmul(M1, a1)
            for i in range(3):
                R[i] = ma1[i] - (1 + alpha) * (Q1[i] + Qh[i]) + alpha * Qn[i]
            _newton_matrix(M1, K, C, alpha, cq, cv, J)
            if mode == FREE:
                free_update(J, R, da)
            elif mode == MIXED:
                mixed_update(J, R, da)
            else:
                pitch_update(J, R, da)
            for i in range(3):
                a1[i] += da[i]
            dmax = max(abs(da[0]), abs(da[1]), abs(da[2]))
            amax = max(abs(a1[0]), abs(a1[1]), abs(a1[2]))
            # relative to the larger of the accelerations and g: near a static state they vanish
            rel = dmax / (amax + hp[_G])
            if dmax <= newton_tol * (amax + hp[_G]):
                converged = True
                break
        if not converged:
            unconverged += 1
            worst = max(worst, rel)
        _hht_state(qh, qdh, a1, cq, cv, prescribed, xh, vh, ah, q1, qd1)
        # forces and the consistent tangent at the converged state
        L1 = hull_forces(hp, q1, qd1, eta1, ut, wt, dut, dwt, Q1, Qf, C, K, Kf)[0]
        hull_mass(hp, q1, L1, M1)
        Cn = -C
        _newton_matrix(M1, K, C, alpha, cq, cv, J)
        if mode == FREE:
            sq, sp = free_sensitivities(sq, sp, sa, K, Cn, B, J, alpha, dt, beta, gamma, cq, cv)
        elif mode == PRESCRIBED:
            sphi, sphid = prescribed_sensitivities(k == n_sub - 1, hb, dq, dqd, dqa, sphi, sphid, sphia, M1, K, Cn,
                                                   J, a1, Q1, alpha, dt, beta, gamma, cq, cv, impulse, dimpulse)
        elif mode == MIXED:
            mixed_impulse(k == n_sub - 1, M1, a1, Q1, dt, impulse)
        for i in range(3):
            Qn[i] = Q1[i] + Qh[i]
        q, qd, a = q1.copy(), qd1.copy(), a1.copy()
    q_out[:] = q
    qd_out[:] = qd
    a_out[:] = a
    # the end-of-step evaluation the outputs need (the last substep's is at the same state and sea)
    L_end, Fb_end, arm_end = hull_forces(hp, q, qd, eta0 + eta_rate * dt_macro, ut, wt, dut, dwt, Q1, Qf, C, K, Kf)
    hull_mass(hp, q, L_end, M_end)
    end_eval[0], end_eval[1], end_eval[2] = L_end, Fb_end, arm_end
    for i in range(3):
        end_eval[3 + i] = Q1[i]
        end_eval[6 + i] = Qf[i]
    if mode == FIXED:
        fixed_reaction(M_end, a, Q1, reaction)
    elif mode == PRESCRIBED:
        prescribed_reaction(impulse, dimpulse, dt_macro, reaction, impedance)
    elif mode == MIXED:
        reaction[0], reaction[1] = -impulse[0] / dt_macro, f[1]
    else:
        reaction[0], reaction[1] = f[0], f[1]
    for i in range(2):
        for j in range(2):
            sq_out[i, j] = sq[i, j]
            sp_out[i, j] = sp[i, j]
    strip_centres(q[0], q[1], q[2], wet_length(hp[_LENGTH], L_end)[0], strip_x, strip_y, hp[_RULE:_RULE + n])
    finite = True
    for i in range(3):
        if not (math.isfinite(q[i]) and math.isfinite(qd[i])):
            finite = False
    strict = hp[_STRICT] > 0.0
    in_range = (submergence_code(hp[_RAD], hp[_LENGTH], hp[_MAXPITCH], L0, q0[2], strict) == 0
                and submergence_code(hp[_RAD], hp[_LENGTH], hp[_MAXPITCH], L_end, q[2], strict) == 0)
    return unconverged, worst, L0, finite, in_range


# ---------------------------------------------------------------------- the hull
class RigidHull:
    """The rigid hull pinned at its bottom end. State q = (X, Y, phi) [m, m, rad], its rates and accelerations.

    ``max_newton`` (20), ``newton_tol`` (1e-10, on the update of the accelerations relative to the
    larger of their magnitude and g [m/s2, rad/s2]) and
    ``newton_fail_tol`` (1e-6: a substep whose last update is still above it fails the step with
    ``ConvergenceError``) set the Newton iteration of each substep.
    """

    def __init__(self, props: HullProperties = HullProperties(), hinge_height: float = 470.0,
                 hinge_surge: float = 0.0, pitch: float = 0.0, hinge: str = "free"):
        self.props = props
        self.hinge = check_choice("hinge", hinge, HINGE_MODES)
        self._mode = HINGE_MODES.index(hinge)
        self._hp = kernel_parameters(props)
        self.impedance = np.zeros((2, 4))   # with a prescribed hinge: d(mean force on tendon)/d(end state)
        self.q = np.array([hinge_height, hinge_surge, pitch], dtype=float)
        self.qd = np.zeros(3)
        self.qdd = np.zeros(3)
        self.t = 0.0
        self.top_force = np.zeros(2)        # force of the hull on the tendon top, last step
        self.reaction = np.zeros(2)         # with a fixed hinge: force the hinge takes (on the tendon)
        self.compliance = StepCompliance(np.zeros((2, 2)), np.zeros((2, 2)))
        self.max_newton = 20
        self.newton_tol = 1e-10
        self.newton_fail_tol = 1e-6
        self.newton_unconverged = 0         # substeps that ended above newton_tol, since the start
        self.newton_worst = 0.0             # the largest last relative update among them
        # end-of-step evaluation: (L_HS, buoyancy, arm, Q (3), Q_fluid (3)) and its mass matrix
        self.end_eval = None
        self.end_mass = None
        self.end_strips = None    # strip centres (heights, surges) [m] at the end of the last step

    # ------------------------------------------------------------------ model
    def mass_matrix(self, q, submerged_length: float) -> np.ndarray:
        """Mass matrix of (X, Y, phi), with the lateral added mass of the submerged column."""
        Mm = np.empty((3, 3))
        hull_mass(self._hp, np.asarray(q, dtype=float), float(submerged_length), Mm)
        return Mm

    def _evaluate(self, q, qd, eta: float, kin: StripKinematics):
        Q, Qf, C, K, Kf = np.empty(3), np.empty(3), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
        f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
        hull_forces(self._hp, f(q), f(qd), float(eta), f(kin.u), f(kin.w), f(kin.du), f(kin.dw), Q, Qf, C, K, Kf)
        return Q, Qf, C, K

    def forces(self, q, qd, eta: float, kin: StripKinematics):
        """Generalised forces on (X, Y, phi) except the hinge force, their velocity derivative, the
        hydrostatics and the fluid part: (Q, dQ/dq', Hydrostatics, Q_fluid)."""
        Q, Qf, C, _ = self._evaluate(q, qd, eta, kin)
        return Q, C, hydrostatics(self.props, q[0], q[2], eta), Qf

    def stiffness(self, q, qd, eta: float, kin: StripKinematics) -> np.ndarray:
        """K = -dQ/dq [N/m, N, N m/rad ...] (3 x 3), analytic (the strip kinematics held)."""
        return self._evaluate(q, qd, eta, kin)[3]

    # ------------------------------------------------------------------ outputs
    def hydrostatics(self, eta: float = 0.0):
        return hydrostatics(self.props, self.q[0], self.q[2], eta)

    def strip_positions(self, eta: float = 0.0):
        return strip_positions(self.q, self.props.n_strips, self.hydrostatics(eta).submerged_length,
                               self.props.length, self.props.strip_rule)

    def faces(self, eta: float = 0.0) -> int:
        """``face_flags`` of the hull now (TOP_WET, BOTTOM_DRY bits; 0 in the paper's range): at the
        last step's end, or before any step in the sea of elevation ``eta`` [m]."""
        L = self.end_eval[0] if self.end_eval is not None else self.hydrostatics(eta).submerged_length
        return face_flags(self.props.radius, self.props.length, float(L), float(self.q[2]))

    def centre_of_mass(self) -> np.ndarray:
        a = self.props.cm_height
        return np.array([self.q[0] + a * math.cos(self.q[2]), self.q[1] + a * math.sin(self.q[2])])

    def kinetic_energy(self) -> float:
        """Kinetic energy [J] of the hull (with its added mass, if any)."""
        Mm = self.end_mass if self.end_mass is not None else \
            self.mass_matrix(self.q, self.hydrostatics().submerged_length)
        return float(0.5 * self.qd @ Mm @ self.qd)

    def get_state(self) -> dict:
        return {"t": self.t, "q": self.q.copy(), "qd": self.qd.copy(), "qdd": self.qdd.copy(),
                "top_force": self.top_force.copy(), "reaction": self.reaction.copy(),
                "impedance": self.impedance.copy(), "compliance": self.compliance,
                "end_eval": self.end_eval, "end_mass": self.end_mass, "end_strips": self.end_strips,
                "newton": (self.newton_unconverged, self.newton_worst)}

    def restore(self, st: dict):
        # the arrays of a saved state are never written in place (advance makes new ones): no copies
        self.t = float(st["t"])
        self.q, self.qd, self.qdd = st["q"].copy(), st["qd"].copy(), st["qdd"].copy()
        self.top_force, self.reaction, self.impedance = st["top_force"], st["reaction"], st["impedance"]
        self.compliance = st["compliance"]
        self.end_eval, self.end_mass, self.end_strips = st["end_eval"], st["end_mass"], st["end_strips"]
        self.newton_unconverged, self.newton_worst = st["newton"]

    # ------------------------------------------------------------------ dynamics
    def advance(self, dt_macro: float, top_force=(0.0, 0.0), sea: SeaAtHull | None = None,
                hinge_end=None) -> StepCompliance:
        """Advance by ``dt_macro`` [s].

        ``hinge="free"``: the hull's force on the tendon top (fx, fy) [N] is held;
        returns the step compliance of the hinge. ``hinge="fixed"``: the force
        is ignored, the hinge reaction is computed (``self.reaction``, as a force
        on the tendon). ``hinge="prescribed"``: the hinge goes to ``hinge_end`` =
        (X, Y, X', Y') at the step's end along a cubic; ``self.reaction`` is the
        step-average force on the tendon and ``self.impedance`` its derivative in
        ``hinge_end``. ``hinge="mixed"``: the hinge height goes to ``hinge_end``'s
        (X, X') along a cubic, the lateral force ``top_force[1]`` is held, and
        ``self.reaction`` is (step-average top tension, that lateral force).

        Raises ``ModelAssumptionError`` (pitch, submergence, a state no longer finite) or
        ``ConvergenceError`` (the Newton iteration of a substep); the state is then unchanged.
        """
        p = self.props
        sea = sea if sea is not None else SeaAtHull(n_strips=p.n_strips)
        n_sub = max(1, math.ceil(dt_macro / p.max_substep - 1e-9))
        f = (np.array([float(top_force[0]), float(top_force[1])]) if self._mode in (FREE, MIXED)
             else np.zeros(2))
        ends = np.zeros(4) if hinge_end is None else np.array(hinge_end, dtype=float)
        q, qd, a = np.empty(3), np.empty(3), np.empty(3)
        reaction, impedance = np.zeros(2), np.zeros((2, 4))
        sq, sp = np.zeros((2, 2)), np.zeros((2, 2))
        end_eval, M_end = np.empty(9), np.empty((3, 3))
        sx, sy = np.empty(p.n_strips), np.empty(p.n_strips)
        bad, worst, L0, finite, in_range = hull_step(
            self._mode, self._hp, self.q, self.qd, float(dt_macro), n_sub, f, sea.eta, sea.eta_rate, *sea.arrays(),
            ends, self.max_newton, self.newton_tol, q, qd, a, reaction, impedance, sq, sp, end_eval, M_end, sx, sy)
        if not in_range:            # the message of whichever check fails, the start first
            check_submergence_length(p, L0, self.q[2], self.t)
        t1 = self.t + dt_macro
        if not finite:
            raise ModelAssumptionError("hull state is no longer finite", time=t1, where="hull")
        if bad and worst > self.newton_fail_tol:
            raise ConvergenceError(f"Newton iteration of the hull's pitch did not converge in {self.max_newton} "
                                   f"passes (last relative update {worst:.3g} > newton_fail_tol "
                                   f"{self.newton_fail_tol:g}) in {bad} of {n_sub} substeps", time=t1, where="hull")
        if not in_range:
            check_submergence_length(p, end_eval[0], q[2], t1)
        self.newton_unconverged += bad
        self.newton_worst = max(self.newton_worst, worst)
        self.q, self.qd, self.qdd = q, qd, a
        self.end_eval, self.end_mass = end_eval, M_end
        self.end_strips = (sx, sy)
        self.t = t1
        self.reaction = reaction
        self.top_force = reaction if self._mode != FREE else f
        if self._mode == PRESCRIBED:
            self.impedance = impedance
        self.compliance = StepCompliance(position=sq, velocity=sp)
        return self.compliance

    def tension_demand(self, eta: float = 0.0, kin: StripKinematics | None = None, Q=None) -> float:
        """Vertical force [N] the hull would pull the tendon up with if its hinge stood still:
        Fb - M g + F_fl,x + M a cos(phi) phi'^2 + (M a sin phi) phi'' (paper eq. 30 with Lx'' = 0).
        ``Q``: the generalised forces at the current state, if already known."""
        p = self.props
        if Q is None:
            kin = kin if kin is not None else StripKinematics.still(p.n_strips)
            Q = self.forces(self.q, self.qd, eta, kin)[0]
        return float(Q[0] + p.mass * p.cm_height * math.sin(self.q[2]) * self.qdd[2])
