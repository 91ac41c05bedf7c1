"""FMU adapter of the random sea: ``fmus.waves.wave_field.WaveField`` behind FMI 2.0 co-simulation.

Stateless by default: the outputs after ``doStep(t, h)`` are the sea at
``t + h`` at the current station positions, so a master may roll back
freely (state get/set is offered all the same, for masters that save every
FMU). With ``extrapolate_inputs`` the positions received at t (the bodies'
at t, in a generic master's explicit exchange) are carried to t + h along
their backward difference, so that the sea at t + h is taken where the
bodies will be rather than a step behind; the last positions are then part
of the state.

The number of stations is fixed when the FMU is built (``n_stations``, the
``tlp-cosim build`` options); their positions are inputs with start values,
so a consumer may either connect its node positions or leave them at their
start values (the undisplaced positions it sets once as parameters would be).
"""
# No "from __future__" here: pythonfmu prepends an import when it rewrites the
# __init__ defaults at build time, and a __future__ import must come first.

from time import perf_counter

import numpy as np
from pythonfmu import Fmi2Causality

from fmus.common.fmi_adapter import TlpSlave
from fmus.common.fluid_kinematics import FLUID_FIELDS
from fmus.common.input_rates import InputHistory
from fmus.waves.sea_parameters import declare_sea_parameters, make_wave_field, sea_values
from fmus.waves.wave_field import WaveField


class TlpWaves(TlpSlave):
    description = ("Long-crested random sea (Pierson-Moskowitz or JONSWAP, Borgman's equal-energy "
                   "components, linear finite-depth wave theory, Wheeler stretching by default): "
                   "elevation at y = 0 and at the hull, fluid velocity and acceleration at n_stations points.")
    author = "tlp-cosim developers"
    version = "0.1.0"

    def __init__(self, n_stations: int = 60, **kwargs):
        super().__init__(**kwargs)
        self.n_stations = int(n_stations)
        C = Fmi2Causality
        self.declare_input_hold()
        self.declare_timing()
        declare_sea_parameters(self)
        self.parameter("extrapolate_inputs", False, "", "Read the station positions and hull_y as the bodies' "
                       "at the step's start and take the sea at the step's end where their backward "
                       "difference carries them (for a generic fixed-step master's explicit exchange); else "
                       "at the positions as given", bool)
        n = self.n_stations
        self.array("station", "x", "_x", C.input, "m", "Height above the sea floor",
                   500.0 * (np.arange(n) + 0.5) / n)
        self.array("station", "y", "_y", C.input, "m", "Horizontal position", np.zeros(n))
        self.scalar("eta", C.output, 0.0, "m", "Surface elevation above the MWL at y = 0")
        self.scalar("eta_rate", C.output, 0.0, "m/s", "Rate of the surface elevation at y = 0")
        self.scalar("hull_y", C.input, 0.0, "m", "Horizontal position of the hull's waterline (its axis at the "
                    "mean water level), where eta_hull is taken")
        self.scalar("eta_hull", C.output, 0.0, "m", "Surface elevation above the MWL at hull_y")
        self.scalar("eta_hull_rate", C.output, 0.0, "m/s", "Rate of the surface elevation at hull_y")
        for field, attr, unit, what in FLUID_FIELDS:
            self.array("station", field, attr, C.output, unit, what, np.zeros(n))
        self._field = None
        self._positions = InputHistory()

    def _make_field(self) -> WaveField:
        return make_wave_field(sea_values(self))

    def _update(self, t: float, ahead: float = 0.0):
        """The outputs at time t [s], at the station positions carried ``ahead`` [s] on (see
        ``extrapolate_inputs``)."""
        n = self.n_stations
        out = tuple(np.empty(n) for _ in range(4))
        x, y, hy = np.asarray(self._x, dtype=float), np.asarray(self._y, dtype=float), float(self.hull_y)
        rates = self._positions.rates(t - ahead, x, y, np.array([hy])) if ahead else None
        if rates:
            x, y, hy = x + ahead * rates[0], y + ahead * rates[1], hy + ahead * float(rates[2][0])
        self._field.kinematics_into(np.ascontiguousarray(x), np.ascontiguousarray(y), np.full(n, float(t)), *out)
        self._u, self._w, self._du, self._dw = out
        self.eta, self.eta_rate = self._field.elevation_and_rate(0.0, t)
        self.eta_hull, self.eta_hull_rate = self._field.elevation_and_rate(hy, t)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t0 = float(start_time)

    def exit_initialization_mode(self):
        try:
            self._field = self._make_field()
            self._update(getattr(self, "_t0", 0.0))
            self.snapshot_inputs()
        except Exception as exc:  # noqa: BLE001 - reported through the FMI logger
            self.fail(exc, "initialisation")

    def do_step(self, current_time, step_size):
        self.hold_inputs(current_time)
        try:
            t0 = perf_counter()
            if self.extrapolate_inputs:
                self._update(current_time + step_size, step_size)
                self._positions.record(current_time, self._x, self._y, np.array([float(self.hull_y)]))
            else:
                self._update(current_time + step_size)
            self.physics_wall_time += perf_counter() - t0
        except Exception as exc:  # noqa: BLE001 - never let an exception leave do_step
            return self.discard(exc, f"step at t = {current_time:g} s")
        return True

    # the station positions' last sample is state with extrapolate_inputs
    def _get_fmu_state(self):
        return {**super()._get_fmu_state(), "_positions_state": self._positions.get_state()}

    def _set_fmu_state(self, state):
        state = dict(state)
        history = state.pop("_positions_state", None)
        super()._set_fmu_state(state)
        self._positions.set_state(history)
