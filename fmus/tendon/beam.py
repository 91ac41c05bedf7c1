"""The tendon as a tensioned, inextensible Euler-Bernoulli beam (paper sections 3-4), in finite differences.

Equation (small slope, rotary inertia neglected):

    m v_tt + EI v_xxxx - (Te v_x)_x = f_y,   Te(s) = T_top + q (l - s)

Discretisation. N segments of length ds = l/N, nodes s_i = i ds; node 0 is
the anchor (v = 0) and the unknowns are v_1..v_N, node N being the top
(the hinge). The discrete equations are the Euler-Lagrange equations of
the discrete energy

    U = 1/2 sum_j Te_j ((v_j - v_{j-1})/ds)^2 ds + 1/2 sum_{i=1}^{N-1} EI kappa_i^2 ds,
    kappa_i = (v_{i+1} - 2 v_i + v_{i-1}) / ds^2,

with lumped masses m ds (m ds/2 at the top). Leaving kappa_0 and kappa_N
out of U is the zero-moment (pin) condition at both ends; the top's lateral
force balance with the hinge force is the natural boundary condition of U.
This is the paper's route (Hamilton's principle), applied to the
discretised energy: both stiffness terms are second-order accurate and the
discrete system conserves its energy exactly when undamped.

Why Te uses the arc length to the top, l - s, rather than Lx - x: the work
of the top tension and of the net buoyancy through the setdown
x(s) = s - 1/2 int_0^s v_x^2 is exactly 1/2 int (T_top + q (l - s)) v_x^2 ds;
the two forms differ at fourth order in the slope, beyond the model's
accuracy, and this one keeps the discrete system variational.

Time integration: Newmark's average-acceleration rule (trapezoidal,
gamma = 1/2, beta = 1/4) on substeps of at most ``max_substep``: implicit,
unconditionally stable for the linear part (the tendon's highest discrete
frequencies, hundreds of rad/s at 200 nodes, do not limit the step),
second-order accurate, no numerical damping, and it conserves the energy of
the undamped linear system to rounding. The quadratic drag is implicit too,
solved by Newton's method on the pentadiagonal system (a banded LU in the
compiled kernel ``beam_step``; the matrix is symmetric positive definite). The same factorised
matrix gives the tangent of the step map with respect to the top force:
the step compliance needed by the interface-Jacobian coupling, for free.

Over a macro step the top force is held, and the fluid kinematics are
extrapolated from their start values with their time derivatives
(u(t) = u_n + du_n (t - t_n) [+ ddu_n (t - t_n)^2 / 2 when the rate of the
acceleration is given], see ``NodeKinematics.at``).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import solve_banded

from fmus.common.checks import ConvergenceError, ModelAssumptionError
from fmus.common.jit import kernel
from fmus.common.time_integration import TRAPEZOIDAL, hermite
from fmus.common.morison import morison_constants, morison_normal, morison_point
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.common.hinge import StepCompliance
from fmus.tendon.properties import TendonProperties

__all__ = ["BeamTendon"]

_BW = 2  # half-bandwidth of the stiffness matrix (bending couples nodes two apart)


def _to_band(A: np.ndarray, u: int = _BW) -> np.ndarray:
    n = A.shape[0]
    ab = np.zeros((2 * u + 1, n))
    for k in range(-u, u + 1):
        d = np.diagonal(A, k)
        if k >= 0:
            ab[u - k, k:] = d
        else:
            ab[u - k, :n + k] = d
    return ab


def _band_matvec(ab: np.ndarray, x: np.ndarray, u: int = _BW) -> np.ndarray:
    """A @ x [N] for A in LAPACK band storage ab[u + i - j, j] = A[i, j], x of shape (n,)."""
    x = np.ascontiguousarray(x, dtype=float)
    y = np.empty(x.size)
    _band_mv(np.ascontiguousarray(ab), x, y, u)
    return y


@kernel
def _band_mv(ab, x, y, u):
    """y = A x for A in band storage ab[u + i - j, j] = A[i, j] (x, y of shape (n,))."""
    n = x.size
    for i in range(n):
        acc = 0.0
        for j in range(max(0, i - u), min(n, i + u + 1)):
            acc += ab[u + i - j, j] * x[j]
        y[i] = acc


@kernel
def _band_lu(ab, u):
    """In-place LU factors (no pivoting) of a banded matrix; the tendon's Newton matrix is
    symmetric positive definite (positive effective tension, positive mass, drag damping), where
    elimination without pivoting is stable."""
    n = ab.shape[1]
    for k in range(n):
        piv = ab[u, k]
        if not piv > 0.0:
            return k + 1
        for i in range(k + 1, min(k + u, n - 1) + 1):
            l = ab[u + i - k, k] / piv
            ab[u + i - k, k] = l
            for j in range(k + 1, min(k + u, n - 1) + 1):
                ab[u + i - j, j] -= l * ab[u + k - j, j]
    return 0


@kernel
def _band_lu_solve(lu, b, x, u):
    """x = A^-1 b from ``_band_lu`` factors (b, x of shape (n,))."""
    n = b.size
    for i in range(n):
        acc = b[i]
        for k in range(max(0, i - u), i):
            acc -= lu[u + i - k, k] * x[k]
        x[i] = acc
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for j in range(i + 1, min(n, i + u + 1)):
            acc -= lu[u + i - j, j] * x[j]
        x[i] = acc / lu[u, i]


@kernel
def _node_slopes(v, ds, out):
    """v_x at nodes 1..N: central differences, one-sided at the top (v_0 = 0 at the anchor)."""
    N = v.size
    for i in range(N - 1):
        prev = v[i - 1] if i > 0 else 0.0
        out[i] = (v[i + 1] - prev) / (2 * ds)
    out[N - 1] = (v[N - 1] - (v[N - 2] if N > 1 else 0.0)) / ds


@kernel
def beam_step(K_unit, K_fixed, mass, load_length, ds, fx, fy, dt_macro, n_sub, rayleigh_beta, kd, ki, drag,
              u, w, du, dw, ddu, ddw, v0, vt0, max_newton, newton_tol, accel_ref, v_out, vt_out, a_out, cx, cv,
              top, prescribed, path, reaction):
    """One macro step of ``BeamTendon.advance``, compiled: Newmark (trapezoidal) substeps, Newton on the
    implicit drag with the banded Newton matrix, and the tangent of the end state in the top force.

    With ``prescribed`` the top's surge follows the cubic Hermite ``path`` (v0, v0', v1, v1') instead
    of the force ``fy``: the top node leaves the unknowns (a Dirichlet condition), and ``reaction[0]``
    is the step-average lateral force of the hull on the top that moves it so (the trapezoidal rule
    over the substeps, the top node's own inertia and load included); no tangent is formed.

    A substep's Newton iteration ends when its update is below ``newton_tol`` times the larger of
    the largest acceleration and ``accel_ref`` [m/s2] (g: near a static state the accelerations
    vanish and a purely relative test would ask for updates below rounding).
    Writes the end state, the step compliance (cx = d(Lx, v_N)/d(fx, fy), cv its rate) and the top's
    state top = (Lx, v_N, dLx/dt, dv_N/dt). Returns (substeps whose Newton ended above newton_tol,
    their largest last relative update, info), info being 0, -1 where the end state is not finite,
    or the 1-based row where the Newton matrix lost positive definiteness.
    """
    BW = 2
    N = v0.size
    dt = dt_macro / n_sub
    K = fx * K_unit + K_fixed
    rb = rayleigh_beta
    M = mass
    v, vt = v0.copy(), vt0.copy()
    slope = np.empty(N)
    ut, wt, dut, dwt = np.empty(N), np.empty(N), np.empty(N), np.empty(N)
    F, dFdv = np.empty(N), np.empty(N)
    tmp, tmp2 = np.empty(N), np.empty(N)
    # consistent start acceleration with this step's force and fluid state
    _node_slopes(v, ds, slope)
    for i in range(N):
        f, dfdv, _ = morison_point(u[i], w[i], du[i], dw[i], vt[i], slope[i], kd, ki)
        F[i], dFdv[i] = f * load_length[i], dfdv * load_length[i]
        tmp[i] = v[i] + rb * vt[i]
    _band_mv(K, tmp, tmp2, BW)
    a = np.empty(N)
    for i in range(N):
        a[i] = ((fy if i == N - 1 else 0.0) + F[i] - tmp2[i]) / M[i]
    # a prescribed top: the path's acceleration, and the force it takes at the start
    nf = N - 1 if prescribed else N
    hb = np.empty((3, 4))
    yp = vp = 0.0
    impulse = 0.0
    if prescribed:
        hermite(0.0, dt_macro, hb)
        a[N - 1] = path[0] * hb[2, 0] + path[1] * hb[2, 1] + path[2] * hb[2, 2] + path[3] * hb[2, 3]
        impulse = 0.5 * dt * (M[N - 1] * a[N - 1] + tmp2[N - 1] - F[N - 1])
    # tangent w.r.t. (fx, fy): columns 0 = fx (tension), 1 = fy (lateral)
    sv, svt, sa = np.zeros((N, 2)), np.zeros((N, 2)), np.empty((N, 2))
    _band_mv(K_unit, tmp, tmp2, BW)
    for i in range(N):
        sa[i, 0] = -tmp2[i] / M[i]
        sa[i, 1] = (1.0 if i == N - 1 else 0.0) / M[i]
    J = np.empty_like(K)
    R, da = np.empty(N), np.empty(N)
    vh, vth, a1, v1, vt1 = np.empty(N), np.empty(N), np.empty(N), np.empty(N), np.empty(N)
    svh, svth = np.empty((N, 2)), np.empty((N, 2))
    # the trapezoidal rule (fmus/common/time_integration.py): with beta = 1/4 and gamma = 1/2 the
    # predictor's (1/2 - beta) dt^2 and the corrector's beta dt^2 are both c1, (1 - gamma) dt and
    # gamma dt both cg (powers of two: the same bits as any order of the products)
    nb, ng = TRAPEZOIDAL
    c1 = nb * dt * dt
    cg = ng * dt
    unconverged = 0
    worst = 0.0
    for k in range(n_sub):
        tau = (k + 1) * dt
        h = 0.5 * tau * tau
        for i in range(N):
            ut[i] = u[i] + du[i] * tau + ddu[i] * h
            wt[i] = w[i] + dw[i] * tau + ddw[i] * h
            dut[i] = du[i] + ddu[i] * tau
            dwt[i] = dw[i] + ddw[i] * tau
            vh[i] = v[i] + dt * vt[i] + c1 * a[i]
            vth[i] = vt[i] + cg * a[i]
            a1[i] = a[i]
        if prescribed:
            hermite(tau / dt_macro, dt_macro, hb)
            yp = path[0] * hb[0, 0] + path[1] * hb[0, 1] + path[2] * hb[0, 2] + path[3] * hb[0, 3]
            vp = path[0] * hb[1, 0] + path[1] * hb[1, 1] + path[2] * hb[1, 2] + path[3] * hb[1, 3]
            a1[N - 1] = path[0] * hb[2, 0] + path[1] * hb[2, 1] + path[2] * hb[2, 2] + path[3] * hb[2, 3]
        _node_slopes(v, ds, slope)
        converged = False
        rel = 0.0
        # Newton with backtracking: the residual is the gradient of a strictly convex function (the
        # drag is monotone in the node velocity), so halving an update that raised the residual makes
        # the iteration converge where plain Newton can cycle (a relative velocity flipping sign)
        res_prev = np.inf
        backtracks = 0
        for _ in range(max_newton):
            res = 0.0
            for i in range(N):
                v1[i] = vh[i] + c1 * a1[i]
                vt1[i] = vth[i] + cg * a1[i]
                if i == nf:
                    v1[i], vt1[i] = yp, vp
                f, dfdv, _ = morison_point(ut[i], wt[i], dut[i], dwt[i], vt1[i], slope[i], kd, ki)
                F[i], dFdv[i] = f * load_length[i], dfdv * load_length[i]
                tmp[i] = v1[i] + rb * vt1[i]
            _band_mv(K, tmp, tmp2, BW)
            for i in range(nf):
                R[i] = -(M[i] * a1[i] + tmp2[i] - F[i] - (fy if i == N - 1 else 0.0))
                res += R[i] * R[i] / M[i]
            if res > res_prev and backtracks < 20:
                for i in range(nf):
                    da[i] *= 0.5
                    a1[i] -= da[i]
                backtracks += 1
                continue
            res_prev = res
            cK = c1 + cg * rb
            for r in range(2 * BW + 1):
                for j in range(N):
                    J[r, j] = cK * K[r, j]
            for j in range(N):
                J[BW, j] += M[j] - cg * dFdv[j]
            info = _band_lu(J[:, :nf], BW)
            if info:
                return unconverged, worst, info
            _band_lu_solve(J[:, :nf], R[:nf], da[:nf], BW)
            dmax = 0.0
            amax = 0.0
            for i in range(nf):
                a1[i] += da[i]
                dmax = max(dmax, abs(da[i]))
                amax = max(amax, abs(a1[i]))
            rel = dmax / (amax + accel_ref)
            if not drag or dmax <= newton_tol * (amax + accel_ref):
                converged = True
                break
        if not converged:
            unconverged += 1
            worst = max(worst, rel)
        for i in range(N):
            v1[i] = vh[i] + c1 * a1[i]
            vt1[i] = vth[i] + cg * a1[i]
            if i == nf:
                v1[i], vt1[i] = yp, vp
            tmp[i] = v1[i] + rb * vt1[i]
        if prescribed:
            # the top's force balance at the substep's end (its load depends on its own, given, velocity
            # and the step's slopes only: the last Newton pass's F is exact there)
            ftop = M[N - 1] * a1[N - 1] - F[N - 1]
            for j in range(max(0, N - 1 - BW), N):
                ftop += K[BW + N - 1 - j, j] * tmp[j]
            impulse += (0.5 * dt if k == n_sub - 1 else dt) * ftop
        # tangent: same matrix, linear in the sensitivities
        _band_mv(K_unit, tmp, tmp2, BW)
        for col in range(2 if not prescribed else 0):
            for i in range(N):
                svh[i, col] = sv[i, col] + dt * svt[i, col] + c1 * sa[i, col]
                svth[i, col] = svt[i, col] + cg * sa[i, col]
                tmp[i] = svh[i, col] + rb * svth[i, col]
            _band_mv(K, tmp, R, BW)
            for i in range(N):
                dr = -tmp2[i] if col == 0 else (1.0 if i == N - 1 else 0.0)
                R[i] = dr - R[i] + dFdv[i] * svth[i, col]
            _band_lu_solve(J, R, da, BW)
            for i in range(N):
                sa[i, col] = da[i]
                sv[i, col] = svh[i, col] + c1 * da[i]
                svt[i, col] = svth[i, col] + cg * da[i]
        for i in range(N):
            v[i], vt[i], a[i] = v1[i], vt1[i], a1[i]
    v_out[:] = v
    vt_out[:] = vt
    a_out[:] = a
    # top height Lx = l - 1/2 sum g^2 ds and its rate, differentiated along the tangent
    dLx0 = dLx1 = dLxt0 = dLxt1 = 0.0
    g2 = ggd = 0.0
    for j in range(N):
        prev, prevt = (v[j - 1], vt[j - 1]) if j > 0 else (0.0, 0.0)
        g = (v[j] - prev) / ds
        gd = (vt[j] - prevt) / ds
        gs0 = (sv[j, 0] - (sv[j - 1, 0] if j > 0 else 0.0)) / ds
        gs1 = (sv[j, 1] - (sv[j - 1, 1] if j > 0 else 0.0)) / ds
        gst0 = (svt[j, 0] - (svt[j - 1, 0] if j > 0 else 0.0)) / ds
        gst1 = (svt[j, 1] - (svt[j - 1, 1] if j > 0 else 0.0)) / ds
        g2 += g * g
        ggd += g * gd
        dLx0 += g * gs0
        dLx1 += g * gs1
        dLxt0 += gd * gs0 + g * gst0
        dLxt1 += gd * gs1 + g * gst1
    cx[0, 0], cx[0, 1] = -dLx0 * ds, -dLx1 * ds
    cx[1, 0], cx[1, 1] = sv[N - 1, 0], sv[N - 1, 1]
    cv[0, 0], cv[0, 1] = -dLxt0 * ds, -dLxt1 * ds
    cv[1, 0], cv[1, 1] = svt[N - 1, 0], svt[N - 1, 1]
    # top height Lx = l - 1/2 sum g^2 ds (the caller adds l) and its rate
    top[0], top[1] = -0.5 * g2 * ds, v[N - 1]
    top[2], top[3] = -ggd * ds, vt[N - 1]
    reaction[0] = impulse / dt_macro if prescribed else fy
    for i in range(N):
        if not (math.isfinite(v[i]) and math.isfinite(vt[i])):
            return unconverged, worst, -(i + 1)
    return unconverged, worst, 0


class BeamTendon:
    """Nonlinear finite-difference beam tendon, pinned at the anchor, free (hinged to the hull) at the top.

    State: lateral displacement ``v`` [m], velocity ``v_t`` [m/s] and
    acceleration ``v_tt`` [m/s2] at nodes 1..N, and the time ``t`` [s].
    """

    def __init__(self, props: TendonProperties = TendonProperties(), top_tension: float = 5.33e7):
        self.props = props
        N = props.n_segments
        self.N = N
        self.ds = ds = props.length / N
        self.s = ds * np.arange(1, N + 1)                 # arc length of nodes 1..N [m]
        self.s_mid = ds * (np.arange(1, N + 1) - 0.5)    # segment midpoints [m]
        m = props.mass_per_length
        self.mass = np.full(N, m * ds)
        self.mass[-1] = 0.5 * m * ds
        self.load_length = np.full(N, ds)                 # length that each node's load acts on
        self.load_length[-1] = 0.5 * ds
        # G maps v_1..v_N to segment slopes; D to curvatures at the interior nodes.
        G = (np.eye(N) - np.eye(N, k=-1)) / ds
        D = (np.eye(N - 1, N, k=-1) - 2 * np.eye(N - 1, N) + np.eye(N - 1, N, k=1)) / ds**2
        self._G = G
        self._K_unit = _to_band(G.T @ (ds * G))                     # per newton of top tension
        te_buoyancy = props.net_buoyancy * (props.length - self.s_mid)   # q (l - s) per segment [N]
        self._K_fixed = _to_band(G.T @ ((ds * te_buoyancy)[:, None] * G) + props.EI * ds * (D.T @ D))
        self.t = 0.0
        self.v = np.zeros(N)
        self.v_t = np.zeros(N)
        self.v_tt = np.zeros(N)
        self.top_force = np.array([float(top_tension), 0.0])
        self.max_newton = 30
        self.newton_tol = 1e-10  # change of the accelerations, relative to max(|a|, g), that ends the Newton loop
        self.newton_fail_tol = 1e-6  # a last relative update above it fails the step (ConvergenceError)
        self.newton_unconverged = 0  # substeps that ended above newton_tol, since the start
        q = props.net_buoyancy
        self._te_min_offset = q * (props.length - self.s_mid[N - 1 if q >= 0.0 else 0])  # least Te - T_top [N]
        self._top = None             # (Lx, v_N, dLx/dt, dv_N/dt) after a step, from the kernel,
        self._top_v = None           # valid while self.v is the array it was computed with
        self._kd, self._ki = morison_constants(props.outer_diameter, props.water_density, props.CD, props.CM)

    # ------------------------------------------------------------------ matrices
    def stiffness_band(self, top_tension: float) -> np.ndarray:
        """Band storage of K(T_top) [N/m] for nodes 1..N."""
        return top_tension * self._K_unit + self._K_fixed

    def tension_stiffness_product(self, v) -> np.ndarray:
        """K_u v [m]: the stiffness per newton of top tension times the node displacements v [m]
        (twice the setdown's gradient: the setdown is v^T K_u v / 2)."""
        return _band_matvec(self._K_unit, v)

    def fixed_stiffness_product(self, v) -> np.ndarray:
        """K_f v [N]: the stiffness of bending and of the net buoyancy's tension times v [m]."""
        return _band_matvec(self._K_fixed, v)

    def stiffness(self, top_tension: float) -> np.ndarray:
        """Dense K(T_top) [N/m] (for modal analysis and tests)."""
        ab = self.stiffness_band(top_tension)
        n = self.N
        K = np.zeros((n, n))
        for k in range(-_BW, _BW + 1):
            idx = np.arange(max(0, -k), min(n, n - k))
            K[idx, idx + k] = ab[_BW - k, idx + k]
        return K

    def effective_tension(self, top_tension: float | None = None) -> np.ndarray:
        """Te at the segment midpoints [N]."""
        T = self.top_force[0] if top_tension is None else top_tension
        return T + self.props.net_buoyancy * (self.props.length - self.s_mid)

    # ------------------------------------------------------------------ geometry
    def slopes(self, v=None) -> np.ndarray:
        return self._G @ (self.v if v is None else v)

    def node_slopes(self, v) -> np.ndarray:
        """v_x at nodes 1..N: central differences, one-sided at the top."""
        full = np.concatenate([[0.0], v])
        sl = np.empty(self.N)
        sl[:-1] = (full[2:] - full[:-2]) / (2 * self.ds)
        sl[-1] = (full[-1] - full[-2]) / self.ds
        return sl

    def node_heights(self) -> np.ndarray:
        """x(s_i) = s_i - 1/2 int_0^s_i v_x^2 ds [m]: heights of nodes 1..N above the anchor."""
        g = self.slopes()
        return self.s - 0.5 * np.cumsum(g * g) * self.ds

    @property
    def setdown(self) -> float:
        """l - Lx = 1/2 int v_x^2 ds [m]."""
        g = self.slopes()
        return 0.5 * float(g @ g) * self.ds

    @property
    def top_position(self) -> np.ndarray:
        """(Lx, v(Lx)) [m]: height and surge of the top."""
        if self._top is not None and self._top_v is self.v:
            return self._top[:2].copy()
        return np.array([self.props.length - self.setdown, self.v[-1]])

    def top_state(self) -> np.ndarray:
        """(Lx, v(Lx), d Lx/dt, v_t(Lx)) [m, m, m/s, m/s]: the top's position and velocity in one array
        (the kernel's own after a step, not a copy: do not write into it)."""
        if self._top is not None and self._top_v is self.v:
            return self._top
        return np.concatenate([self.top_position, self.top_velocity])

    @property
    def top_velocity(self) -> np.ndarray:
        """(d Lx/dt, v_t(Lx)) [m/s]."""
        if self._top is not None and self._top_v is self.v:
            return self._top[2:].copy()
        g, gd = self.slopes(), self.slopes(self.v_t)
        return np.array([-float(g @ gd) * self.ds, self.v_t[-1]])

    def displacement_at(self, height: float) -> float:
        """Lateral displacement [m] at a height [m] above the anchor (linear between nodes)."""
        x = np.concatenate([[0.0], self.node_heights()])
        return float(np.interp(height, x, np.concatenate([[0.0], self.v])))

    def energy(self) -> tuple[float, float]:
        """(kinetic, strain) energy [J] of the lateral motion, strain at the current top tension."""
        kin = 0.5 * float(self.v_t @ (self.mass * self.v_t))
        strain = 0.5 * float(self.v @ _band_matvec(self.stiffness_band(self.top_force[0]), self.v))
        return kin, strain

    # ------------------------------------------------------------------ statics and modes
    def static_shape(self, top_offset: float, top_tension: float) -> np.ndarray:
        """Static shape [m] with the top displaced by ``top_offset`` [m] under a lateral top force only."""
        unit = solve_banded((_BW, _BW), self.stiffness_band(top_tension), np.eye(self.N)[-1])
        return top_offset * unit / unit[-1]

    def static_deflection(self, load_per_length, top_tension: float, top_fixed: bool = True) -> np.ndarray:
        """Static deflection [m] under a lateral load [N/m] at the nodes; top held laterally if ``top_fixed``."""
        f = np.broadcast_to(np.asarray(load_per_length, dtype=float), (self.N,)) * self.load_length
        K = self.stiffness(top_tension)
        if top_fixed:
            v = np.zeros(self.N)
            v[:-1] = np.linalg.solve(K[:-1, :-1], f[:-1])
            return v
        return np.linalg.solve(K, f)

    def modes(self, top_tension: float, top_fixed: bool = True, extra_top_mass: float = 0.0):
        """Natural frequencies [rad/s] and mode shapes of the undamped lateral motion (ascending)."""
        from scipy.linalg import eigh
        K = self.stiffness(top_tension)
        M = self.mass.copy()
        M[-1] += extra_top_mass
        if top_fixed:
            K, M = K[:-1, :-1], M[:-1]
        w2, vecs = eigh(K, np.diag(M))
        return np.sqrt(np.maximum(w2, 0.0)), vecs

    # ------------------------------------------------------------------ state
    def set_state(self, v, v_t=None, t: float = 0.0, top_force=None):
        self.v = np.array(v, dtype=float)
        self.v_t = np.zeros(self.N) if v_t is None else np.array(v_t, dtype=float)
        self.t = float(t)
        if top_force is not None:
            self.top_force = np.array(top_force, dtype=float)
        self.v_tt = np.zeros(self.N)

    def get_state(self) -> dict:
        return {"t": self.t, "v": self.v.copy(), "v_t": self.v_t.copy(), "v_tt": self.v_tt.copy(),
                "top_force": self.top_force.copy(),
                "top": self._top if self._top is not None and self._top_v is self.v else None}

    def restore(self, state: dict):
        self.t = float(state["t"])
        self.v = np.array(state["v"], dtype=float)
        self.v_t = np.array(state["v_t"], dtype=float)
        self.v_tt = np.array(state["v_tt"], dtype=float)
        self.top_force = np.array(state["top_force"], dtype=float)
        self._top = state.get("top")
        self._top_v = self.v

    # ------------------------------------------------------------------ dynamics
    def fluid_loads(self, kin, tau, v_t, slope):
        """Morison loads on the nodes [N] and their derivative in the node velocities [N s/m], for
        kinematics ``kin`` extrapolated ``tau`` [s], node velocities ``v_t`` [m/s] and slopes [-]."""
        p = self.props
        u, w, du, dw = kin.at(tau)
        f, dfdv = morison_normal(u, w, du, dw, v_t, slope, p.outer_diameter, p.water_density, p.CD, p.CM)
        return f * self.load_length, dfdv * self.load_length

    def check_tension(self, top_tension: float):
        # Te = T_top + q (l - s) is linear in s: its least value is at an end segment
        if top_tension + self._te_min_offset < 0.0:
            te = self.effective_tension(top_tension)
            j = int(np.argmin(te))
            raise ModelAssumptionError(
                f"tendon slack: effective tension {te[j]:.4g} N < 0 (top tension {top_tension:.4g} N)",
                time=self.t, where=f"height {self.s_mid[j]:.1f} m above the anchor")

    def advance(self, dt_macro: float, top_force, kinematics: NodeKinematics | None = None,
                top_path=None) -> StepCompliance:
        """Advance by ``dt_macro`` [s] with the top force (fx, fy) [N] held; return the step compliance.

        With ``top_path`` = (surge, lateral velocity) [m, m/s] at the step's end, the top's surge
        follows the cubic from its present state to it instead, ``fy`` is ignored, and
        ``top_force[1]`` becomes the step-average lateral force that moved it (the compliance
        returned is zero: a motion-driven tendon has none to give).

        Raises :class:`ModelAssumptionError` when the tendon goes slack or the state stops being
        finite, :class:`ConvergenceError` when the drag's Newton iteration does not converge; the
        state is then that of the step's start.
        """
        p = self.props
        N = self.N
        fx, fy = float(top_force[0]), float(top_force[1])
        self.check_tension(fx)
        n_sub = max(1, math.ceil(dt_macro / p.max_substep - 1e-9))
        kin = kinematics if kinematics is not None else NodeKinematics.still(N)
        f = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
        zero = np.zeros(N)
        ddu = zero if kin.ddu is None else f(kin.ddu)
        ddw = zero if kin.ddw is None else f(kin.ddw)
        v, vt, a = np.empty(N), np.empty(N), np.empty(N)
        cx, cv, top = np.empty((2, 2)), np.empty((2, 2)), np.empty(4)
        path = np.zeros(4) if top_path is None else \
            np.array([self.v[-1], self.v_t[-1], float(top_path[0]), float(top_path[1])])
        reaction = np.empty(1)
        bad, worst, info = beam_step(self._K_unit, self._K_fixed, self.mass, self.load_length, self.ds, fx, fy,
                                     float(dt_macro), n_sub, p.rayleigh_beta, self._kd, self._ki, p.CD != 0.0,
                                     f(kin.u), f(kin.w), f(kin.du), f(kin.dw), ddu, ddw, self.v, self.v_t,
                                     self.max_newton, self.newton_tol, p.g, v, vt, a, cx, cv, top,
                                     top_path is not None, path, reaction)
        t1 = self.t + dt_macro
        if info > 0:
            raise ModelAssumptionError("tendon Newton matrix not positive definite (compressive effective "
                                       "tension or negative mass)", time=t1,
                                       where=f"node at height {self.s[info - 1]:.1f} m")
        if info < 0:
            raise ModelAssumptionError("tendon state is no longer finite", time=t1,
                                       where=f"node at height {self.s[-info - 1]:.1f} m")
        if bad and worst > self.newton_fail_tol:
            raise ConvergenceError(f"Newton iteration of the tendon's drag did not converge in {self.max_newton} "
                                   f"passes (last relative update {worst:.3g} > newton_fail_tol "
                                   f"{self.newton_fail_tol:g}) in {bad} of {n_sub} substeps", time=t1, where="tendon")
        self.newton_unconverged += bad
        self.v, self.v_t, self.v_tt = v, vt, a
        top[0] += p.length
        self._top, self._top_v = top, v
        self.t = t1
        self.top_force = np.array([fx, reaction[0]])
        return StepCompliance(position=cx, velocity=cv)
