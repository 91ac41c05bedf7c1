"""The tendon as a massless spring: no mass, no wave load, straight from the anchor to the hinge.

The model the paper argues against, as a drop-in replacement for the beam
(same inputs, outputs and step compliance). With no mass the top cannot
carry a force across the chord, so the force on the top points along it:
given the force f = (fx, fy) held over a step, the top sits at

    X = L(|f|) f / |f|,   L = l (inextensible, default)  or  l (1 + |f| / EA) (axially elastic)

and its velocity over the step is the change of X divided by the step.
This is the pendulum: the lateral force needed to hold a surge y is
fx y / sqrt(l^2 - y^2), and the setdown l - sqrt(l^2 - y^2).
"""
from __future__ import annotations

import math

import numpy as np

from fmus.common.checks import ModelAssumptionError
from fmus.tendon.properties import SpringProperties
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.common.hinge import StepCompliance

__all__ = ["SpringTendon"]


class SpringTendon:
    """Massless straight tendon of length ``length`` [m], axial stiffness ``EA`` [N] (0: inextensible).

    ``n_nodes`` points along the chord are reported (at the arc lengths
    where the beam has its nodes) so that the two models have the same outputs.
    """

    def __init__(self, length: float = 470.0, EA: float = 0.0, n_nodes: int = 50,
                 top_tension: float = 5.33e7):
        self.props = SpringProperties(length, EA)     # checks them
        self.length, self.EA = float(length), float(EA)
        self.N = int(n_nodes)
        self.s = self.length / self.N * np.arange(1, self.N + 1)
        self.t = 0.0
        self.top_force = np.array([float(top_tension), 0.0])
        self.position = np.array([self.chord(top_tension), 0.0])
        self.velocity = np.zeros(2)

    def chord(self, tension: float) -> float:
        """Chord length [m] under an axial force [N]."""
        return self.length * (1.0 + tension / self.EA) if self.EA > 0 else self.length

    def place(self, top_offset: float, top_tension: float):
        """Put the top at surge ``top_offset`` [m], at rest, with the given tension [N]."""
        L = self.chord(top_tension)
        if abs(top_offset) >= L:
            raise ModelAssumptionError(f"top offset {top_offset:g} m is not below the chord length {L:g} m")
        self.position = np.array([math.sqrt(L * L - top_offset**2), float(top_offset)])
        self.velocity = np.zeros(2)
        self.top_force = np.array([top_tension * self.position[0] / L, top_tension * top_offset / L])

    def _place(self, f):
        T = math.hypot(f[0], f[1])
        if f[0] <= 0.0:
            raise ModelAssumptionError(f"spring tendon slack or pushed: top force ({f[0]:.4g}, {f[1]:.4g}) N "
                                       "does not pull the top up", time=self.t, where="tendon top")
        n = f / T
        L = self.chord(T)
        X = L * n
        # d X / d f = (dL/dT) n n^T + L (I - n n^T) / T
        dL = self.length / self.EA if self.EA > 0 else 0.0
        C = dL * np.outer(n, n) + L * (np.eye(2) - np.outer(n, n)) / T
        return X, C

    @property
    def top_position(self) -> np.ndarray:
        return self.position.copy()

    @property
    def top_velocity(self) -> np.ndarray:
        return self.velocity.copy()

    def top_state(self) -> np.ndarray:
        """(x, y, vx, vy) of the top [m, m, m/s, m/s] in one array."""
        return np.concatenate([self.position, self.velocity])

    @property
    def setdown(self) -> float:
        return self.length - self.position[0]

    def node_heights(self) -> np.ndarray:
        return self.s / self.length * self.position[0]

    @property
    def v(self) -> np.ndarray:
        """Lateral displacement of the reported points [m]: on the chord."""
        return self.s / self.length * self.position[1]

    def displacement_at(self, height: float) -> float:
        return float(height / self.position[0] * self.position[1]) if self.position[0] > 0 else 0.0

    def energy(self) -> tuple[float, float]:
        """(kinetic, strain) [J]: no mass; strain only if elastic."""
        T = float(np.hypot(*self.top_force))
        return 0.0, (0.5 * T * T * self.length / self.EA if self.EA > 0 else 0.0)

    def restoring_force(self, surge: float, tension_x: float) -> float:
        """Lateral force [N] on the top that holds it at ``surge`` [m] with vertical force ``tension_x`` [N]."""
        L = self.length
        return tension_x * surge / math.sqrt(L * L - surge * surge)

    def get_state(self) -> dict:
        return {"t": self.t, "position": self.position.copy(), "velocity": self.velocity.copy(),
                "top_force": self.top_force.copy()}

    def restore(self, state: dict):
        self.t = float(state["t"])
        self.position = np.array(state["position"], dtype=float)
        self.velocity = np.array(state["velocity"], dtype=float)
        self.top_force = np.array(state["top_force"], dtype=float)

    def check_tension(self, top_tension: float):
        if top_tension <= 0:
            raise ModelAssumptionError(f"spring tendon slack: top tension {top_tension:.4g} N",
                                       time=self.t, where="tendon top")

    def _follow(self, fx: float, surge: float):
        """The top at ``surge`` [m] under the vertical force ``fx`` [N]: (position, force) on the chord."""
        if fx <= 0.0:
            raise ModelAssumptionError(f"spring tendon slack: vertical top force {fx:.4g} N", time=self.t,
                                       where="tendon top")
        T = fx
        for _ in range(50):          # the chord stretches with the tension it carries (fixed point)
            L = self.chord(T)
            if abs(surge) >= L:
                raise ModelAssumptionError(f"top surge {surge:g} m is not below the chord length {L:g} m",
                                           time=self.t, where="tendon top")
            X = math.sqrt(L * L - surge * surge)
            T_new = fx * L / X
            if abs(T_new - T) <= 1e-14 * T:
                break
            T = T_new
        return np.array([X, float(surge)]), np.array([fx, fx * surge / X])

    def advance(self, dt_macro: float, top_force, kinematics: NodeKinematics | None = None,
                top_path=None) -> StepCompliance:
        """Move the top to where the force held over the step puts it; waves do not load a spring.
        With ``top_path`` = (surge, lateral velocity) [m, m/s] at the step's end, the top goes to that
        surge instead, under the vertical force ``top_force[0]``, and ``top_force[1]`` becomes the
        step average (trapezoidal) of the lateral force that holds it on its way there, as the beam's
        is (the compliance returned is zero)."""
        if top_path is not None:
            fx = float(top_force[0])
            X, f = self._follow(fx, float(top_path[0]))
            f0 = self._follow(fx, float(self.position[1]))[1][1]
            # the top's velocity on the chord at the step's end, d/dt of (sqrt(L^2 - y^2), y) with the
            # chord's length held: the derivative of the path, which a hull following the height needs
            # (a difference over the step lags it by half a step, and its cubic then swings)
            vy = float(top_path[1])
            self.velocity = np.array([-X[1] * vy / X[0], vy])
            self.position = X
            self.top_force = np.array([fx, 0.5 * (f0 + f[1])])
            self.t += dt_macro
            return StepCompliance(position=np.zeros((2, 2)), velocity=np.zeros((2, 2)))
        f = np.array(top_force, dtype=float)
        X, C = self._place(f)
        self.velocity = (X - self.position) / dt_macro
        self.position = X
        self.top_force = f
        self.t += dt_macro
        return StepCompliance(position=C, velocity=C / dt_macro)
