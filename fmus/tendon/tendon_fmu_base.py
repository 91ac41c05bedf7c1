"""What the beam and spring tendon FMUs share: one interface, so a master swaps them by file name.

Inputs: the force of the hull on the tendon top (``hinge_fx`` upward =
top tension, ``hinge_fy`` lateral), held over each step, and the fluid
kinematics at the nodes at the step's start (``node[i].u`` ...).
Outputs: the top position and velocity at the step's end, the step
compliance (d position / d force and d velocity / d force, 2 x 2 each, of the
last step), tensions, setdown, the node displacements and heights, the
surge at ``probe_height`` and the energies.

With ``top_motion_input`` the lateral causality turns round: the top's
surge follows the hull's (``hinge_y_end``, ``hinge_vy_end``) and the
lateral force that moves it comes out (``reaction_fy``); the tension stays
an input and the top's height an output (the inextensible tendon sets it).
This is the partner of the hull's ``lateral_force_input``. With
``extrapolate_inputs`` the coupling inputs are read as the partner's values
at the step's start and carried across the step from their last two
samples (``_coupling_inputs``): what a generic fixed-step master's
explicit exchange needs (docs/coupling.md).

A broken model assumption (slack tendon, non-finite state) makes ``doStep``
return fmi2Discard with a log message giving the time, the place and the
value; the state stays that of the step's start.
"""
from time import perf_counter

import numpy as np
from pythonfmu import Fmi2Causality

from fmus.common.checks import check_range
from fmus.common.fluid_kinematics import FLUID_FIELDS
from fmus.common.fmi_adapter import TlpSlave
from fmus.common.hinge import COMPLIANCE, COMPLIANCE_POSITION, COMPLIANCE_VELOCITY, HINGE_STATE
from fmus.common.input_rates import InputHistory
from fmus.common.fluid_kinematics import NodeKinematics
from fmus.tendon.properties import MAX_INITIAL_TOP_OFFSET
from fmus.waves.sea_parameters import declare_sea_parameters, make_wave_field, sea_values

# the interface outputs, published together as one array: the top's state, its tension, the compliance,
# the lateral force
_IFACE = list(HINGE_STATE) + ["top_tension"] + list(COMPLIANCE) + ["reaction_fy"]


class TendonFmuBase(TlpSlave):
    """Variables and life cycle common to the tendon FMUs; subclasses make ``self.model``."""

    author = "tlp-cosim developers"
    version = "0.1.0"
    # whether the model takes wave loads (the massless spring does not: its own sea is never evaluated)
    loaded_by_waves = True

    def __init__(self, n_nodes: int = 50, **kwargs):
        super().__init__(**kwargs)
        self.n_nodes = int(n_nodes)
        C = Fmi2Causality
        self.declare_input_hold()
        self.declare_timing()
        self.parameter("probe_height", 282.0, "m", "Height above the sea floor where probe_y is reported")
        self.parameter("initial_top_offset", 0.0, "m", "Initial surge of the tendon top (static shape, at rest)",
                       lo=-MAX_INITIAL_TOP_OFFSET, hi=MAX_INITIAL_TOP_OFFSET)
        self.parameter("local_waves", False, "", "Evaluate the sea at the nodes inside this FMU, from the waves_* "
                       "parameters (the same sea as the waves FMU's, bit for bit), instead of taking the "
                       "node[i] inputs", bool)
        self.parameter("waves_displaced", False, "", "With local_waves: kinematics at the nodes' displaced "
                       "positions (else at their initial heights, y = 0)", bool)
        declare_sea_parameters(self, "waves_", "With local_waves: ")
        self.parameter("top_motion_input", False, "", "The top's surge follows hinge_y_end and hinge_vy_end "
                       "(the hull's motion) and the lateral force that moves it comes out as reaction_fy; "
                       "hinge_fy is then ignored. The partner of the hull's lateral_force_input", bool)
        self.parameter("extrapolate_inputs", False, "", "Read the coupling inputs (hinge_fx, and hinge_y_end "
                       "and hinge_vy_end with top_motion_input) as the partner's values at the step's start "
                       "and extrapolate them across the step from their last two samples, as a generic "
                       "fixed-step master's explicit exchange needs; else the tension is held and the "
                       "motion is the step's end target", bool)
        self.scalar("hinge_fx", C.input, 5.3303e7, "N", "Vertical force of the hull on the tendon top (tension)")
        self.scalar("hinge_fy", C.input, 0.0, "N", "Lateral force of the hull on the tendon top (+y)")
        self.scalar("hinge_y_end", C.input, 0.0, "m", "top_motion_input: surge of the top at the step's end "
                    "(with extrapolate_inputs: the hull's hinge surge at the step's start)")
        self.scalar("hinge_vy_end", C.input, 0.0, "m/s", "top_motion_input: lateral velocity of the top at the "
                    "step's end (with extrapolate_inputs: the hull's at the step's start)")
        n = self.n_nodes
        for field, attr, unit, what in FLUID_FIELDS:
            self.array("node", field, attr, C.input, unit, what, np.zeros(n))
        self._iface = np.zeros(len(_IFACE))
        self._iface[0] = 470.0
        for name, unit, what in (("hinge_x", "m", "Height of the tendon top above the sea floor"),
                                 ("hinge_y", "m", "Surge of the tendon top"),
                                 ("hinge_vx", "m/s", "Vertical velocity of the tendon top"),
                                 ("hinge_vy", "m/s", "Lateral velocity of the tendon top"),
                                 ("top_tension", "N", "Tension at the top (the vertical top force)"),
                                 ("reaction_fy", "N", "Lateral force of the hull on the top over the last step: "
                                  "hinge_fy, or with top_motion_input its step average that moved the top"),
                                 ("bottom_tension", "N", "Effective tension at the anchor"),
                                 ("setdown", "m", "Length minus the height of the top"),
                                 ("probe_y", "m", "Surge of the tendon at probe_height"),
                                 ("kinetic_energy", "J", "Kinetic energy of the lateral motion"),
                                 ("strain_energy", "J", "Strain energy of the lateral motion")):
            if name in _IFACE:
                self.scalar_view(name, C.output, "_iface", _IFACE.index(name), unit, what)
            else:
                self.scalar(name, C.output, 0.0, unit, what)
        for name, i, j, unit in COMPLIANCE_POSITION:
            self.scalar_view(name, C.output, "_iface", _IFACE.index(name), unit,
                             f"Step compliance d hinge_{'xy'[i]} / d hinge_f{'xy'[j]}")
        for name, i, j, unit in COMPLIANCE_VELOCITY:
            self.scalar_view(name, C.output, "_iface", _IFACE.index(name), unit,
                             f"Step compliance d hinge_v{'xy'[i]} / d hinge_f{'xy'[j]}")
        self.array("node", "y", "_node_y", C.output, "m", "Lateral displacement", np.zeros(n))
        self.array("node", "x", "_node_x", C.output, "m", "Height above the sea floor",
                   470.0 * np.arange(1, n + 1) / n)
        self.model = None
        self._own_sea = None
        self._sea_cache = None
        self._compliance = None
        self._history = InputHistory()
        self._coupling_history = InputHistory()
        self._declare_groups()

    # subclasses: build the physics object from the parameters and place it at rest
    def make_model(self):
        raise NotImplementedError

    def bottom_tension_of(self) -> float:
        raise NotImplementedError

    # ------------------------------------------------------------- outputs, computed when read
    def _declare_groups(self):
        self.lazy_outputs(self._publish_top, ["_iface"])
        self.lazy_outputs(self._publish_loads, ["bottom_tension", "setdown", "probe_y", "kinetic_energy",
                                                "strain_energy"])
        self.lazy_outputs(self._publish_nodes, ["_node_y", "_node_x"])

    def _publish_top(self):
        m = self.model
        c = self._compliance
        out = np.zeros(len(_IFACE))
        out[0:4] = m.top_state()
        out[4] = m.top_force[0]
        out[len(_IFACE) - 1] = m.top_force[1]
        if c is not None:
            out[5:9] = c.position.ravel()
            out[9:13] = c.velocity.ravel()
        self._iface = out

    def _publish_loads(self):
        m = self.model
        self.bottom_tension = self.bottom_tension_of()
        self.setdown = float(m.setdown)
        self.probe_y = m.displacement_at(self.probe_height)
        self.kinetic_energy, self.strain_energy = m.energy()

    def _publish_nodes(self):
        m = self.model
        self._node_y = np.array(m.v, dtype=float)
        self._node_x = np.array(m.node_heights(), dtype=float)

    def _build(self):
        check_range("probe_height", self.probe_height, 0.0, unit="m")
        check_range("initial_top_offset", self.initial_top_offset, -MAX_INITIAL_TOP_OFFSET, MAX_INITIAL_TOP_OFFSET,
                    unit="m")
        self.model = self.make_model()
        self.model.check_tension(self.hinge_fx)
        self._compliance = None
        self.outputs_changed()
        self._own_sea = (make_wave_field(sea_values(self, "waves_"))
                         if self.local_waves and self.loaded_by_waves else None)
        if self._own_sea is not None:
            self._sea_x0 = np.array(self.model.node_heights(), dtype=float)
            self._sea_y0 = np.zeros(self.n_nodes)

    def _local_sea(self, t: float):
        """The node kinematics at time t [s] from this FMU's own sea (``local_waves``)."""
        if self.waves_displaced:
            self._refresh([self._publish_nodes])
            x, y = self._node_x, self._node_y
        else:
            x, y = self._sea_x0, self._sea_y0
        c = self._sea_cache
        # a coupling iteration steps again from the same instant and state: the same sea (with the
        # stations fixed, the same instant is enough)
        if c is None or c[0] != t or (self.waves_displaced and not (np.array_equal(c[1], x)
                                                                    and np.array_equal(c[2], y))):
            out = c[3] if c is not None else tuple(np.empty(self.n_nodes) for _ in range(4))
            x, y = np.ascontiguousarray(x, dtype=float), np.ascontiguousarray(y, dtype=float)
            self._own_sea.kinematics_into(x, y, np.full(self.n_nodes, float(t)), *out)
            c = self._sea_cache = (t, x.copy(), y.copy(), out)
        for dst, src in zip((self._u, self._w, self._du, self._dw), c[3]):
            dst[:] = src

    def exit_initialization_mode(self):
        try:
            self._build()
            # a first step under hold_inputs_until keeps the top where it starts
            self.snapshot_inputs(hinge_y_end=self.model.top_state()[1], hinge_vy_end=self.model.top_state()[3])
        except Exception as exc:  # noqa: BLE001 - reported through the FMI logger
            self.fail(exc, "initialisation")

    def do_step(self, current_time, step_size):
        self.hold_inputs(current_time)
        # no state copy for a failed step: the physics assigns its state only after every check passed
        try:
            t0 = perf_counter()
            if self._own_sea is not None:
                self._local_sea(current_time)
            rates = self._history.rates(current_time, self._du, self._dw)
            kin = NodeKinematics(self._u, self._w, self._du, self._dw, *(rates or (None, None)))
            self.model.t = current_time
            fx, path = self._coupling_inputs(current_time, step_size)
            self._compliance = self.model.advance(step_size, (fx, self.hinge_fy), kin, top_path=path)
            self.physics_wall_time += perf_counter() - t0
            self._history.record(current_time, self._du, self._dw)
            if self.extrapolate_inputs:      # the samples are read only then
                self._coupling_history.record(current_time, np.array([self.hinge_fx, self.hinge_vy_end]))
            self.outputs_changed()
        except Exception as exc:  # noqa: BLE001 - never let an exception leave do_step
            return self.discard(exc, f"step at t = {current_time:g} s")
        return True

    def _coupling_inputs(self, t: float, H: float):
        """The tension to hold over [t, t + H] and the top's end target (None without top_motion_input).
        With ``extrapolate_inputs``: the tension received at t is the partner's average over the last
        step and is carried one step on along its backward difference; the motion received is the
        hull's state at t, carried to t + H with the acceleration from its velocity's backward
        difference (second order: the top then keeps up with the hull instead of lagging a step)."""
        fx, y, vy = self.hinge_fx, self.hinge_y_end, self.hinge_vy_end
        if self.extrapolate_inputs:
            rates = self._coupling_history.rates(t, np.array([fx, vy]))
            dfx, ay = (float(rates[0][0]), float(rates[0][1])) if rates else (0.0, 0.0)
            fx = fx + H * dfx
            y, vy = y + H * vy + 0.5 * H * H * ay, vy + H * ay
        return fx, ((y, vy) if self.top_motion_input else None)

    # ------------------------------------------------------------- FMU state
    # Only what defines the future and the outputs: the physics state, the inputs, the last step's
    # compliance and the input history; outputs are computed again only when read.
    def _get_fmu_state(self):
        return {"model": self.model.get_state() if self.model is not None else None,
                "inputs": (self.hinge_fx, self.hinge_fy, self._u.copy(), self._w.copy(),
                           self._du.copy(), self._dw.copy()),
                "compliance": self._compliance,
                "history": self._history.get_state(), "coupling_history": self._coupling_history.get_state(),
                "motion": (self.hinge_y_end, self.hinge_vy_end)}

    def _set_fmu_state(self, state):
        self.hinge_fx, self.hinge_fy, u, w, du, dw = state["inputs"]
        self._u, self._w, self._du, self._dw = (np.array(a) for a in (u, w, du, dw))
        if state["model"] is not None:
            self.model.restore(state["model"])
        self._compliance = state["compliance"]
        self.outputs_changed()
        self._history.set_state(state["history"])
        self._coupling_history.set_state(state["coupling_history"])
        self.hinge_y_end, self.hinge_vy_end = state["motion"]
