"""Signal analysis of a simulation :class:`~gearrotor.results.Result`.

Each function takes a result (and the signal to analyse: ``variable``, with ``mesh`` or
``node``; see :func:`~gearrotor.analysis.sampling.series`) and returns an object with
``.plot()``, ``.to_dataframe()``, ``.save()`` (netCDF) and ``.to_csv()``:

The spectra live in :mod:`.spectra`, the trajectories (orbit, phase portrait, Poincaré
section) in :mod:`.trajectories`, the indicators here; every name is importable from here.

- :func:`amplitude_spectrum` -- single-sided amplitude against frequency;
- :func:`order_spectrum` -- amplitude against shaft order, the signal resampled uniformly in
  the *actual* angle of a shaft (nominal angle, speed ramp included, plus theta);
- :func:`spectrogram` -- amplitude against time and frequency (run-ups), order lines drawn;
- :func:`orbit` -- the path (x, y) of a node;
- :func:`phase_portrait` -- a signal against its rate;
- :func:`poincare_section` -- the state when gear a's actual angle crosses multiples of
  2 pi / z_a (once per mesh period) or 2 pi (once per revolution);
- :func:`vibration_indicators` (and :func:`indicators` on plain arrays) -- RMS, peak-to-peak,
  crest factor, kurtosis, sideband energy ratio, separated fraction.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .base import AnalysisResult
from .sampling import frequencies, series, sine_amplitudes, time_dataset
from .spectra import (OrderSpectrumResult, SpectrogramResult, SpectrumResult, amplitude_spectrum, order_spectrum,
                      spectrogram)
from .trajectories import OrbitResult, PhasePortraitResult, PoincareResult, orbit, phase_portrait, poincare_section

if TYPE_CHECKING:  # pragma: no cover
    import pandas as pd

    from ..results.result import Result


#: The vibration indicators, their units and meanings.
INDICATORS: dict[str, tuple[str, str]] = {
    "mean": ("signal", "mean"),
    "rms": ("signal", "RMS of the signal minus its mean"),
    "peak_to_peak": ("signal", "peak-to-peak"),
    "peak": ("signal", "largest |signal - mean|"),
    "crest_factor": ("1", "peak / RMS (sqrt 2 for a sine)"),
    "kurtosis": ("1", "fourth central moment / variance^2 (1.5 for a sine, 3 for Gaussian noise)"),
    "amplitude_fm": ("signal", "amplitude at the mesh frequency"),
    "sideband_energy_ratio": ("1", "sum of the amplitudes of the first n sidebands f_m +- k f_shaft over A(f_m)"),
}


def indicators(t: np.ndarray, x: np.ndarray, f_m: float | None = None, f_shaft: float | None = None,
               n_sidebands: int = 6) -> dict[str, float]:  # fmt: skip
    """Vibration indicators of a sampled signal (see :data:`INDICATORS`).

    Parameters
    ----------
    t, x : ndarray
        Sample times (s) and values.
    f_m : float, optional
        Mesh frequency (Hz); gives ``amplitude_fm``.
    f_shaft : float, optional
        Sideband spacing (Hz), a shaft frequency; with ``f_m`` gives the sideband energy ratio
        SER = sum_{k=1..n} (A(f_m - k f_shaft) + A(f_m + k f_shaft)) / A(f_m), all amplitudes
        fitted together by least squares with the harmonics 2 f_m .. 10 f_m (sidebands at or
        below 0 Hz are left out). Over whole revolutions of the shaft the fit is the Fourier
        amplitude; over other windows the joint fit keeps neighbouring lines from leaking.
    n_sidebands : int
        Sidebands on each side.
    """
    x = np.asarray(x, dtype=float)
    r = x - np.mean(x)
    rms = float(np.sqrt(np.mean(r * r)))
    peak = float(np.max(np.abs(r)))
    out = {"mean": float(np.mean(x)), "rms": rms, "peak_to_peak": float(np.ptp(x)), "peak": peak,
           "crest_factor": peak / rms if rms > 0 else math.nan,
           "kurtosis": float(np.mean(r**4) / rms**4) if rms > 0 else math.nan,
           "amplitude_fm": math.nan, "sideband_energy_ratio": math.nan}  # fmt: skip
    if f_m is not None and f_m > 0:
        side = []
        if f_shaft is not None and f_shaft > 0:
            side = [f for k in range(1, n_sidebands + 1) for f in (f_m - k * f_shaft, f_m + k * f_shaft) if f > 0]
        # the harmonics 2 f_m .. 10 f_m below Nyquist are fitted too (and not reported), so that a
        # window of no whole shaft revolutions does not leak them into the sidebands
        nyquist = 0.5 / float(t[1] - t[0])
        harmonics = [h * f_m for h in range(2, 11) if h * f_m < nyquist]
        amp = sine_amplitudes(t, x, [f_m, *side, *harmonics])
        out["amplitude_fm"] = float(amp[0])
        if side:
            out["sideband_energy_ratio"] = float(np.sum(amp[1 : 1 + len(side)]) / amp[0]) if amp[0] > 0 else math.nan
    return out


class IndicatorResult(AnalysisResult):
    """Vibration indicators of one signal (scalars, see :data:`INDICATORS`) and the signal
    itself (``signal`` (time)) for the plot."""

    kind = "indicators"
    plotter = "indicators"

    def to_dataframe(self) -> "pd.DataFrame":
        """One row: ``variable`` and every indicator (SI)."""
        import pandas as pd

        row = {"variable": self.ds.attrs.get("label", "")}
        row.update({k: float(self.ds[k]) for k in self.names})
        return pd.DataFrame([row])

    @property
    def names(self) -> list[str]:
        """Names of the indicators held."""
        return [k for k in self.ds.data_vars if k != "signal"]

    def as_dict(self) -> dict[str, float]:
        """The indicators as a dict (SI)."""
        return {k: float(self.ds[k]) for k in self.names}


def vibration_indicators(result: "Result", variable: str = "dte", *, mesh: int = 0, node: int | None = None,
                         n_sidebands: int = 6) -> IndicatorResult:  # fmt: skip
    """Vibration indicators of a signal of ``result``.

    Parameters
    ----------
    result, variable, mesh, node
        A simulation result and the signal in it (see :func:`~gearrotor.analysis.sampling.series`).
    n_sidebands : int
        Sidebands on each side of f_m in the sideband energy ratios.

    Returns
    -------
    IndicatorResult
        RMS, peak-to-peak, peak, crest factor, kurtosis, the amplitude at f_m, the sideband
        energy ratios with the spacing of gear a's shaft (``sideband_energy_ratio``) and of gear
        b's (``sideband_energy_ratio_b``), all with the actual mean speeds; and the fraction
        of time the teeth of mesh ``mesh`` are separated (``separated_fraction``).
    """
    t, x, unit, label = series(result, variable, mesh, node)
    f = frequencies(result, mesh)
    ind = indicators(t, x, f["f_m"], f["f_a"], n_sidebands)
    ind["sideband_energy_ratio_b"] = indicators(t, x, f["f_m"], f["f_b"], n_sidebands)["sideband_energy_ratio"]
    ind["separated_fraction"] = float(np.mean(result.ds["contact"].isel(mesh=mesh).values == 0))
    units = {k: (unit if INDICATORS.get(k, ("1",))[0] == "signal" else "1") for k in ind}
    data = {k: ((), v, {"units": units[k], "long_name": INDICATORS.get(k, ("", k))[1]}) for k, v in ind.items()}
    data["sideband_energy_ratio_b"][2]["long_name"] = "sideband energy ratio with the spacing of gear b's shaft"
    data["separated_fraction"][2]["long_name"] = "fraction of samples with the teeth separated"
    data["signal"] = (("time",), x, {"units": unit, "long_name": label})
    return IndicatorResult(time_dataset(result, data, t, variable=variable, label=label, n_sidebands=n_sidebands, **f))


__all__ = [
    "SpectrumResult", "OrderSpectrumResult", "SpectrogramResult", "OrbitResult", "PhasePortraitResult",
    "PoincareResult", "IndicatorResult", "amplitude_spectrum", "order_spectrum", "spectrogram", "orbit",
    "phase_portrait", "poincare_section", "indicators", "vibration_indicators", "INDICATORS",
]  # fmt: skip
