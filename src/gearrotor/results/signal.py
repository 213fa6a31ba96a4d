"""Signal processing of sampled results: sinusoid fits and amplitude spectra."""

from __future__ import annotations

import numpy as np


def sine_amplitude(t: np.ndarray, x: np.ndarray, frequency: float) -> float:
    """Amplitude of the sinusoid at ``frequency`` (Hz) fitted to x(t) by least squares.

    The fit includes a constant, so the mean does not leak into the amplitude. Over a window
    holding a whole number of periods this equals the Fourier amplitude at that frequency.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    w = 2.0 * np.pi * frequency * (t - t[0])
    A = np.column_stack([np.ones_like(t), np.cos(w), np.sin(w)])
    coef, *_ = np.linalg.lstsq(A, x, rcond=None)
    return float(np.hypot(coef[1], coef[2]))


def amplitude_spectrum(t: np.ndarray, x: np.ndarray, window: str = "boxcar") -> tuple[np.ndarray, np.ndarray]:
    """Single-sided amplitude spectrum of x(t) - mean: (frequency (Hz), amplitude (unit of x)).

    ``window="hann"`` applies a Hann window with amplitude correction; the default boxcar is
    exact for a window of whole periods.
    """
    x = np.asarray(x, dtype=float) - np.mean(x)
    n = len(x)
    dt = float(t[1] - t[0])
    w = np.hanning(n) if window == "hann" else np.ones(n)
    X = np.fft.rfft(x * w)
    amp = 2.0 * np.abs(X) / np.sum(w)
    amp[0] /= 2.0
    return np.fft.rfftfreq(n, dt), amp
