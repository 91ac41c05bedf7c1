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
solved by Newton's method on the pentadiagonal system. The same factorised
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
from scipy.linalg import get_lapack_funcs, solve_banded

from fmus.common.checks import ModelAssumptionError
from fmus.common.morison import morison_normal
from fmus.tendon.interface import NodeKinematics, StepCompliance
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


_GBSV = get_lapack_funcs("gbsv", (np.zeros(1),))


def _band_solve(ab: np.ndarray, work: np.ndarray, rhs: np.ndarray, u: int = _BW) -> np.ndarray:
    """Solve A x = rhs with A in band storage, through LAPACK gbsv directly (scipy's wrapper
    costs four times the solve at these sizes). ``work`` has 3u+1 rows."""
    work[:u] = 0.0
    work[u:] = ab
    _, _, x, info = _GBSV(u, u, work, rhs, overwrite_ab=1, overwrite_b=0)
    if info != 0:
        raise np.linalg.LinAlgError(f"singular tendon matrix (gbsv info {info})")
    return x


def _band_matvec(ab: np.ndarray, x: np.ndarray, u: int = _BW) -> np.ndarray:
    """A @ x for A in LAPACK band storage ab[u + i - j, j] = A[i, j]; x may be (n,) or (n, k)."""
    y = ab[u][:, None] * x if x.ndim == 2 else ab[u] * x
    for k in range(1, u + 1):
        up, lo = ab[u - k, k:], ab[u + k, :-k]
        if x.ndim == 2:
            up, lo = up[:, None], lo[:, None]
        y[:-k] += up * x[k:]
        y[k:] += lo * x[:-k]
    return y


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
        self.max_newton = 8
        self.newton_tol = 1e-10  # relative change of the accelerations that ends the Newton loop

    # ------------------------------------------------------------------ matrices
    def stiffness_band(self, top_tension: float) -> np.ndarray:
        """Band storage of K(T_top) [N/m] for nodes 1..N."""
        return top_tension * self._K_unit + self._K_fixed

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
        return np.array([self.props.length - self.setdown, self.v[-1]])

    @property
    def top_velocity(self) -> np.ndarray:
        """(d Lx/dt, v_t(Lx)) [m/s]."""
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
                "top_force": self.top_force.copy()}

    def restore(self, state: dict):
        self.t = float(state["t"])
        self.v = np.array(state["v"], dtype=float)
        self.v_t = np.array(state["v_t"], dtype=float)
        self.v_tt = np.array(state["v_tt"], dtype=float)
        self.top_force = np.array(state["top_force"], dtype=float)

    # ------------------------------------------------------------------ dynamics
    def _fluid(self, kin, tau, v_t, slope):
        p = self.props
        u, w, du, dw = kin.at(tau)
        f, dfdv = morison_normal(u, w, du, dw, v_t, slope, p.outer_diameter, p.water_density, p.CD, p.CM)
        return f * self.load_length, dfdv * self.load_length

    def check_tension(self, top_tension: float):
        te = self.effective_tension(top_tension)
        j = int(np.argmin(te))
        if te[j] < 0.0:
            raise ModelAssumptionError(
                f"tendon slack: effective tension {te[j]:.4g} N < 0 (top tension {top_tension:.4g} N)",
                time=self.t, where=f"height {self.s_mid[j]:.1f} m above the anchor")

    def advance(self, dt_macro: float, top_force, kinematics: NodeKinematics | None = None) -> StepCompliance:
        """Advance by ``dt_macro`` [s] with the top force (fx, fy) [N] held; return the step compliance.

        Raises :class:`ModelAssumptionError` when the tendon goes slack or the
        state stops being finite; the state is then that of the step's start.
        """
        p = self.props
        N = self.N
        fx, fy = float(top_force[0]), float(top_force[1])
        self.check_tension(fx)
        kin = kinematics if kinematics is not None else NodeKinematics.still(N)
        n_sub = max(1, math.ceil(dt_macro / p.max_substep - 1e-9))
        dt = dt_macro / n_sub
        K = self.stiffness_band(fx)
        beta = p.rayleigh_beta
        M = self.mass
        load = np.zeros(N)
        load[-1] = fy
        Ku = self._K_unit
        v, vt = self.v, self.v_t
        # consistent start acceleration with this step's force and fluid state
        slope = self.node_slopes(v)
        F, dFdv = self._fluid(kin, 0.0, vt, slope)
        a = (load + F - _band_matvec(K, v + beta * vt)) / M
        # tangent w.r.t. (fx, fy): columns 0 = fx (tension), 1 = fy (lateral)
        sv = np.zeros((N, 2))
        svt = np.zeros((N, 2))
        dR = np.zeros((N, 2))
        dR[-1, 1] = 1.0
        dR[:, 0] = -_band_matvec(Ku, v + beta * vt)
        sa = dR / M[:, None]
        J = np.empty_like(K)
        work = np.empty((3 * _BW + 1, N))
        for k in range(n_sub):
            tau1 = (k + 1) * dt
            vh = v + dt * vt + 0.25 * dt * dt * a
            vth = vt + 0.5 * dt * a
            slope = self.node_slopes(v)
            a1 = a.copy()
            for it in range(self.max_newton):
                v1 = vh + 0.25 * dt * dt * a1
                vt1 = vth + 0.5 * dt * a1
                F, dFdv = self._fluid(kin, tau1, vt1, slope)
                R = M * a1 + _band_matvec(K, v1 + beta * vt1) - F - load
                J[:] = (0.25 * dt * dt + 0.5 * dt * beta) * K
                J[_BW] += M - 0.5 * dt * dFdv
                da = _band_solve(J, work, -R)
                a1 += da
                if p.CD == 0.0 or np.max(np.abs(da)) <= self.newton_tol * (np.max(np.abs(a1)) + 1e-30):
                    break
            # tangent: same matrix, linear in the sensitivities
            svh = sv + dt * svt + 0.25 * dt * dt * sa
            svth = svt + 0.5 * dt * sa
            v1 = vh + 0.25 * dt * dt * a1
            vt1 = vth + 0.5 * dt * a1
            dR[:, 0] = -_band_matvec(Ku, v1 + beta * vt1)
            rhs = dR - _band_matvec(K, svh + beta * svth) + dFdv[:, None] * svth
            sa = _band_solve(J, work, rhs)
            sv = svh + 0.25 * dt * dt * sa
            svt = svth + 0.5 * dt * sa
            v, vt, a = v1, vt1, a1
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(vt))):
            bad = int(np.flatnonzero(~np.isfinite(v) | ~np.isfinite(vt))[0])
            raise ModelAssumptionError("tendon state is no longer finite", time=self.t + dt_macro,
                                       where=f"node at height {self.s[bad]:.1f} m")
        self.v, self.v_t, self.v_tt = v, vt, a
        self.t += dt_macro
        self.top_force = np.array([fx, fy])
        # top height Lx = l - 1/2 sum g^2 ds and its rate, differentiated along the tangent
        g, gd = self.slopes(v), self.slopes(vt)
        Gs, Gst = self._G @ sv, self._G @ svt
        dLx = -(g @ Gs) * self.ds
        dLxt = -(gd @ Gs + g @ Gst) * self.ds
        pos = np.array([dLx, sv[-1]])
        vel = np.array([dLxt, svt[-1]])
        return StepCompliance(position=pos, velocity=vel)
