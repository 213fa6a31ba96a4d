"""
Periodic orbits by continuation, from both ends
===============================================

The paper's gear pair (docs/model.md §11) at a reduced input torque of 40 N m, with a 3 µm
first harmonic of static transmission error, around the primary mesh resonance where the
teeth separate. A time-domain sweep shows only the stable responses it happens to settle on;
:func:`gearrotor.studies.continue_orbits` follows the periodic orbit itself in the speed,
stable or not, through folds, with its Floquet multipliers at every point (Newton-Krylov
shooting over one mesh period, docs/analyses.md).

From 18 500 rpm the branch stays in contact, folds at about 19 360 rpm and comes back on an
unstable branch that leaves the range below its start: the orbits above the fold lie on
another branch. :func:`gearrotor.studies.continue_from_both_ends` therefore also continues
from 22 500 rpm down, and finds the branch on which the teeth separate, with its
Neimark-Sacker points (a pair of multipliers leaves the unit circle: quasi-periodic motion
between them).
"""

import math
import os
from dataclasses import replace

import matplotlib.pyplot as plt

import gearrotor as gr
from gearrotor import studies as st
from gearrotor.analysis import ShootingOptions

QUICK = os.environ.get("GEARROTOR_EXAMPLES_QUICK") == "1"

TORQUE = 40.0       # input torque (N m)
STATIC_TE = 3e-6    # first harmonic of the static transmission error (m)
BASE = gr.presets.paper()


def system_at(speed):
    """The paper preset at input speed ``speed`` (rad/s), TORQUE and STATIC_TE."""
    mesh = replace(BASE.meshes[0], static_te=((STATIC_TE, 0.0),))
    return replace(BASE, meshes=(mesh,), drive=replace(BASE.drive, input_speed=speed, input_torque=TORQUE))


# %%
# Continue in the input speed from both ends of the range. The parameter step is at most
# ``dp_max`` of the range (200 rpm here); the step is refused and halved where the tangent
# turns by more than ``max_turn``. Newton-Krylov shooting (``jacobian = "krylov"``) and
# eight Floquet multipliers at every point.
lo, hi = (19000.0, 19400.0) if QUICK else (18500.0, 22500.0)
shooting = ShootingOptions(jacobian="krylov", settle_periods=100, krylov_tol=1e-3, krylov_multipliers=8,
                           min_samples=64)
options = st.ContinuationOptions(dp_max=0.5 if QUICK else 0.05, ds=0.02, shooting=shooting)
branches = st.continue_from_both_ends(system_at, gr.rpm(lo), gr.rpm(hi), parameter="input_speed",
                                      options=options)
for branch, start in zip(branches, (lo, hi)):
    rpm = branch.parameter * 30 / math.pi
    print(f"from {start:.0f} rpm: {branch.ds.sizes['point']} points, {int(branch.stable.sum())} stable, "
          f"{rpm.min():.0f}-{rpm.max():.0f} rpm; {branch.ds.attrs['end_reason']}")
    for b in branch.bifurcations():
        print(f"  {b['label']} at {b['parameter'] * 30 / math.pi:.0f} rpm, DTE RMS {b['dte_rms'] * 1e6:.2f} um")

# %%
# The DTE RMS of both branches against speed: stable solid, unstable dashed, folds (o) and
# Neimark-Sacker points (^) marked.
fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
for i, branch in enumerate(branches):
    branch.plot(metric="dte_rms", ax=ax, scale=1e6, xscale=30 / math.pi, color=f"C{i}",
                label=("from the start", "from the end")[i], xlabel="input speed (rpm)", ylabel="DTE RMS (µm)")
ax.set_title(f"paper pair at {TORQUE:g} N m: periodic orbits by continuation")
plt.show()
