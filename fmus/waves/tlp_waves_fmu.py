"""FMU adapter of the random sea: ``fmus.waves.wave_field.WaveField`` behind FMI 2.0 co-simulation.

Stateless: the outputs after ``doStep(t, h)`` are the sea at ``t + h`` and
the current station positions, so a master may roll back freely (state
get/set is offered all the same, for masters that save every FMU).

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

    def _make_field(self) -> WaveField:
        return make_wave_field(sea_values(self))

    def _update(self, t: float):
        n = self.n_stations
        out = tuple(np.empty(n) for _ in range(4))
        self._field.kinematics_into(np.ascontiguousarray(self._x, dtype=float),
                                    np.ascontiguousarray(self._y, dtype=float), np.full(n, float(t)), *out)
        self._u, self._w, self._du, self._dw = out
        self.eta, self.eta_rate = self._field.elevation_and_rate(0.0, t)
        self.eta_hull, self.eta_hull_rate = self._field.elevation_and_rate(float(self.hull_y), t)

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
            self._update(current_time + step_size)
            self.physics_wall_time += perf_counter() - t0
        except Exception as exc:  # noqa: BLE001 - never let an exception leave do_step
            return self.discard(exc, f"step at t = {current_time:g} s")
        return True
