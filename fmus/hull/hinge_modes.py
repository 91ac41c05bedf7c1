"""The hull's three hinge modes, each a small set of compiled strategies that ``hull_step`` calls.

Each mode answers the same four questions of one macro step
(``fmus/hull/pitch_dynamics.py``, ``hull_step``):

1. *start*: the consistent start acceleration, and the start of the
   sensitivities the mode reports;
2. *update*: which accelerations a Newton pass corrects;
3. *sensitivities*: after each substep, the step compliance (free) or the
   impulse and its derivative in the end state (prescribed);
4. *reaction*: the force on the tendon top the step reports.

- ``free`` (``FREE``): the hinge force is held; all three coordinates move;
  the step compliance d(hinge state)/d(force) comes out.
- ``fixed`` (``FIXED``): the hinge stands still; only the pitch moves; the
  hinge reaction comes out.
- ``prescribed`` (``PRESCRIBED``): the hinge follows the cubic Hermite path
  to a given end state; only the pitch is integrated; the step-average force
  on the tendon and its derivative in the end state (the impedance) come out.
- ``mixed`` (``MIXED``): the hinge height follows the Hermite path to a given
  end height (the tendon's, whose inextensible length sets it), the lateral
  hinge force is held (the tendon's reaction); surge and pitch are
  integrated; the step-average top tension comes out. The partner of a
  tendon that takes the hull's lateral motion (``fmus/tendon/beam.py``,
  ``top_path``): the explicit pairing that is stable for a heavy hull
  (docs/coupling.md).
"""
from __future__ import annotations


from fmus.common.jit import kernel
from fmus.common.time_integration import hermite, newmark_predictor
from fmus.hull.small_linalg import dot, matmul, solve3m, solve3v

__all__ = ["HINGE_MODES", "FREE", "FIXED", "PRESCRIBED", "MIXED", "PRESCRIBED_COORDINATES"]

HINGE_MODES = ("free", "fixed", "prescribed", "mixed")
FREE, FIXED, PRESCRIBED, MIXED = 0, 1, 2, 3
# how many of the leading coordinates (X, Y) follow the path, per mode
PRESCRIBED_COORDINATES = (0, 0, 2, 1)


# ---------------------------------------------------------------------- free: force in, motion out
@kernel
def free_start(Mm, Q0, Qh, B, a, sa):
    """a = M^-1 (Q + Qh); the acceleration's sensitivity to the hinge force, sa = M^-1 B."""
    solve3v(Mm, Q0 + Qh, a)
    solve3m(Mm, B, sa)


@kernel
def free_update(J, R, da):
    """All three accelerations move."""
    solve3v(J, -R, da)


@kernel
def free_sensitivities(sq, sp, sa, K, Cn, B, J, alpha, dt, beta, gamma, cq, cv):
    """The state's sensitivity to the held hinge force, one substep on (linear in the force, with the
    consistent tangent J): returns the new (sq, sp); sa is updated in place."""
    sqh, sph = newmark_predictor(sq, sp, sa, dt, beta, gamma)
    rhs = B - (1 + alpha) * (matmul(K, sqh) + matmul(Cn, sph)) + alpha * (matmul(K, sq) + matmul(Cn, sp))
    solve3m(J, rhs, sa)
    return sqh + cq * sa, sph + cv * sa


# ---------------------------------------------------------------------- fixed: hinge held, reaction out
@kernel
def fixed_start(Mm, Q0, Qh, a):
    """Only the pitch accelerates."""
    a[2] = (Q0[2] + Qh[2]) / Mm[2, 2]


@kernel
def pitch_update(J, R, da):
    """Only the pitch's acceleration moves (fixed and prescribed hinges)."""
    da[0] = 0.0
    da[1] = 0.0
    da[2] = -R[2] / J[2, 2]


@kernel
def fixed_reaction(M_end, a, Q1, reaction):
    """The hinge supplies what the X and Y rows lack: reaction R on the hull = M a - Q; on the tendon -R."""
    Rh = matmul(M_end, a) - Q1
    reaction[0], reaction[1] = -Rh[0], -Rh[1]


# ---------------------------------------------------------------------- mixed: height and lateral force in
@kernel
def mixed_start(Mm, Q0, Qh, path, hb, dt, dt_macro, a, impulse):
    """The hinge height's acceleration on its path; surge and pitch accelerate under the held lateral
    force; the tension impulse's first trapezoid."""
    hermite(0.0, dt_macro, hb)
    a[0] = dot(path[0], hb[2])
    r1 = Q0[1] + Qh[1] - Mm[1, 0] * a[0]
    r2 = Q0[2] + Qh[2] - Mm[2, 0] * a[0]
    det = Mm[1, 1] * Mm[2, 2] - Mm[1, 2] * Mm[2, 1]
    a[1] = (Mm[2, 2] * r1 - Mm[1, 2] * r2) / det
    a[2] = (Mm[1, 1] * r2 - Mm[2, 1] * r1) / det
    impulse[0] = 0.5 * dt * (Mm[0, 0] * a[0] + Mm[0, 1] * a[1] + Mm[0, 2] * a[2] - Q0[0])


@kernel
def mixed_update(J, R, da):
    """Surge and pitch accelerations move; the height's is the path's."""
    det = J[1, 1] * J[2, 2] - J[1, 2] * J[2, 1]
    da[0] = 0.0
    da[1] = (-J[2, 2] * R[1] + J[1, 2] * R[2]) / det
    da[2] = (-J[1, 1] * R[2] + J[2, 1] * R[1]) / det


@kernel
def mixed_impulse(last, M1, a1, Q1, dt, impulse):
    """The vertical reaction's trapezoid of this substep (half weight on the ``last``)."""
    wgt = 0.5 * dt if last else dt
    impulse[0] += wgt * (M1[0, 0] * a1[0] + M1[0, 1] * a1[1] + M1[0, 2] * a1[2] - Q1[0])


# ---------------------------------------------------------------------- prescribed: motion in, force out
@kernel
def prescribed_start(Mm, Q0, path, hb, dt, dt_macro, a, impulse, dimpulse, sphia, dqa):
    """The hinge's acceleration on the path, the pitch's consistent with it; the impulse's first
    trapezoid and its derivative in the end state."""
    hermite(0.0, dt_macro, hb)
    a[0] = dot(path[0], hb[2])
    a[1] = dot(path[1], hb[2])
    a[2] = (Q0[2] - (Mm[2, 0] * a[0] + Mm[2, 1] * a[1])) / Mm[2, 2]
    react0 = matmul(Mm, a) - Q0
    impulse[0] = 0.5 * dt * react0[0]
    impulse[1] = 0.5 * dt * react0[1]
    # at the start the hinge position and velocity are given, but its acceleration on the cubic
    # (and so the consistent pitch acceleration) depends on the end state
    dqa[0, 0], dqa[0, 2] = hb[2, 2], hb[2, 3]
    dqa[1, 1], dqa[1, 3] = hb[2, 2], hb[2, 3]
    for j in range(4):
        sphia[j] = -(Mm[2, 0] * dqa[0, j] + Mm[2, 1] * dqa[1, j]) / Mm[2, 2]
        dqa[2, j] = sphia[j]
    mq = matmul(Mm, dqa)
    for j in range(4):
        dimpulse[0, j] = 0.5 * dt * mq[0, j]
        dimpulse[1, j] = 0.5 * dt * mq[1, j]


@kernel
def prescribed_path(path, hb, tau, dt_macro, xh, vh, ah):
    """The hinge's position, velocity and acceleration on the path at tau [s] into the step."""
    hermite(tau / dt_macro, dt_macro, hb)
    for i in range(2):
        xh[i] = dot(path[i], hb[0])
        vh[i] = dot(path[i], hb[1])
        ah[i] = dot(path[i], hb[2])


@kernel
def prescribed_sensitivities(last, hb, dq, dqd, dqa, sphi, sphid, sphia, M1, K, Cn, J, a1, Q1, alpha, dt, beta,
                             gamma, cq, cv, impulse, dimpulse):
    """The pitch's sensitivity to the end state, one substep on, and the impulse's trapezoid of this
    substep (half weight on the ``last``) with its derivative: returns the new (sphi, sphid); sphia,
    dq, dqd, dqa, impulse and dimpulse are updated in place."""
    # d(hinge path)/d(end state) at tau: X depends on (x1, v1) of X, Y on those of Y
    for i in range(2):
        dq[i, :] = 0.0
        dqd[i, :] = 0.0
        dqa[i, :] = 0.0
    for i in range(2):
        dq[i, i], dq[i, i + 2] = hb[0, 2], hb[0, 3]
        dqd[i, i], dqd[i, i + 2] = hb[1, 2], hb[1, 3]
        dqa[i, i], dqa[i, i + 2] = hb[2, 2], hb[2, 3]
    sphh, sphdh = newmark_predictor(sphi, sphid, sphia, dt, beta, gamma)
    # pitch row of the linearised residual, with the hinge terms moved to the right
    for j in range(4):
        dq[2, j], dqd[2, j] = sphh[j], sphdh[j]
    for j in range(4):
        rj = -(M1[2, 0] * dqa[0, j] + M1[2, 1] * dqa[1, j])
        kq = 0.0
        for i in range(3):
            kq += K[2, i] * dq[i, j] + Cn[2, i] * dqd[i, j]
        sphia[j] = (rj - (1 + alpha) * kq) / J[2, 2]
    sphi = sphh + cq * sphia
    sphid = sphdh + cv * sphia
    for j in range(4):
        dq[2, j], dqd[2, j], dqa[2, j] = sphi[j], sphid[j], sphia[j]
    react = matmul(M1, a1) - Q1
    wgt = 0.5 * dt if last else dt
    impulse[0] += wgt * react[0]
    impulse[1] += wgt * react[1]
    dreact = matmul(M1, dqa) + matmul(K, dq) + matmul(Cn, dqd)
    for j in range(4):
        dimpulse[0, j] += wgt * dreact[0, j]
        dimpulse[1, j] += wgt * dreact[1, j]
    return sphi, sphid


@kernel
def prescribed_reaction(impulse, dimpulse, dt_macro, reaction, impedance):
    """Reaction on the hull R = M a - Q; the force on the tendon is -R, averaged over the step."""
    reaction[0], reaction[1] = -impulse[0] / dt_macro, -impulse[1] / dt_macro
    for i in range(2):
        for j in range(4):
            impedance[i, j] = -dimpulse[i, j] / dt_macro
