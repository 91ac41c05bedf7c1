"""A long-crested random sea: Borgman components and Airy kinematics at any points and times.

Coordinates follow the paper: ``x`` [m] is the height above the sea floor
(mean water level at x = depth), ``y`` [m] the horizontal position along the
direction the waves travel, ``t`` [s] time. Component n has

    eta_n = a cos(theta_n),  theta_n = k_n y - omega_n t + eps_n.

Amplitude: each Borgman band carries m0/N, so a = sqrt(2 m0 / N). The
paper's eq. (41) prints sqrt(A0/(4 B N)) = sqrt(m0/N), which gives only
half the variance (4 std(eta) = Hs / sqrt(2)); see docs/model-decisions.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fmus.common.checks import ParameterError, check_choice, check_int, check_range
from fmus.common.jit import kernel
from fmus.waves.current import add_current
from fmus.waves.dispersion import wave_number
from fmus.waves.spectra import GRAVITY, Jonswap, PiersonMoskowitz, dnv_gamma

__all__ = ["WaveField", "Kinematics", "phases_from_seed", "make_spectrum", "kinematics_kernel", "elevation_kernel",
           "STRETCHING_MODES", "FREQUENCY_RULES"]

STRETCHING_MODES = ("wheeler", "none", "vertical")
"""Kinematics above the mean water level:

- ``wheeler`` (default): the water column from the floor to the instantaneous
  surface is mapped onto [0, depth], x' = x d / (d + eta); kinematics at the
  surface are those linear theory gives at the MWL; zero above the surface.
- ``none``: linear theory below the MWL, zero above it (OpenFAST WaveStMod=0).
- ``vertical``: below the MWL as linear theory; from the MWL to the surface
  the MWL values (OpenFAST WaveStMod=1); zero above the surface.
"""

FREQUENCY_RULES = ("median", "upper")
"""Which frequency represents a Borgman band:

- ``median`` (default): the frequency that halves the band's energy; the
  result hardly depends on the terminal frequency omega_max.
- ``upper``: the band's upper edge, as in the paper's eq. (41)-(42); the last
  component then sits at omega_max itself.
"""


@dataclass(frozen=True)
class Kinematics:
    """Fluid velocity [m/s] and local acceleration [m/s^2]; ``u`` horizontal (+y), ``w`` vertical (+x)."""

    u: np.ndarray
    w: np.ndarray
    du: np.ndarray
    dw: np.ndarray


def phases_from_seed(seed: int, n: int) -> np.ndarray:
    """N phases uniform on [0, 2 pi), the same bit for bit on every platform and numpy version.

    They come from the raw 64-bit stream of PCG64 (whose stream numpy
    guarantees not to change), the top 53 bits taken as a fraction; no
    distribution method (whose algorithms numpy may revise) is involved.
    """
    seed = check_int("seed", seed, 0, 2**63 - 1)
    raw = np.random.PCG64(seed).random_raw(n)
    return (raw >> np.uint64(11)).astype(np.float64) * (2.0 * math.pi / 2.0**53)


def make_spectrum(kind: str, Hs: float, Tp: float = 0.0, gamma: float = 3.3, g: float = GRAVITY):
    """A spectrum by name: ``pierson-moskowitz`` (Hs only) or ``jonswap`` (Hs, Tp, gamma).

    For JONSWAP, ``Tp = 0`` takes the peak period of the paper's PM spectrum
    of the same Hs, so that ``jonswap`` with gamma = 1 is the PM shape, and
    ``gamma = 0`` takes the DNV-RP-C205 / IEC 61400-3 value for Hs and Tp
    (:func:`~fmus.waves.spectra.dnv_gamma`). Pierson-Moskowitz has neither: a
    Tp or gamma other than their defaults (0 and 3.3) given with it is refused
    (it would be ignored).
    """
    kind = check_choice("spectrum", kind, ("pierson-moskowitz", "jonswap"))
    if kind == "pierson-moskowitz":
        if Tp != 0.0:
            raise ParameterError("Tp", Tp, "0 with spectrum = pierson-moskowitz, whose peak follows from Hs; "
                                 "a peak period needs spectrum = jonswap", "s", "applies to jonswap only")
        if gamma not in (3.3, 0.0):
            raise ParameterError("gamma", gamma, "3.3 (unused) with spectrum = pierson-moskowitz; a peak "
                                 "enhancement needs spectrum = jonswap", "", "applies to jonswap only")
        return PiersonMoskowitz(Hs, g=g)
    if Tp == 0.0:
        Tp = 2 * math.pi / PiersonMoskowitz(Hs, g=g).peak_frequency
    check_steepness(Hs, Tp, g)
    if gamma == 0.0:
        gamma = dnv_gamma(Hs, Tp)
    elif gamma < 1.0:
        raise ParameterError("gamma", gamma, "0 (the DNV-RP-C205 / IEC 61400-3 value for Hs and Tp) or [1, 20]")
    return Jonswap(Hs, Tp, gamma)


def steepness_limit(Tp: float) -> float:
    """DNV-RP-C205's limit of the average steepness ``S_p = 2 pi Hs / (g Tp^2)`` of a sea state: 1/15 for
    Tp up to 8 s, 1/25 from 15 s, linear in Tp between (its section 3.5.5.4). Steeper seas break: linear
    theory, and the Morison loads on it, do not describe them."""
    if Tp <= 8.0:
        return 1.0 / 15.0
    if Tp >= 15.0:
        return 1.0 / 25.0
    return 1.0 / 15.0 + (Tp - 8.0) / 7.0 * (1.0 / 25.0 - 1.0 / 15.0)


def check_steepness(Hs: float, Tp: float, g: float = GRAVITY) -> None:
    """Refuse a sea state of ``Hs`` [m] and peak period ``Tp`` [s] steeper than :func:`steepness_limit`."""
    s = 2 * math.pi * Hs / (g * Tp * Tp)
    lim = steepness_limit(Tp)
    if s > lim:
        raise ParameterError("Hs", Hs, f"<= {lim * g * Tp * Tp / (2 * math.pi):.4g} m at Tp = {Tp:g} s (steepness "
                             f"2 pi Hs / (g Tp^2) = {s:.3g} > {lim:.4g}, DNV-RP-C205's limit: the sea would break)",
                             "m", "is too steep for its peak period")


MAX_STEEPNESS = 1.0 / 7.0
"""Wave height over wavelength beyond which a regular wave breaks (Miche's deep-water limit):
linear theory has no meaning there, so such a wave is refused."""


def regular_wave(H: float, T: float, depth: float, g: float = GRAVITY, **kw) -> "WaveField":
    """A regular Airy wave of height ``H`` [m] (crest to trough) and period ``T`` [s], its crest at y = 0
    at t = 0; refused when steeper than :data:`MAX_STEEPNESS`."""
    check_range("Tp", T, 0.0, 40.0, lo_open=True, unit="s")
    w = 2 * math.pi / T
    k = float(wave_number(np.array([w]), depth, g)[0])
    steep = H * k / (2 * math.pi)
    if steep > MAX_STEEPNESS:
        raise ParameterError("Hs", H, f"<= {MAX_STEEPNESS * 2 * math.pi / k:.4g} m for a period of {T:g} s "
                             f"(steepness H/L = {steep:.3g} > 1/7: the wave breaks)", "m", "is too steep")
    return WaveField.from_components(w, H / 2, 0.0, depth=depth, g=g, **kw)


def wave_from_series(t, eta, depth: float, omega_max: float, g: float = GRAVITY, **kw) -> "WaveField":
    """The sea whose elevation at y = 0 is the given record ``eta`` [m] at uniform times ``t`` [s] (from
    ``t[0]``): its Fourier components up to ``omega_max`` [rad/s], each travelling as a linear wave, so
    the record is reproduced at y = 0 (periodically, with period its length; the mean is removed)."""
    t, eta = np.asarray(t, float), np.asarray(eta, float)
    if t.size < 8 or t.shape != eta.shape or not np.all(np.isfinite(t)) or not np.all(np.isfinite(eta)):
        raise ParameterError("elevation_series", f"{t.size} points", "at least 8 finite pairs t:eta")
    dt = np.diff(t)
    if np.any(dt <= 0) or np.ptp(dt) > 1e-6 * dt.mean():
        raise ParameterError("elevation_series", "its times", "increasing and uniformly spaced")
    n = t.size
    X = np.fft.rfft(eta - eta.mean()) / n
    w = 2 * math.pi * np.fft.rfftfreq(n, dt.mean())
    amp = 2 * np.abs(X)
    if n % 2 == 0:
        amp[-1] /= 2                       # the Nyquist term appears once
    # eta(t) = sum amp cos(w (t - t0) + arg X); the field's elevation at y = 0 is amp cos(phase - w t)
    phase = -np.angle(X) + w * t[0]
    keep = (w > 0) & (w <= omega_max) & (amp > 0)
    if not np.any(keep):
        raise ParameterError("elevation_series", "its spectrum", f"components between 0 and omega_max = {omega_max:g} rad/s")
    return WaveField.from_components(w[keep], amp[keep], phase[keep], depth=depth, g=g, **kw)


class WaveField:
    """Random sea by Borgman's equal-energy method, linear theory in finite depth.

    Parameters
    ----------
    spectrum : PiersonMoskowitz, Jonswap or None
        The target spectrum; None is calm water (no components).
    n_components : int
        Number of Borgman bands N, >= 1. Default 200.
    omega_max : float
        Terminal frequency F [rad/s], above the spectral peak. Default 2 pi
        (1 Hz), well above the paper's Case 1 pitch frequency (0.83 Hz), so
        that every resonance of the paper's models lies inside the band.
    depth : float
        Water depth d [m], > 0. Default 500 (the paper).
    seed : int
        Seed of the phases, >= 0. Default 1.
    frequency_rule : str
        ``median`` (default) or ``upper``; see :data:`FREQUENCY_RULES`.
    stretching : str
        ``wheeler`` (default), ``none`` or ``vertical``; see :data:`STRETCHING_MODES`.
    g : float
        Gravitational acceleration [m/s^2].
    phases : array, optional
        Phases [rad] to use instead of those of ``seed``.
    ramp_time : float
        The sea is switched on over this time [s] with a half-cosine ramp
        r(t) = (1 - cos(pi t / ramp_time)) / 2, applied to the elevation and
        the kinematics (with the ramp's own rate in the derivatives), so that
        a run does not start with a jump. Default 0 (no ramp).
    """

    def __init__(self, spectrum, n_components: int = 200, omega_max: float = 2 * math.pi,
                 depth: float = 500.0, seed: int = 1, frequency_rule: str = "median",
                 stretching: str = "wheeler", g: float = GRAVITY, phases=None, ramp_time: float = 0.0,
                 current=None):
        self.spectrum = spectrum
        # a steady current (fmus/waves/current.py), added to the horizontal velocity; not ramped
        self.current = current
        self.ramp_time = check_range("ramp_time", ramp_time, 0.0, unit="s")
        self.n_components = check_int("n_components", n_components, 1)
        self.depth = check_range("depth", depth, 0.0, lo_open=True, unit="m")
        self.g = check_range("g", g, 0.0, lo_open=True, unit="m/s2")
        self.seed = check_int("seed", seed, 0, 2**63 - 1)
        self.frequency_rule = check_choice("frequency_rule", frequency_rule, FREQUENCY_RULES)
        self.stretching = check_choice("stretching", stretching, STRETCHING_MODES)
        self.omega_max = check_range("omega_max", omega_max, 0.0, lo_open=True, unit="rad/s")
        if spectrum is None:
            empty = np.zeros(0)
            self.partition_edges = empty
            self.m0 = 0.0
            self._set_components(empty, empty, empty)
            return
        wp = spectrum.peak_frequency
        if not self.omega_max > wp:
            raise ParameterError("omega_max", omega_max,
                                 f"> {wp:.4g} rad/s, the peak frequency of {spectrum!r}", "rad/s")
        N = self.n_components
        self.m0 = spectrum.m0(self.omega_max)
        n = np.arange(1, N + 1, dtype=float)
        edges = spectrum.partition(self.m0 * n[:-1] / N)
        self.partition_edges = np.concatenate([[0.0], edges, [self.omega_max]])
        if self.frequency_rule == "median":
            self.omega = spectrum.partition(self.m0 * (n - 0.5) / N)
        else:
            self.omega = self.partition_edges[1:].copy()
        if phases is None:
            phases = phases_from_seed(self.seed, N)
        phases = np.asarray(phases, dtype=float)
        if phases.shape != (N,):
            raise ParameterError("phases", f"array of shape {phases.shape}", f"shape ({N},)")
        self._set_components(self.omega, np.full(N, math.sqrt(2.0 * self.m0 / N)), phases)

    def _set_components(self, omega, amplitude, phase):
        self.omega = np.array(omega, dtype=float)
        self.amplitude = np.array(amplitude, dtype=float)
        self.phase = np.array(phase, dtype=float)
        self.k = wave_number(self.omega, self.depth, self.g)
        # cosh(kx)/sinh(kd) = [e^{k(x-d)} + e^{-k(x+d)}] / [1 - e^{-2kd}]: no overflow in deep water
        self._inv = 1.0 / -np.expm1(-2.0 * self.k * self.depth)
        self._shallow = self.k * self.depth <= 40.0
        self._e2d = np.where(self._shallow, np.exp(-2.0 * self.k * self.depth), 0.0)
        self._mode = STRETCHING_MODES.index(self.stretching)

    @classmethod
    def from_components(cls, omega, amplitude, phase, depth: float = 500.0,
                        stretching: str = "wheeler", g: float = GRAVITY, ramp_time: float = 0.0,
                        current=None) -> "WaveField":
        """A sea of given components: frequencies [rad/s], amplitudes [m], phases [rad].

        One component is a regular Airy wave; use it for tests and for
        deterministic design waves.
        """
        wf = cls(None, depth=depth, stretching=stretching, g=g, ramp_time=ramp_time, current=current)
        wf._set_components(np.atleast_1d(omega), np.atleast_1d(amplitude), np.atleast_1d(phase))
        wf.n_components = wf.omega.size
        wf.m0 = float(np.sum(wf.amplitude**2) / 2)
        return wf

    # ------------------------------------------------------------------ ramp
    def ramp(self, t):
        """Ramp factor r(t) [-] and its rate [1/s] (1 and 0 after ramp_time), at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        r, dr = np.empty(t.size), np.empty(t.size)
        _ramp_array(np.ascontiguousarray(t).ravel(), self.ramp_time, r, dr)
        return r.reshape(t.shape), dr.reshape(t.shape)

    # ------------------------------------------------------------------ elevation
    def _elevation_points(self, y, t):
        y, t = np.broadcast_arrays(np.asarray(y, dtype=float), np.asarray(t, dtype=float))
        e, de = np.empty(y.size), np.empty(y.size)
        _elevation_array(self.k, self.omega, self.amplitude, self.phase, _flat(y), _flat(t), self.ramp_time, e, de)
        return e.reshape(y.shape), de.reshape(y.shape)

    def elevation(self, y, t):
        """Surface elevation eta [m] above the MWL at positions ``y`` [m] and times ``t`` [s] (broadcast)."""
        return self._elevation_points(y, t)[0]

    def elevation_and_rate(self, y: float, t: float) -> tuple[float, float]:
        """(eta [m], d eta/dt [m/s]) at one position y [m] and time t [s]: ``elevation`` and
        ``elevation_rate`` of a single point, in one compiled pass."""
        return elevation_kernel(self.k, self.omega, self.amplitude, self.phase, float(y), float(t), self.ramp_time)

    def elevation_rate(self, y, t):
        """d eta / dt [m/s] at positions ``y`` [m] and times ``t`` [s] (broadcast)."""
        return self._elevation_points(y, t)[1]

    # ------------------------------------------------------------------ kinematics
    def kinematics(self, x, y, t) -> Kinematics:
        """Fluid velocity and local acceleration at heights ``x`` [m], positions ``y`` [m], times ``t`` [s].

        Inputs broadcast together; each output has the broadcast shape. Points
        above the water (as the stretching mode defines it) get zeros.
        """
        x, y, t = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x, y, t)))
        shape = x.shape
        xf, yf, tf = (_flat(a) for a in (x, y, t))
        out = [np.empty(xf.size) for _ in range(4)]
        self.kinematics_into(xf, yf, tf, *out)
        return Kinematics(*(o.reshape(shape) for o in out))

    def kinematics_into(self, x, y, t, u, w, du, dw):
        """``kinematics`` at stations given as contiguous float arrays of one size (x, y [m], t [s]),
        written into u, w, du, dw: the allocation-free path of the FMU adapters."""
        kinematics_kernel(self.k, self.omega, self.amplitude, self.phase, self._inv, self._shallow, self._e2d,
                          self.depth, self._mode, self.ramp_time, x, y, t, u, w, du, dw)
        c = self.current
        if c is not None and c.active:
            add_current(c.code, c.speed, c.bottom_speed, c.exponent, c.table_z, c.table_u, self.depth, x,
                        u, w, du, dw)


def _flat(a) -> np.ndarray:
    """A contiguous, writable float copy of ``a``, flattened (broadcast views are read-only, which
    numba warns about)."""
    return np.array(a, dtype=float).ravel()


_WHEELER, _NONE, _VERTICAL = (STRETCHING_MODES.index(m) for m in ("wheeler", "none", "vertical"))
_SAME = 1e-14   # relative difference of two spacings that a recurrence treats as equal


@kernel
def kinematics_kernel(k, omega, amp, phase, inv, shallow, e2d, depth, mode, ramp_time, x, y, t, u, w, du, dw):
    """Airy kinematics of the components at stations (x, y, t), with the ramp of ``ramp_time`` [s].

    cosh(k x)/sinh(k d) and sinh(k x)/sinh(k d) are written as [e1 +- e2] / [1 - e^{-2kd}] with
    e1 = e^{k(x-d)} and e2 = e^{-k(x+d)} = e^{-2kd} / e1 (no overflow in deep water; e2 is left out
    where k d > 40, and e1 below 1e-300 is taken as 0: what that leaves out at the stations above
    is below 1e-19 of the component's amplitude, and no product goes subnormal).

    Two recurrences save the transcendental functions that dominate the cost, along a run of
    stations at one instant: where the y spacing to the next station repeats the one from the
    previous station, the phases rotate by k dy; where a (stretched) height spacing repeats the
    previous one, rising, the exponentials are multiplied by e^{+-k dx}. Spacings count as equal
    to a relative 1e-14. The first station of a run takes the formulas; so a run of stations gives
    the same bits whatever stations come before it in the call, and a body evaluating its own
    stations gets the waves FMU's values exactly.
    """
    N = k.size
    ns = x.size
    c, s = np.empty(N), np.empty(N)
    cr, sr = np.empty(N), np.empty(N)
    ca, sa, ca2, sa2 = np.empty(N), np.empty(N), np.empty(N), np.empty(N)
    e1, e2 = np.empty(N), np.empty(N)
    r1, r2 = np.empty(N), np.empty(N)
    have_phase = False
    have_rot = False
    dy_ref = 0.0
    have_depth = False
    have_dx = False
    have_ratio = False
    dx_ref = 0.0
    yp = tp = xp = 0.0
    eta0 = 0.0
    ri = 1.0
    dri = 0.0
    for i in range(ns):
        # ---- phases at (y_i, t_i), and what depends on them alone
        new_phase = True
        same_t = have_phase and t[i] == tp
        dy = y[i] - yp
        if same_t and y[i] == yp:
            new_phase = False
        elif same_t and have_rot and abs(dy - dy_ref) <= _SAME * abs(dy_ref):
            for n in range(N):
                cn = c[n] * cr[n] - s[n] * sr[n]
                s[n] = s[n] * cr[n] + c[n] * sr[n]
                c[n] = cn
        elif (same_t and i + 1 < ns and t[i + 1] == t[i]
              and abs((y[i + 1] - y[i]) - dy) <= _SAME * abs(dy)):
            # a run of equal spacings starts at the previous station: rotate from it
            dy_ref = dy
            for n in range(N):
                cr[n] = math.cos(k[n] * dy)
                sr[n] = math.sin(k[n] * dy)
                cn = c[n] * cr[n] - s[n] * sr[n]
                s[n] = s[n] * cr[n] + c[n] * sr[n]
                c[n] = cn
            have_rot = True
        else:
            for n in range(N):
                th = k[n] * y[i] - omega[n] * t[i] + phase[n]
                c[n] = math.cos(th)
                s[n] = math.sin(th)
            have_rot = False
        if new_phase:
            ri, dri = ramp_factor(t[i], ramp_time)
            eta0 = 0.0
            for n in range(N):
                aw = amp[n] * omega[n]
                aw2 = aw * omega[n]
                ca[n] = c[n] * aw
                sa[n] = s[n] * aw
                ca2[n] = c[n] * aw2
                sa2[n] = s[n] * aw2
                eta0 += c[n] * amp[n]
        have_phase = True
        yp, tp = y[i], t[i]
        # ---- the surface and the stretched height
        xe = x[i]
        if mode == _NONE:
            wet = x[i] <= depth
        else:
            eta = eta0 * ri
            wet = x[i] <= depth + eta
            if mode == _WHEELER:
                xe = x[i] * depth / (depth + eta)
            else:
                xe = min(x[i], depth)
        if not wet:
            u[i] = w[i] = du[i] = dw[i] = 0.0
            have_depth = have_dx = have_ratio = False
            continue
        # ---- depth factors at xe
        dx = xe - xp
        if have_depth and have_dx and dx > 0.0 and abs(dx - dx_ref) <= _SAME * dx_ref:
            if not have_ratio:
                for n in range(N):
                    r1[n] = math.exp(k[n] * dx_ref)
                    r2[n] = 1.0 / r1[n]
                have_ratio = True
            for n in range(N):
                e1[n] *= r1[n]
                e2[n] *= r2[n]
        else:
            have_ratio = False
            have_dx = have_depth
            dx_ref = dx
            for n in range(N):
                v1 = math.exp(k[n] * (xe - depth))
                e1[n] = v1 if v1 > 1e-300 else 0.0
                e2[n] = e2d[n] / v1 if shallow[n] else 0.0
        have_depth = True
        xp = xe
        su = sw = sdu = sdw = 0.0
        for n in range(N):
            ch = (e1[n] + e2[n]) * inv[n]
            sh = (e1[n] - e2[n]) * inv[n]
            su += ch * ca[n]
            sw += sh * sa[n]
            sdu += ch * sa2[n]
            sdw += sh * ca2[n]
        u[i] = su * ri
        w[i] = sw * ri
        du[i] = sdu * ri + su * dri
        dw[i] = -sdw * ri + sw * dri


@kernel
def ramp_factor(t, ramp_time):
    """The half-cosine ramp r(t) = (1 - cos(pi t / T)) / 2 [-] and its rate [1/s]; 1 and 0 for T <= 0."""
    if ramp_time <= 0.0:
        return 1.0, 0.0
    x = min(max(t / ramp_time, 0.0), 1.0)
    r = 0.5 * (1 - math.cos(math.pi * x))
    dr = 0.5 * math.pi / ramp_time * math.sin(math.pi * x) if 0.0 < t < ramp_time else 0.0
    return r, dr


@kernel
def _ramp_array(t, ramp_time, r, dr):
    for i in range(t.size):
        r[i], dr[i] = ramp_factor(t[i], ramp_time)


@kernel
def _elevation_array(k, omega, amp, phase, y, t, ramp_time, e, de):
    for i in range(y.size):
        e[i], de[i] = elevation_kernel(k, omega, amp, phase, y[i], t[i], ramp_time)


@kernel
def elevation_kernel(k, omega, amp, phase, y, t, ramp_time):
    """(eta [m], d eta/dt [m/s]) at one point y [m] and time t [s], with the ramp of ``ramp_time`` [s]."""
    r, dr = ramp_factor(t, ramp_time)
    e = 0.0
    de = 0.0
    for n in range(k.size):
        th = k[n] * y - omega[n] * t + phase[n]
        e += amp[n] * math.cos(th)
        de += amp[n] * omega[n] * math.sin(th)
    return e * r, de * r + e * dr
