"""The monolithic reference: tendon and hull integrated as one system, from the same physics modules.

The hinge is eliminated as in the paper: the hull's hinge sits on the
tendon's top, ``X = Lx(v) = l - 1/2 v^T K_u v`` and ``Y = v_N``, so the
unknowns are the tendon's node displacements v and the pitch phi, and
with ``q = (X, Y, phi) = q(z)``, ``P = dq/dz`` the equations are

    [M_t 0; 0 0] z'' + [K_f v - F_t; 0] + P^T (M_h (P z'' + P' z') - Q_h) = 0

(Lagrange's equations with the constraint substituted). The hull's
inertia thus enters the tendon's top boundary condition (its lateral mass
at the top node, its vertical inertia through the setdown), the top
tension is the hull's vertical reaction, and nothing is exchanged or held:
this is the yardstick of the co-simulation. The hinge force is recovered
as ``(Q_h - M_h q'')[:2]``.

Integrated with Newmark's trapezoidal rule (or HHT-alpha) on a fixed step,
Newton on the dense (N + 1) system; the wave kinematics are evaluated at
every step at the nodes' and strips' positions at the step's start.
"""
from __future__ import annotations

import math

import numpy as np

from fmus.common.checks import ModelAssumptionError
from fmus.common.time_integration import hht_coefficients, newmark_predictor
from fmus.hull.column_loads import StripKinematics, strip_positions
from fmus.hull.equilibrium import stable_equilibrium
from fmus.hull.hydrostatics import BOTTOM_DRY, TOP_WET, check_submergence, face_flags, hydrostatics, waterline_surge
from fmus.hull.pitch_dynamics import RigidHull
from fmus.hull.properties import HullProperties
from fmus.tendon.beam import BeamTendon
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.tendon.properties import TendonProperties
from fmus.waves.sea_parameters import make_wave_field
from fmus.waves.wave_field import WaveField
from orchestrator.engine.outputs import Sample

__all__ = ["MonolithicTLP", "MonolithicSystem"]


class MonolithicTLP:
    """Beam tendon plus pinned hull as one system of ODEs.

    Parameters
    ----------
    tendon : TendonProperties; hull : HullProperties; waves : WaveField or None (calm)
    forcing : "none" | "hull" | "all": which bodies the waves load (drag in still water always acts)
    initial_offset : initial surge of the hinge [m] (static tendon shape, hull at its pitch equilibrium)
    dt : time step [s]; alpha : HHT-alpha in [-1/3, 0] (0: trapezoidal)
    displaced_kinematics : evaluate the waves at the displaced node and strip positions
    """

    def __init__(self, tendon: TendonProperties, hull: HullProperties, waves: WaveField | None,
                 forcing: str = "all", initial_offset: float = 0.0, dt: float = 0.01, alpha: float = 0.0,
                 displaced_kinematics: bool = True):
        self.beam = BeamTendon(tendon)
        self.hull = RigidHull(hull, tendon.length, 0.0, 0.0, hinge="free")
        self.waves = waves
        self.forcing = forcing
        self.dt = float(dt)
        self.alpha = float(alpha)
        self.displaced = displaced_kinematics
        N = self.beam.N
        self.N = N
        self.l = tendon.length
        eq = stable_equilibrium(hull, tendon.length)
        self.v = self.beam.static_shape(initial_offset, eq.tension) if initial_offset else np.zeros(N)
        self.phi = eq.pitch
        self.vd = np.zeros(N)
        self.phid = 0.0
        self.t = 0.0
        self.top_force = np.array([eq.tension, 0.0])
        self.za = np.zeros(N + 1)
        self._sea_now = None
        self._R0 = None
        self._Ku_dense = self.beam.stiffness(1.0) - self.beam.stiffness(0.0)
        self._Kf_dense = self.beam.stiffness(0.0)

    # ------------------------------------------------------------------ kinematics of the hinge
    def hull_coordinates(self, v, phi, vd=None, phid=0.0):
        Ku_v = self.beam.tension_stiffness_product(v)
        q = np.array([self.l - 0.5 * v @ Ku_v, v[-1], phi])
        P = np.zeros((3, self.N + 1))
        P[0, :self.N] = -Ku_v
        P[1, self.N - 1] = 1.0
        P[2, self.N] = 1.0
        if vd is None:
            return q, P
        qd = P @ np.concatenate([vd, [phid]])
        c = np.array([-(vd @ self.beam.tension_stiffness_product(vd)), 0.0, 0.0])
        return q, P, qd, c

    def sea(self, t, v, q):
        """Node and strip kinematics at time t for the positions of (v, q)."""
        N, ns = self.N, self.hull.props.n_strips
        if self.waves is None or self.forcing == "none":
            return NodeKinematics.still(N), StripKinematics.still(ns), 0.0
        # the elevation at the hull's waterline, as the hull FMU takes it
        eta = float(self.waves.elevation(waterline_surge(self.hull.props.water_depth, q[0], q[1], q[2]), t))
        hs = hydrostatics(self.hull.props, q[0], q[2], eta)
        sx, sy = strip_positions(q, ns, hs.submerged_length, self.hull.props.length, self.hull.props.strip_rule)
        if self.displaced:
            self.beam.v = v
            nx, ny = self.beam.node_heights(), v
        else:
            nx, ny = self.beam.s, np.zeros(N)
        if self.forcing == "all":
            k = self.waves.kinematics(np.concatenate([nx, sx]), np.concatenate([ny, sy]), t)
            node = NodeKinematics(k.u[:N], k.w[:N], k.du[:N], k.dw[:N])
            strip = StripKinematics(k.u[N:], k.w[N:], k.du[N:], k.dw[N:])
        else:
            k = self.waves.kinematics(sx, sy, t)
            node = NodeKinematics.still(N)
            strip = StripKinematics(k.u, k.w, k.du, k.dw)
        return node, strip, eta

    # ------------------------------------------------------------------ residual
    def residual(self, z, zd, zdd, node, strip, eta):
        """The equations of motion's residual [N, N m] at coordinates z = (v, phi), rates zd and
        accelerations zdd, for the given node and strip kinematics and elevation eta [m]; with the
        pieces the Newton matrix needs."""
        N = self.N
        v, phi = z[:N], z[N]
        vd, phid = zd[:N], zd[N]
        q, P, qd, c = self.hull_coordinates(v, phi, vd, phid)
        Mh = self.hull.mass_matrix(q, hydrostatics(self.hull.props, q[0], q[2], eta).submerged_length)
        Qh, dQh, hs, _ = self.hull.forces(q, qd, eta, strip)
        slope = self.beam.node_slopes(v)
        Ft, dFt = self.beam.fluid_loads(node, 0.0, vd, slope)
        qdd = P @ zdd + c
        hinge = Mh @ qdd - Qh
        R = P.T @ hinge
        R[:N] += self.beam.mass * zdd[:N] + self.beam.fixed_stiffness_product(v) - Ft
        return R, (P, Mh, dQh, dFt, Qh, qdd, hs, q)

    def _hull_stiffness(self, q, qd, eta, strip):
        """-dQ/dq of the hull: the analytic tangent of its force kernel."""
        return self.hull.stiffness(q, qd, eta, strip)

    def step(self):
        """Advance by one step dt."""
        N, dt, alpha = self.N, self.dt, self.alpha
        beta, gamma = hht_coefficients(alpha)
        z = np.concatenate([self.v, [self.phi]])
        zd = np.concatenate([self.vd, [self.phid]])
        q0, _ = self.hull_coordinates(self.v, self.phi)
        if self._sea_now is None:
            self._sea_now = self.sea(self.t, self.v, q0)
            self.za = self._solve_acc(z, zd, *self._sea_now)
        node1, strip1, eta1 = self.sea(self.t + dt, self.v, q0)
        R0 = self._R0 if alpha != 0.0 else None
        zh, zdh = newmark_predictor(z, zd, self.za, dt, beta, gamma)
        a = self.za.copy()
        Kh = None
        for it in range(12):
            z1 = zh + beta * dt * dt * a
            zd1 = zdh + gamma * dt * a
            R, (P, Mh, dQh, dFt, Qh, qdd, hs, q) = self.residual(z1, zd1, a, node1, strip1, eta1)
            # HHT: (1 + alpha) of the forces at the new time, alpha of the old; the inertia in full
            Rt = R if alpha == 0.0 else R - alpha * (R - self._inertia(a, P, Mh)) + alpha * (R0 - self._inertia_prev)
            if Kh is None:
                qd1 = P @ zd1
                Kh = self._hull_stiffness(q, qd1, eta1, strip1)
                fx = (Qh - Mh @ qdd)[0]
                Kt = self._Kf_dense + fx * self._Ku_dense
            J = P.T @ Mh @ P
            J[:N, :N] += np.diag(self.beam.mass)
            Keff = P.T @ Kh @ P
            Keff[:N, :N] += Kt
            Ceff = P.T @ (-dQh) @ P
            Ceff[np.arange(N), np.arange(N)] -= dFt
            J = J + (1 + alpha) * (beta * dt * dt * Keff + gamma * dt * Ceff)
            da = np.linalg.solve(J, -Rt)
            a = a + da
            if np.max(np.abs(da)) <= 1e-10 * (np.max(np.abs(a)) + 1e-12):
                break
        z1 = zh + beta * dt * dt * a
        zd1 = zdh + gamma * dt * a
        R1, (P, Mh, _, _, Qh, qdd, hs, q) = self.residual(z1, zd1, a, node1, strip1, eta1)
        self._inertia_prev = self._inertia(a, P, Mh)
        self._R0 = R1 + 0.0
        self._sea_now = (node1, strip1, eta1)
        check_submergence(self.hull.props, hs, q[2], self.t + dt)
        Te_top = (Qh - Mh @ qdd)[:2]
        if Te_top[0] < 0:
            raise ModelAssumptionError(f"tendon slack: top tension {Te_top[0]:.4g} N", time=self.t + dt,
                                       where="tendon top")
        if not np.all(np.isfinite(z1)):
            raise ModelAssumptionError("state is no longer finite", time=self.t + dt, where="monolithic system")
        self.v, self.phi = z1[:N], float(z1[N])
        self.vd, self.phid = zd1[:N], float(zd1[N])
        self.za = a
        self.top_force = Te_top
        # the output row's elevation is at y = 0, as the waves FMU's
        self.eta = float(self.waves.elevation(0.0, self.t + dt)) if self.waves is not None and \
            self.forcing != "none" else 0.0
        self.t += dt

    def _inertia(self, a, P, Mh):
        out = P.T @ (Mh @ (P @ a))
        out[:self.N] += self.beam.mass * a[:self.N]
        return out

    def static_equilibrium(self, tol: float = 1e-9, max_iter: int = 30) -> np.ndarray:
        """The coordinates z = (v, phi) [m, rad] at rest in the sea at t = 0 without its waves' motion,
        that is under the steady current (none: the still-water equilibrium), by Newton on the residual
        with zero rates and accelerations (a finite-difference Jacobian: N + 1 unknowns). Sets the
        model's state there and returns it."""
        N = self.N
        zero = np.zeros(N + 1)
        z = np.concatenate([self.v, [self.phi]])
        for _ in range(max_iter):
            q, _ = self.hull_coordinates(z[:N], z[N])
            node, strip, eta = self.sea(0.0, z[:N], q)
            R = self.residual(z, zero, zero, node, strip, eta)[0]
            J = np.empty((N + 1, N + 1))
            for j in range(N + 1):
                h = 1e-7 if j == N else 1e-5
                e = np.zeros(N + 1)
                e[j] = h
                J[:, j] = (self.residual(z + e, zero, zero, node, strip, eta)[0] - R) / h
            dz = np.linalg.solve(J, -R)
            z = z + dz
            if np.max(np.abs(dz[:N])) < tol * max(1.0, np.max(np.abs(z[:N]))) and abs(dz[N]) < tol:
                break
        else:
            raise ModelAssumptionError(f"no static equilibrium found in {max_iter} Newton iterations "
                                       f"(last update {np.max(np.abs(dz)):.3g})", time=0.0, where="monolithic system")
        self.v, self.phi = z[:N].copy(), float(z[N])
        self._sea_now = None
        return z

    def _solve_acc(self, z, zd, node, strip, eta):
        N = self.N
        zero = np.zeros(N + 1)
        R0, (P, Mh, *_rest) = self.residual(z, zd, zero, node, strip, eta)
        A = P.T @ Mh @ P
        A[:N, :N] += np.diag(self.beam.mass)
        acc = np.linalg.solve(A, -R0)
        R, (P, Mh, *_r) = self.residual(z, zd, acc, node, strip, eta)
        self._inertia_prev = self._inertia(acc, P, Mh)
        self._R0 = R
        return acc

    # ------------------------------------------------------------------ outputs
    def faces(self) -> tuple[bool, bool]:
        """(top wet, bottom dry) of the hull now, in the elevation at its waterline."""
        q, _ = self.hull_coordinates(self.v, self.phi)
        eta = self._sea_now[2] if self._sea_now is not None else 0.0
        p = self.hull.props
        flags = face_flags(p.radius, p.length, hydrostatics(p, q[0], q[2], eta).submerged_length, float(q[2]))
        return bool(flags & TOP_WET), bool(flags & BOTTOM_DRY)

    def sample(self, probe_height: float = 282.0) -> Sample:
        """The state now, as the run loop's observers take it (SI units)."""
        q, _ = self.hull_coordinates(self.v, self.phi)
        self.beam.v = self.v
        surge, pitch = float(q[1]), float(q[2])
        top, bottom = self.faces()
        return Sample(hinge_x=float(q[0]), hinge_y=surge, pitch=pitch,
                      cm_y=surge + self.hull.props.cm_height * math.sin(pitch),
                      top_fx=float(self.top_force[0]), top_fy=float(self.top_force[1]),
                      eta=float(getattr(self, "eta", 0.0)), probe_y=self.beam.displacement_at(probe_height),
                      setdown=-float(q[0] - self.l), top_wet=float(top), bottom_dry=float(bottom))

    @classmethod
    def from_scenario(cls, sc, dt: float | None = None, alpha: float = 0.0) -> "MonolithicTLP":
        if sc["tendon"]["model"] != "beam":
            raise ValueError("the monolithic reference couples the beam tendon only (tendon.model = 'beam')")
        tp = sc.beam_properties()
        hp = sc.hull_properties()
        w = sc.waves_parameters()
        # the sea (waves and current) as the FMUs make it; none at all in calm water
        waves = make_wave_field(w) if (w["Hs"] > 0 or w["current_profile"] != 0) else None
        r = sc["run"]
        return cls(tp, hp, waves, r["forcing"], r["initial_offset"], dt or r["macro_step"], alpha,
                   r["displaced_kinematics"])


class MonolithicSystem:
    """The monolithic reference as a system of the run loop (``orchestrator.engine.run_loop``): its own
    fixed step ``model.dt`` is the loop's step."""

    def __init__(self, model: MonolithicTLP, probe_height: float = 282.0):
        self.model, self.probe_height = model, float(probe_height)
        self.diag = {"dt_s": model.dt}

    def step(self, t: float, h: float):
        self.model.step()

    def sample(self) -> Sample:
        return self.model.sample(self.probe_height)

    def faces(self):
        return self.model.faces()
