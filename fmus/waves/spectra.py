"""One-sided wave-elevation spectra S(omega) [m^2 s / rad] with their cumulative energy.

Borgman's equal-energy method needs the inverse of the cumulative spectrum,
so every spectrum here offers ``cumulative(omega)`` [m^2] (energy between 0
and omega) and ``partition(levels)`` (the frequencies where the cumulative
energy reaches given values), both accurate to rounding.

References: Pierson & Moskowitz (1964); the paper's eq. (38)-(40);
Hasselmann et al. (1973) for JONSWAP; DNV-RP-C205 section 3.5.5.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from fmus.common.checks import ParameterError, check_range

MIN_HS = 1e-3
"""The smallest significant wave height [m] of a spectrum: below a millimetre the spectrum's constants
underflow (Hs^2 of 1e-200 m is 0); Hs = 0 is calm water."""

__all__ = ["MIN_HS", "PiersonMoskowitz", "Jonswap", "TabulatedSpectrum", "GRAVITY", "dnv_gamma", "parse_pairs"]

GRAVITY = 9.81
"""Default gravitational acceleration [m/s^2]; the paper's derived values use 9.81."""


class _GeneralisedPM:
    """S(omega) = A / omega^5 exp(-B / omega^4): the shape that PM and JONSWAP share."""

    def __init__(self, A: float, B: float):
        self.A, self.B = A, B

    def density(self, omega):
        """Spectral density [m^2 s/rad] at ``omega`` [rad/s]; zero at and below 0."""
        w = np.asarray(omega, dtype=float)
        out = np.zeros_like(w)
        pos = w > 0
        wp = w[pos]
        out[pos] = self.A / wp**5 * np.exp(-self.B / wp**4)
        return out

    def cumulative(self, omega):
        """Energy [m^2] between 0 and ``omega`` [rad/s]: A/(4B) exp(-B/omega^4)."""
        w = np.asarray(omega, dtype=float)
        out = np.zeros_like(w)
        pos = w > 0
        out[pos] = self.A / (4 * self.B) * np.exp(-self.B / w[pos] ** 4)
        return out

    def m0(self, omega_max: float = math.inf) -> float:
        """Variance of the elevation [m^2] up to ``omega_max`` [rad/s]."""
        return float(self.cumulative(np.float64(omega_max))) if math.isfinite(omega_max) \
            else self.A / (4 * self.B)

    def partition(self, levels):
        """Frequencies [rad/s] at which the cumulative energy equals ``levels`` [m^2]."""
        e = np.asarray(levels, dtype=float)
        return (self.B / np.log(self.A / (4 * self.B) / e)) ** 0.25

    @property
    def peak_frequency(self) -> float:
        """Frequency of the spectral peak [rad/s]: (4B/5)^(1/4)."""
        return (0.8 * self.B) ** 0.25


class PiersonMoskowitz(_GeneralisedPM):
    """The paper's Pierson-Moskowitz spectrum, eq. (38)-(40), fixed by Hs alone.

    S(omega) = A0/omega^5 exp(-B/omega^4), A0 = alpha g^2, B = beta / Hs^2.

    Parameters
    ----------
    Hs : float
        Significant wave height [m], > 0.
    g : float
        Gravitational acceleration [m/s^2].
    alpha : float
        Phillips constant [-], 8.1e-3 in the paper.
    beta : float
        [m^2/s^4], 3.11 in the paper. With these constants 4 sqrt(m0) equals
        1.0012 Hs, not exactly Hs: the paper's constants are rounded.
    """

    def __init__(self, Hs: float, g: float = GRAVITY, alpha: float = 8.1e-3, beta: float = 3.11):
        self.Hs = check_range("Hs", Hs, MIN_HS, unit="m")
        self.g = check_range("g", g, 0.0, lo_open=True, unit="m/s2")
        super().__init__(alpha * g**2, beta / self.Hs**2)

    def __repr__(self):
        return f"PiersonMoskowitz(Hs={self.Hs:g})"


def dnv_gamma(Hs: float, Tp: float) -> float:
    """The JONSWAP peak enhancement that DNV-RP-C205 (section 3.5.5) and IEC 61400-3 take when none is
    given: 5 for ``Tp / sqrt(Hs) <= 3.6``, ``exp(5.75 - 1.15 Tp / sqrt(Hs))`` up to 5, then 1 (s, m)."""
    r = Tp / math.sqrt(Hs)
    if r <= 3.6:
        return 5.0
    if r < 5.0:
        return math.exp(5.75 - 1.15 * r)
    return 1.0


class Jonswap:
    """JONSWAP spectrum: a PM shape of peak ``2 pi / Tp`` with peak enhancement gamma.

    S(omega) = C S_PM(omega; Hs, Tp) gamma^r, r = exp(-(omega - wp)^2 / (2 sigma^2 wp^2)),
    sigma = 0.07 below the peak and 0.09 above. C is computed by integration
    (not Goda's approximation) so that the variance is exactly Hs^2/16;
    gamma = 1 gives back the PM shape exactly.

    Parameters
    ----------
    Hs : float
        Significant wave height [m], > 0.
    Tp : float
        Peak period [s], > 0.
    gamma : float
        Peak-enhancement factor [-], in [1, 20] (3.3 for the North Sea).
    """

    sigma_a = 0.07
    sigma_b = 0.09
    _N_TABLE = 4001

    def __init__(self, Hs: float, Tp: float, gamma: float = 3.3):
        self.Hs = check_range("Hs", Hs, MIN_HS, unit="m")
        self.Tp = check_range("Tp", Tp, 0.0, lo_open=True, unit="s")
        self.gamma = check_range("gamma", gamma, 1.0, 20.0)
        wp = 2 * math.pi / self.Tp
        self._wp = wp
        self._base = _GeneralisedPM(5.0 / 16.0 * self.Hs**2 * wp**4, 1.25 * wp**4)
        # The enhancement gamma^r - 1 vanishes (below 1e-30 of the peak) beyond
        # 12 sigma; its integral is tabulated with Gauss-Legendre panels and
        # interpolated with the exact derivative (Hermite, error O(h^4)).
        lo, hi = wp * (1 - 12 * self.sigma_a), wp * (1 + 12 * self.sigma_b)
        self._bump_lo, self._bump_hi = max(lo, 1e-9), hi
        x = np.linspace(self._bump_lo, self._bump_hi, self._N_TABLE)
        gx, gw = np.polynomial.legendre.leggauss(8)
        a, b = x[:-1], x[1:]
        mid, half = (a + b) / 2, (b - a) / 2
        nodes = mid[:, None] + half[:, None] * gx[None, :]
        panel = (self._bump_density(nodes) * gw[None, :]).sum(axis=1) * half
        cum = np.concatenate([[0.0], np.cumsum(panel)])
        self._bump_spline = CubicHermiteSpline(x, cum, self._bump_density(x))
        self._bump_total = float(cum[-1])
        self._C = self._base.m0() / (self._base.m0() + self._bump_total)

    def _bump_density(self, w):
        w = np.asarray(w, dtype=float)
        return self._base.density(w) * (self._enhancement(w) - 1.0)

    def _enhancement(self, w):
        sigma = np.where(w <= self._wp, self.sigma_a, self.sigma_b)
        r = np.exp(-((w - self._wp) ** 2) / (2 * sigma**2 * self._wp**2))
        return self.gamma**r

    @property
    def peak_frequency(self) -> float:
        return self._wp

    def density(self, omega):
        w = np.asarray(omega, dtype=float)
        return self._C * self._base.density(w) * self._enhancement(w)

    def cumulative(self, omega):
        w = np.asarray(omega, dtype=float)
        bump = np.where(w <= self._bump_lo, 0.0,
                        np.where(w >= self._bump_hi, self._bump_total,
                                 self._bump_spline(np.clip(w, self._bump_lo, self._bump_hi))))
        return self._C * (self._base.cumulative(w) + bump)

    def m0(self, omega_max: float = math.inf) -> float:
        if not math.isfinite(omega_max):
            return self.Hs**2 / 16.0
        return float(self.cumulative(np.float64(omega_max)))

    def partition(self, levels):
        e = np.asarray(levels, dtype=float)
        # Safeguarded Newton: the cumulative is monotone and its derivative is
        # the density; a step leaving the bracket [lo, hi] is replaced by
        # bisection, so the sharp peak of a large gamma cannot throw it off.
        total = self.m0()
        if np.any((e < 0) | (e >= total)):
            raise ValueError(f"energy levels must lie in [0, {total:g}) m^2")
        lo = np.full(e.shape, 1e-3 * self._wp)
        hi = np.full(e.shape, self._wp)
        while np.any(self.cumulative(hi) < e):
            hi = np.where(self.cumulative(hi) < e, 2 * hi, hi)
        w = 0.5 * (lo + hi)
        for _ in range(200):
            f = self.cumulative(w) - e
            lo = np.where(f < 0, w, lo)
            hi = np.where(f >= 0, w, hi)
            newton = w - f / np.maximum(self.density(w), 1e-300)
            inside = (newton > lo) & (newton < hi)
            w_new = np.where(inside, newton, 0.5 * (lo + hi))
            done = np.abs(w_new - w) <= 4e-16 * w
            w = w_new
            if np.all(done):
                break
        return w

    def __repr__(self):
        return f"Jonswap(Hs={self.Hs:g}, Tp={self.Tp:g}, gamma={self.gamma:g})"


class TabulatedSpectrum:
    """A spectrum given as a table: S(omega) linear between the points, zero outside them.

    Built from frequencies ``f`` [Hz] and densities ``S_f`` [m^2/Hz] (what buoys, hindcasts and MHKiT
    give); held internally per rad/s (S(omega) = S_f / (2 pi)). Its cumulative energy is integrated
    exactly on the linear pieces (a quadratic on each), and ``partition`` inverts it piece by piece.
    """

    def __init__(self, f, S_f):
        f = np.asarray(f, dtype=float)
        S_f = np.asarray(S_f, dtype=float)
        if f.ndim != 1 or f.size < 2 or f.shape != S_f.shape:
            raise ParameterError("spectrum_table", f"{f.size} points", "at least 2 pairs f:S")
        if np.any(~np.isfinite(f)) or np.any(~np.isfinite(S_f)) or np.any(np.diff(f) <= 0) or f[0] < 0:
            raise ParameterError("spectrum_table", "its frequencies", "finite, >= 0 and increasing")
        if np.any(S_f < 0) or not np.any(S_f > 0):
            raise ParameterError("spectrum_table", "its densities", "finite, >= 0, not all zero")
        self.w = 2 * math.pi * f
        self.S = S_f / (2 * math.pi)
        seg = 0.5 * (self.S[1:] + self.S[:-1]) * np.diff(self.w)
        self._cum = np.concatenate([[0.0], np.cumsum(seg)])
        self.Hs = 4.0 * math.sqrt(self._cum[-1])

    def density(self, omega):
        return np.interp(np.asarray(omega, dtype=float), self.w, self.S, left=0.0, right=0.0)

    def cumulative(self, omega):
        w = np.clip(np.asarray(omega, dtype=float), self.w[0], self.w[-1])
        i = np.clip(np.searchsorted(self.w, w, side="right") - 1, 0, self.w.size - 2)
        x = w - self.w[i]
        slope = (self.S[i + 1] - self.S[i]) / (self.w[i + 1] - self.w[i])
        return self._cum[i] + self.S[i] * x + 0.5 * slope * x * x

    def m0(self, omega_max: float = math.inf) -> float:
        return float(self.cumulative(np.float64(min(omega_max, self.w[-1]))))

    def partition(self, levels):
        e = np.asarray(levels, dtype=float)
        i = np.clip(np.searchsorted(self._cum, e, side="right") - 1, 0, self.w.size - 2)
        rest = e - self._cum[i]
        a = 0.5 * (self.S[i + 1] - self.S[i]) / (self.w[i + 1] - self.w[i])
        b = self.S[i]
        # a x^2 + b x = rest on the piece, the root in [0, width]; x = rest / b where a = 0
        with np.errstate(divide="ignore", invalid="ignore"):
            root = np.where(np.abs(a) > 1e-300, (-b + np.sqrt(np.maximum(b * b + 4 * a * rest, 0.0))) / (2 * a),
                            rest / np.where(b > 0, b, np.inf))
        return self.w[i] + np.where(np.isfinite(root), root, 0.0)

    @property
    def peak_frequency(self) -> float:
        return float(self.w[int(np.argmax(self.S))])

    def __repr__(self):
        return f"TabulatedSpectrum({self.w.size} points, Hs={self.Hs:.4g})"


def parse_pairs(name: str, text: str, what: str) -> tuple[np.ndarray, np.ndarray]:
    """``"a:b a:b ..."`` (spaces or commas between pairs) as two arrays; a ParameterError naming
    ``name`` otherwise. ``what`` says what the pairs are, for the message."""
    pairs = [p for p in str(text).replace(",", " ").split() if p]
    shown = text if len(str(text)) < 60 else str(text)[:57] + "..."
    try:
        values = [tuple(float(x) for x in p.split(":")) for p in pairs]
    except ValueError:
        raise ParameterError(name, shown, f"pairs {what} separated by spaces") from None
    bad = next((p for p, v in zip(pairs, values) if len(v) != 2 or not all(math.isfinite(x) for x in v)), None)
    if bad is not None:
        raise ParameterError(name, shown, f"pairs {what} of two finite numbers separated by spaces",
                             problem=f"holds {bad!r}")
    a, b = zip(*values) if values else ((), ())
    return np.asarray(a, dtype=float), np.asarray(b, dtype=float)
