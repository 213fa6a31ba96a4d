"""Bifurcations along a branch of periodic orbits (docs/analyses.md, "Continuation").

Between two consecutive points of :func:`~gearrotor.studies.continue_orbits`:

- fold (saddle-node, turning point): the parameter's tangent changes sign; located at the
  vertex of the parabola p(s) through the three points around it;
- period doubling: the number of real multipliers below -1 changes;
- Neimark-Sacker: the number of complex multipliers outside the unit circle changes;
- both located by linear interpolation in s of the modulus minus 1 of the crossing multiplier.

The points are the continuation's records (dicts: ``p``, ``s``, ``mu``, ``checked``,
``tau_p``, ``metrics``).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

#: Bifurcation labels.
LABELS = ("fold", "period_doubling", "neimark_sacker")


def _counts(mu: np.ndarray, tol: float) -> tuple[int, int]:
    """(real multipliers below -1, complex multipliers outside the unit circle)."""
    out = np.abs(mu) > 1.0 + tol
    real = np.abs(mu.imag) <= 1e-6 * np.maximum(np.abs(mu), 1e-300)
    return int(np.sum(out & real & (mu.real < 0))), int(np.sum(out & ~real))


def detect(records: list[dict], tol: float, metrics: Sequence[str]) -> list[dict]:
    """Folds, period doublings and Neimark-Sacker points between consecutive records."""
    out = []
    tp = [r.get("tau_p", math.nan) for r in records]
    last = 0 if records and records[0].get("checked", True) else None  # the last record with multipliers
    for k in range(1, len(records)):
        if math.isfinite(tp[k - 1]) and math.isfinite(tp[k]) and tp[k - 1] * tp[k] < 0:
            out.append(_fold(records, k, metrics))
        if not records[k].get("checked", True):
            continue
        if last is None:
            last = k
            continue
        a, b = records[last], records[k]
        last = k
        (pa, na), (pb, nb) = _counts(a["mu"], tol), _counts(b["mu"], tol)
        for label, ca, cb, real in (("period_doubling", pa, pb, True), ("neimark_sacker", na, nb, False)):
            if ca != cb:
                f = _crossing(a["mu"], b["mu"], real)
                out.append(_interp(label, a, b, f, metrics))
    return sorted(out, key=lambda d: d["arclength"])


def _fold(records: list[dict], k: int, metrics) -> dict:
    """The turning point between records k-1 and k: vertex of the parabola p(s) through three points."""
    i = min(max(k - 1, 1), len(records) - 2)
    idx = [i - 1, i, i + 1]
    s = np.array([records[j]["s"] for j in idx])
    p = np.array([records[j]["p"] for j in idx])
    c = np.polyfit(s - s[1], p, 2)
    if c[0] != 0:
        sv = -c[1] / (2 * c[0]) + s[1]
    else:
        sv = 0.5 * (records[k - 1]["s"] + records[k]["s"])
    sv = float(np.clip(sv, s[0], s[2]))
    d = {"label": "fold", "arclength": sv, "parameter": float(np.polyval(c, sv - s[1]))}
    for m in metrics:
        y = np.array([records[j]["metrics"][m] for j in idx])
        d[m] = float(np.polyval(np.polyfit(s - s[1], y, 2), sv - s[1]))
    return d


def _crossing(mua: np.ndarray, mub: np.ndarray, real: bool) -> float:
    """Fraction in [0, 1] of the step at which the crossing multiplier reaches the unit circle."""
    def pick(mu):
        sel = (np.abs(mu.imag) <= 1e-6 * np.abs(mu)) & (mu.real < 0) if real else np.abs(mu.imag) > 1e-6 * np.abs(mu)
        m = np.abs(mu[sel])
        return m[np.argmin(np.abs(m - 1.0))] - 1.0 if m.size else math.nan

    fa, fb = pick(mua), pick(mub)
    if not (math.isfinite(fa) and math.isfinite(fb)) or fa == fb:
        return 0.5
    return float(np.clip(fa / (fa - fb), 0.0, 1.0))


def _interp(label: str, a: dict, b: dict, f: float, metrics) -> dict:
    d = {"label": label, "arclength": a["s"] + f * (b["s"] - a["s"]), "parameter": a["p"] + f * (b["p"] - a["p"])}
    for m in metrics:
        d[m] = a["metrics"][m] + f * (b["metrics"][m] - a["metrics"][m])
    return d


__all__ = ["LABELS", "detect"]
