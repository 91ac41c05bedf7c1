"""FMU adapter of the rigid hull (``fmus.hull.pitch_dynamics.RigidHull``).

Interface (shared names with the tendon FMUs): the input ``hinge_fx``,
``hinge_fy`` is the force of the hull on the tendon top, the same value a
master gives the tendon; the hull feels its opposite. Outputs: the hinge
position and velocity at the step's end with the step compliance, pitch,
centre of mass, buoyancy, fluid loads, the tension demand, and the strip
positions (to feed the wave field's stations).
"""
# No "from __future__" here: pythonfmu prepends an import when it rewrites __init__ defaults.
from time import perf_counter

import numpy as np
from pythonfmu import Fmi2Causality

from fmus.common.checks import ParameterError
from fmus.common.fluid_kinematics import FLUID_FIELDS
from fmus.common.fmi_adapter import TlpSlave
from fmus.common.hinge import COMPLIANCE, COMPLIANCE_POSITION, COMPLIANCE_VELOCITY, IMPEDANCE
from fmus.common.input_rates import InputHistory
from fmus.common.parameters import declare_on, declared
from fmus.hull.column_loads import StripKinematics, strip_positions
from fmus.hull.equilibrium import stable_equilibrium
from fmus.hull.hydrostatics import BOTTOM_DRY, TOP_WET, check_submergence, waterline_surge
from fmus.hull.pitch_dynamics import RigidHull, SeaAtHull
from fmus.hull.fmu_modes import HINGE_MODE, HULL_MODES, PITCH_MODE
from fmus.hull.properties import HullProperties
from fmus.waves.sea_parameters import declare_sea_parameters, make_wave_field, sea_values

# the interface outputs, published together as one array: the hinge state, the reaction, the
# step compliance (position, velocity) and the impedance
_IFACE = (["hinge_x", "hinge_y", "pitch", "hinge_vx", "hinge_vy", "pitch_rate", "reaction_fx", "reaction_fy"]
          + list(COMPLIANCE) + [n for n, *_ in IMPEDANCE])


class TlpHull(TlpSlave):
    description = ("Rigid cylindrical TLP hull pinned at its bottom end to the tendon (Adrezin & Benaroya 1999): "
                   "pitch about the accelerating hinge, buoyancy of the tilted cylinder with variable "
                   "submergence and the paper's volume factor, Morison loads on strips of the column.")
    author = "tlp-cosim developers"
    version = "0.1.0"

    def __init__(self, n_strips: int = 10, **kwargs):
        super().__init__(**kwargs)
        self.n_strips = int(n_strips)
        C = Fmi2Causality
        self.declare_input_hold()
        self.declare_timing()
        declare_on(self, declared(HullProperties, fmi_only=True))
        self.parameter("initial_hinge_height", 470.0, "m", "Initial hinge height above the sea floor")
        self.parameter("initial_surge", 0.0, "m", "Initial hinge surge")
        self.parameter("initial_pitch", 0.0, "rad", "Initial pitch (with initial_pitch_mode = given)")
        declare_on(self, HULL_MODES)
        self.parameter("lateral_force_input", False, "", "The hinge height follows hinge_x_end and hinge_vx_end "
                       "(the tendon's, whose length sets it) and the lateral force hinge_fy is held; surge and "
                       "pitch are integrated; reaction_fx is the step-average tension. The partner of a tendon "
                       "with top_motion_input, the explicit pairing that is stable for a heavy hull; hinge_mode "
                       "must then keep its default", bool)
        self.parameter("extrapolate_inputs", False, "", "With lateral_force_input: read hinge_fy as the tendon's "
                       "average over the last step and carry it one step on along its backward difference "
                       "(for a generic fixed-step master's explicit exchange); else it is held", bool)
        self.parameter("local_waves", False, "", "Evaluate the sea at the strips and the hull inside this FMU, "
                       "from the waves_* parameters (the same sea as the waves FMU's, bit for bit), instead of "
                       "taking the strip[i], eta and eta_rate inputs", bool)
        declare_sea_parameters(self, "waves_", "With local_waves: ")
        self.scalar("hinge_fx", C.input, 5.3303e7, "N", "Vertical force of the hull on the tendon top")
        self.scalar("hinge_fy", C.input, 0.0, "N", "Lateral force of the hull on the tendon top")
        for name, unit, what in (("hinge_x_end", "m", "prescribed mode and lateral_force_input: hinge height at the "
                                  "step's end"),
                                 ("hinge_y_end", "m", "prescribed mode: hinge surge at the step's end"),
                                 ("hinge_vx_end", "m/s", "prescribed mode and lateral_force_input: hinge vertical "
                                  "velocity at the step's end"),
                                 ("hinge_vy_end", "m/s", "prescribed mode: hinge lateral velocity at the step's end")):
            self.scalar(name, C.input, 0.0, unit, what)
        self.hinge_x_end = 470.0
        self.scalar("eta", C.input, 0.0, "m", "Surface elevation at the hull (at waterline_y)")
        self.scalar("eta_rate", C.input, 0.0, "m/s", "Rate of the surface elevation at the hull (at waterline_y)")
        n = self.n_strips
        for field, attr, unit, what in FLUID_FIELDS:
            self.array("strip", field, attr, C.input, unit, what, np.zeros(n))
        self._iface = np.zeros(len(_IFACE))
        self._iface[0] = 470.0
        for name, unit, what in (("hinge_x", "m", "Hinge height above the sea floor"),
                                 ("hinge_y", "m", "Hinge surge"),
                                 ("hinge_vx", "m/s", "Hinge vertical velocity"),
                                 ("hinge_vy", "m/s", "Hinge lateral velocity"),
                                 ("pitch", "rad", "Pitch from the vertical, positive leaning toward +y"),
                                 ("pitch_rate", "rad/s", "Pitch rate"),
                                 ("cm_x", "m", "Height of the centre of mass"),
                                 ("cm_y", "m", "Surge of the centre of mass"),
                                 ("buoyancy", "N", "Buoyancy rho g V_HS"),
                                 ("submerged_length", "m", "Submerged length along the axis L_HS"),
                                 ("tension_demand", "N", "Vertical force on the tendon if the hinge stood still"),
                                 ("fluid_fx", "N", "Vertical Morison force on the column"),
                                 ("fluid_fy", "N", "Horizontal Morison force on the column"),
                                 ("fluid_moment", "N.m", "Morison moment about the hinge"),
                                 ("reaction_fx", "N", "Fixed hinge: vertical force on the tendon top; prescribed and "
                                  "lateral_force_input: its step average"),
                                 ("reaction_fy", "N", "Fixed hinge: lateral force on the tendon top; prescribed: its "
                                  "step average; lateral_force_input: the force held"),
                                 ("kinetic_energy", "J", "Kinetic energy of the hull"),
                                 ("lateral_mass", "kg", "Mass the hinge's lateral acceleration moves with the pitch "
                                  "held: the hull's mass plus the column's added mass"),
                                 ("newton_unconverged", "", "Substeps whose Newton iteration ended above its "
                                  "tolerance (accepted below newton_fail_tol), since the start"),
                                 ("top_wet", "", "1 while the waterline crosses the top face or lies above it "
                                  "(the hull's top under water), else 0"),
                                 ("bottom_dry", "", "1 while the waterline crosses the bottom face or lies below it "
                                  "(the hull's bottom out of the water), else 0"),
                                 ("sea_eta", "m", "Surface elevation at y = 0 now: the hull's own sea with "
                                  "local_waves, else the eta input"),
                                 ("waterline_y", "m", "Horizontal position where the hull's axis crosses the "
                                  "mean water level: where its buoyancy takes the surface elevation")):
            if name in _IFACE:
                self.scalar_view(name, C.output, "_iface", _IFACE.index(name), unit, what)
            else:
                self.scalar(name, C.output, 0.0, unit, what)
        for name, i, j, unit in COMPLIANCE_POSITION + COMPLIANCE_VELOCITY:
            self.scalar_view(name, C.output, "_iface", _IFACE.index(name), unit,
                             f"Step compliance of the hinge state, row {i}, column {j}")
        for name, i, j, unit in IMPEDANCE:
            self.scalar_view(name, C.output, "_iface", _IFACE.index(name), unit,
                             "prescribed mode: d(step-average force on the tendon)/d(end state)")
        self.array("strip", "x", "_strip_x", C.output, "m", "Height of the strip centre", np.zeros(n))
        self.array("strip", "y", "_strip_y", C.output, "m", "Surge of the strip centre", np.zeros(n))
        self.model = None
        self._own_sea = None
        self._sea_cache = None
        self._history = InputHistory()
        self._coupling_history = InputHistory()
        self._declare_groups()

    def _props(self) -> HullProperties:
        values = {p.name: (bool(getattr(self, p.name)) if p.kind is bool else getattr(self, p.name))
                  for p in declared(HullProperties, fmi_only=True)}
        return HullProperties(n_strips=self.n_strips, **values)

    def _sea(self, t):
        rates = self._history.rates(t, self._du, self._dw)
        return SeaAtHull(self.eta, self.eta_rate,
                         StripKinematics(self._u, self._w, self._du, self._dw, *(rates or (None, None))))

    # ------------------------------------------------------------- outputs, computed when read
    def _declare_groups(self):
        self.lazy_outputs(self._publish_motion, ["_iface"])
        self.lazy_outputs(self._publish_loads, ["cm_x", "cm_y", "buoyancy", "submerged_length", "tension_demand",
                                                "fluid_fx", "fluid_fy", "fluid_moment", "kinetic_energy", "lateral_mass",
                                                "newton_unconverged"])
        self.lazy_outputs(self._publish_faces, ["top_wet", "bottom_dry"])
        self.lazy_outputs(self._publish_strips, ["_strip_x", "_strip_y", "waterline_y"])
        self.lazy_outputs(self._publish_sea, ["sea_eta"])

    def _publish_sea(self):
        if self._own_sea is not None:
            self.sea_eta = self._own_sea.elevation_and_rate(0.0, self.model.t)[0]
        else:
            self.sea_eta = float(self.eta)

    def _local_sea(self, t: float):
        """Elevation and strip kinematics at time t [s] from this FMU's own sea (``local_waves``), at
        the strip positions this FMU would have given a waves FMU."""
        self._refresh([self._publish_strips])
        c = self._sea_cache
        # a coupling iteration steps again from the same instant and state: the same sea
        if c is None or c[0] != t or not (np.array_equal(c[1], self._strip_x) and np.array_equal(c[2], self._strip_y)):
            out = c[3] if c is not None else tuple(np.empty(self.n_strips) for _ in range(4))
            self._own_sea.kinematics_into(self._strip_x, self._strip_y, np.full(self.n_strips, float(t)), *out)
            c = self._sea_cache = (t, self._strip_x, self._strip_y, out,
                                   self._own_sea.elevation_and_rate(self.waterline_y, t))
        for dst, src in zip((self._u, self._w, self._du, self._dw), c[3]):
            dst[:] = src
        self.eta, self.eta_rate = c[4]

    def _publish_motion(self):
        m = self.model
        c = m.compliance
        self._iface = np.concatenate([m.q, m.qd, m.reaction, c.position.ravel(), c.velocity.ravel(),
                                      m.impedance.ravel()])

    def _end_evaluation(self):
        """(L_HS, buoyancy, Q, Q_fluid) at the present state: the step's own, or before any step one made now."""
        m = self.model
        if m.end_eval is None:
            kin = StripKinematics(self._u, self._w, self._du, self._dw)
            Q, _, hs, Qf = m.forces(m.q, m.qd, self.eta, kin)
            return hs.submerged_length, hs.buoyancy, Q, Qf
        e = m.end_eval
        return e[0], e[1], e[3:6], e[6:9]

    def _publish_loads(self):
        m = self.model
        L, Fb, Q, Qf = self._end_evaluation()
        self.cm_x, self.cm_y = map(float, m.centre_of_mass())
        self.buoyancy, self.submerged_length = float(Fb), float(L)
        self.fluid_fx, self.fluid_fy, self.fluid_moment = map(float, Qf)
        self.tension_demand = m.tension_demand(Q=Q)
        self.kinetic_energy = m.kinetic_energy()
        self.lateral_mass = float(m.mass_matrix(m.q, L)[1, 1])
        self.newton_unconverged = float(m.newton_unconverged)

    def _publish_faces(self):
        flags = self.model.faces(self.eta)
        self.top_wet, self.bottom_dry = float(bool(flags & TOP_WET)), float(bool(flags & BOTTOM_DRY))

    def _publish_strips(self):
        m = self.model
        self.waterline_y = waterline_surge(m.props.water_depth, m.q[0], m.q[1], m.q[2])
        if m.end_strips is not None:
            self._strip_x, self._strip_y = m.end_strips
            return
        L = self._end_evaluation()[0]
        self._strip_x, self._strip_y = (np.asarray(a, dtype=float)
                                        for a in strip_positions(m.q, m.props.n_strips, L, m.props.length,
                                                                 m.props.strip_rule))

    def _build(self):
        props = self._props()
        mode = PITCH_MODE.name_of(self.initial_pitch_mode)
        hinge_mode = HINGE_MODE.name_of(self.hinge_mode)
        if self.lateral_force_input and hinge_mode != "prescribed":
            raise ParameterError(f"lateral_force_input = true chooses the hinge mode itself: hinge_mode must keep "
                                 f"its default 0 (prescribed), not {self.hinge_mode!r} ({hinge_mode})")
        pitch = self.initial_pitch
        if mode == "equilibrium":
            pitch = stable_equilibrium(props, self.initial_hinge_height, self.eta).pitch
        self.model = RigidHull(props, self.initial_hinge_height, self.initial_surge, pitch,
                               "mixed" if self.lateral_force_input else hinge_mode)
        check_submergence(props, self.model.hydrostatics(self.eta), pitch, 0.0)
        self._own_sea = make_wave_field(sea_values(self, "waves_")) if self.local_waves else None
        if hinge_mode != "free":
            # at rest the hinge takes what the hull's forces leave: the reaction output starts
            # consistent (a fixed-step master hands it to the tendon before the first step)
            m = self.model
            Q = m.forces(m.q, m.qd, self.eta, StripKinematics(self._u, self._w, self._du, self._dw))[0]
            m.reaction = np.array([Q[0], Q[1]], dtype=float)
        self.outputs_changed()

    def exit_initialization_mode(self):
        try:
            self._build()
            self._refresh()
            # a first step under hold_inputs_until keeps the hinge where the hull starts (on the
            # tendon's top), whatever an importer exchanged during initialisation
            x, y, _, vx, vy = self._iface[:5]
            self.snapshot_inputs(hinge_x_end=x, hinge_y_end=y, hinge_vx_end=vx, hinge_vy_end=vy)
        except Exception as exc:  # noqa: BLE001 - reported through the FMI logger
            self.fail(exc, "initialisation")

    def do_step(self, current_time, step_size):
        self.hold_inputs(current_time)
        # no state copy for a failed step: the physics assigns its state only after every check passed
        try:
            t0 = perf_counter()
            self.model.t = current_time
            if self._own_sea is not None:
                self._local_sea(current_time)
            fy = self.hinge_fy
            if self.extrapolate_inputs and self.lateral_force_input:
                rate = self._coupling_history.rates(current_time, np.array([fy]))
                fy += step_size * float(rate[0][0]) if rate else 0.0
            self.model.advance(step_size, (self.hinge_fx, fy), self._sea(current_time),
                               (self.hinge_x_end, self.hinge_y_end, self.hinge_vx_end, self.hinge_vy_end))
            self.physics_wall_time += perf_counter() - t0
            self._history.record(current_time, self._du, self._dw)
            if self.extrapolate_inputs and self.lateral_force_input:    # read only then
                self._coupling_history.record(current_time, np.array([self.hinge_fy]))
            self.outputs_changed()
        except Exception as exc:  # noqa: BLE001 - never let an exception leave do_step
            return self.discard(exc, f"step at t = {current_time:g} s")
        return True

    def _get_fmu_state(self):
        return {"model": self.model.get_state() if self.model is not None else None,
                "inputs": (self.hinge_fx, self.hinge_fy, self.eta, self.eta_rate, self._u.copy(), self._w.copy(),
                           self._du.copy(), self._dw.copy(), self.hinge_x_end, self.hinge_y_end,
                           self.hinge_vx_end, self.hinge_vy_end),
                "history": self._history.get_state(), "coupling_history": self._coupling_history.get_state()}

    def _set_fmu_state(self, state):
        (self.hinge_fx, self.hinge_fy, self.eta, self.eta_rate, u, w, du, dw, self.hinge_x_end, self.hinge_y_end,
         self.hinge_vx_end, self.hinge_vy_end) = state["inputs"]
        self._u, self._w, self._du, self._dw = (np.array(a) for a in (u, w, du, dw))
        if state["model"] is not None:
            self.model.restore(state["model"])
        self.outputs_changed()
        self._history.set_state(state["history"])
        self._coupling_history.set_state(state["coupling_history"])
