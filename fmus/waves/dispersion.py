"""Linear dispersion relation omega^2 = g k tanh(k d), solved for k to rounding."""
from __future__ import annotations

import numpy as np

from fmus.common.checks import check_range
from fmus.waves.spectra import GRAVITY

__all__ = ["wave_number"]


def wave_number(omega, depth: float, g: float = GRAVITY):
    """Wave number k [rad/m] of waves of angular frequency ``omega`` [rad/s] in water of ``depth`` [m].

    Newton's method on f(k) = g k tanh(k d) - omega^2, started from Eckart's
    approximation k0 = (omega^2/g) / sqrt(tanh(omega^2 d / g)) (within 5 %
    everywhere), converges quadratically; it stops when the step is below
    rounding. Valid from the shallow (k = omega / sqrt(g d)) to the deep
    (k = omega^2 / g) limit.
    """
    d = check_range("depth", depth, 0.0, lo_open=True, unit="m")
    w = np.asarray(omega, dtype=float)
    if np.any(w < 0) or not np.all(np.isfinite(w)):
        raise ValueError("omega must be finite and >= 0 rad/s")
    k0 = w**2 / g
    k = np.where(w > 0, k0 / np.sqrt(np.tanh(np.maximum(k0 * d, 1e-300))), 0.0)
    for _ in range(50):
        kd = k * d
        t = np.tanh(kd)
        # sech^2 written through tanh keeps it finite for large kd
        f = g * k * t - w**2
        df = g * t + g * kd * (1.0 - t * t)
        step = np.where(w > 0, f / np.where(df > 0, df, 1.0), 0.0)
        k = k - step
        if np.all(np.abs(step) <= 2e-16 * np.maximum(k, 1e-300)):
            break
    return k
