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

import math

import numpy as np
from pythonfmu import Fmi2Causality

from fmus.common.checks import check_range
from fmus.common.fmi_adapter import TlpSlave
from fmus.waves.wave_field import WaveField, make_spectrum


class TlpWaves(TlpSlave):
    description = ("Long-crested random sea (Pierson-Moskowitz or JONSWAP, Borgman's equal-energy "
                   "components, linear finite-depth wave theory, Wheeler stretching by default): "
                   "elevation at y = 0 and fluid velocity and acceleration at n_stations points.")
    author = "tlp-cosim developers"
    version = "0.1.0"

    def __init__(self, n_stations: int = 60, **kwargs):
        super().__init__(**kwargs)
        self.n_stations = int(n_stations)
        C = Fmi2Causality
        self.declare_input_hold()
        self.parameter("spectrum", "pierson-moskowitz", "", "Spectrum: pierson-moskowitz or jonswap", str)
        self.parameter("Hs", 9.0, "m", "Significant wave height; 0 gives calm water")
        self.parameter("Tp", 0.0, "s", "JONSWAP peak period; 0 takes the paper's PM peak for Hs")
        self.parameter("gamma", 3.3, "", "JONSWAP peak-enhancement factor")
        self.parameter("n_components", 200, "", "Number of Borgman components N", int)
        self.parameter("omega_max", 2 * math.pi, "rad/s", "Terminal frequency F of the spectrum")
        self.parameter("depth", 500.0, "m", "Water depth d (mean water level above the sea floor)")
        self.parameter("g", 9.81, "m/s2", "Gravitational acceleration")
        self.parameter("seed", 1, "", "Seed of the random phases (PCG64 raw stream)", int)
        self.parameter("stretching", "wheeler", "", "Kinematics above the MWL: wheeler, none or vertical", str)
        self.parameter("frequency_rule", "median", "", "Band frequency: median (energy) or upper (paper)", str)
        self.parameter("ramp_time", 0.0, "s", "Half-cosine ramp-in time of the sea (0: none)")
        n = self.n_stations
        self.array("station", "x", "_x", C.input, "m", "Height above the sea floor",
                   500.0 * (np.arange(n) + 0.5) / n)
        self.array("station", "y", "_y", C.input, "m", "Horizontal position", np.zeros(n))
        self.scalar("eta", C.output, 0.0, "m", "Surface elevation above the MWL at y = 0")
        self.scalar("eta_rate", C.output, 0.0, "m/s", "Rate of the surface elevation at y = 0")
        for field, attr, unit, what in (("u", "_u", "m/s", "Horizontal fluid velocity"),
                                        ("w", "_w", "m/s", "Vertical fluid velocity"),
                                        ("du", "_du", "m/s2", "Horizontal fluid acceleration"),
                                        ("dw", "_dw", "m/s2", "Vertical fluid acceleration")):
            self.array("station", field, attr, C.output, unit, what, np.zeros(n))
        self._field = None

    def _make_field(self) -> WaveField:
        spectrum = None if self.Hs == 0.0 else make_spectrum(self.spectrum, self.Hs, self.Tp,
                                                             self.gamma, self.g)
        return WaveField(spectrum, n_components=self.n_components, omega_max=self.omega_max,
                         depth=self.depth, seed=self.seed, frequency_rule=self.frequency_rule,
                         stretching=self.stretching, g=self.g, ramp_time=self.ramp_time)

    def _update(self, t: float):
        kin = self._field.kinematics(self._x, self._y, t)
        self._u, self._w, self._du, self._dw = kin.u, kin.w, kin.du, kin.dw
        self.eta = float(self._field.elevation(0.0, t))
        self.eta_rate = float(self._field.elevation_rate(0.0, t))

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t0 = float(start_time)

    def exit_initialization_mode(self):
        try:
            check_range("Hs", self.Hs, 0.0, unit="m")
            self._field = self._make_field()
            self._update(getattr(self, "_t0", 0.0))
            self.snapshot_inputs()
        except Exception as exc:  # noqa: BLE001 - reported through the FMI logger
            self.fail(exc, "initialisation")

    def do_step(self, current_time, step_size):
        self.hold_inputs(current_time)
        try:
            self._update(current_time + step_size)
        except Exception as exc:  # noqa: BLE001 - never let an exception leave do_step
            return self.discard(exc, f"step at t = {current_time:g} s")
        return True
