#!/usr/bin/env python3
"""Generate the project's notebooks (without outputs) from this script, so
they are reproducible and reviewable as code.

    python scripts/make_notebooks.py            # writes notebooks/*.ipynb
    python scripts/make_notebooks.py --check    # exit 1 if a stored notebook differs

The notebooks read the environment variable DROPSPH_NOTEBOOK_SMOKE: when it
is "1" (the test suite) they run at a tiny resolution.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List, Tuple

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NOTEBOOKS = os.path.join(ROOT, "notebooks")

Cell = Tuple[str, str]  # ("md" | "code", source)


def spread_factor_vs_weber() -> List[Cell]:
    return [
        ("md", """\
# Spread factor against the Weber number

A drop of water (D = 4.2 mm) hits a flat wall (docs/theory.md §10). For a
few Weber numbers this notebook runs `dropsph.impact.run_impact` and compares

* the spreading history D\\*(t\\*) with the kinematic law of Rioboo et al. (2002),
  D\\* = 2.8 t\\*^1/2, expected at early times (t\\* ≲ 0.1–0.3);
* the maximum spread factor β_max with the 3D correlations of Clanet et al. (2004),
  0.9 We^1/4, Laan et al. (2014) and Pasandideh-Fard et al. (1996).

The paper's case is **2D planar** (a cylinder of infinite span): the early-time
geometric law is the same in 2D and 3D, but the 3D β_max correlations are only
an order-of-magnitude guide for 2D runs (set `DIM = 3` for a 3D sweep; it is
much more expensive).

D\\* = D_c/D with D_c the contiguous contact length in the band 1.5 dx above the
wall (detached droplets excluded), t\\* = (t − t_imp) U/D from the moment of
contact."""),
        ("code", """\
import os

from dropsph.impact import DEFAULT_RESOLUTION

# The test suite sets DROPSPH_NOTEBOOK_SMOKE=1 to run this notebook at a tiny
# resolution; everything below follows from these variables.
SMOKE = os.environ.get("DROPSPH_NOTEBOOK_SMOKE") == "1"
RESOLUTION = 12 if SMOKE else DEFAULT_RESOLUTION   # D/dx (docs/theory.md §10.2 recommends 80)
DIM = 2
T_END = 0.4 if SMOKE else 5.0                      # t* at the end of each run
WEBER = [100.0, 483.0, 1000.0] if SMOKE else [100.0, 250.0, 483.0, 760.0, 1000.0]
print(f"{DIM}D, D/dx = {RESOLUTION}, t* <= {T_END}, We = {WEBER}")"""),
        ("code", """\
import numpy as np
import matplotlib.pyplot as plt

from dropsph import analysis
from dropsph.impact import run_impact

results, failed = {}, {}
for we in WEBER:
    try:
        results[we] = run_impact(we, dim=DIM, resolution=RESOLUTION, t_end_star=T_END, progress=not SMOKE)
    except RuntimeError as exc:  # a stability guard or divergence: report it, keep the sweep going
        failed[we] = f"{type(exc).__name__}: {exc}"
        print(f"We {we:g} failed: {failed[we]}")
print(f"runs: {len(results)} ok, {len(failed)} failed")"""),
        ("md", """\
## Spreading history

Left: linear axes. Right: log-log axes, where a power law is a straight line;
the grey band is the comparison window t\\* ∈ [0.05, 0.3]."""),
        ("code", """\
fig, (ax, axl) = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
t = np.linspace(0, T_END, 300)
tl = np.geomspace(0.01, T_END, 100)
for we, r in results.items():
    ax.plot(r.t_star, r.d_star, label=f"We = {we:g}")
    axl.loglog(r.t_star[1:], r.d_star[1:], label=f"We = {we:g}")
for a, tt in ((ax, t), (axl, tl)):
    a.plot(tt, analysis.rioboo(tt), "k--", label="Rioboo: 2.8 t*^1/2")
    a.plot(tt, 2 * np.sqrt(tt), "k:", label="geometric: 2 t*^1/2")
    a.set_xlabel("t*")
    a.grid(alpha=0.3, which="both")
axl.axvspan(*analysis.RIOBOO_WINDOW, color="0.9", zorder=0)
ax.set_ylabel("D*")
ax.legend(fontsize=8)
plt.show()"""),
        ("md", """\
## Early-time power law and maximum spread

A least-squares fit D\\* = a t\\*^n on the comparison window gives the
prefactor and exponent (Rioboo: a = 2.8, n = 0.5). β_max is the largest D\\*
of the run; it is reached only if the run is long enough (t\\* ≈ 2–5)."""),
        ("code", """\
def power_fit(t, d, window=analysis.RIOBOO_WINDOW):
    sel = (t >= window[0]) & (t <= window[1]) & (d > 0)
    if sel.sum() < 3:
        return float("nan"), float("nan")
    n, log_a = np.polyfit(np.log(t[sel]), np.log(d[sel]), 1)
    return float(np.exp(log_a)), float(n)

rows = []
for we, r in results.items():
    a, n = power_fit(r.t_star, r.d_star)
    dev = analysis.rioboo_deviation(r.t_star, r.d_star)
    corr = analysis.beta_max_correlations(we)
    rows.append((we, a, n, 100 * dev["max_abs"], r.beta_max(), corr["clanet"], corr["laan"],
                 corr["pasandideh_fard"], r.n_particles, r.steps, r.run_time))
head = ("We", "a", "n", "max|dev| %", "beta_max", "Clanet", "Laan", "P-F", "particles", "steps", "wall s")
print("  ".join(f"{h:>10}" for h in head))
for row in rows:
    print("  ".join(f"{v:>10.3g}" if isinstance(v, float) else f"{v:>10}" for v in row))"""),
        ("code", """\
we_ok = sorted(results)
fig, ax = plt.subplots(figsize=(6, 4.2), layout="constrained")
w = np.geomspace(min(WEBER) * 0.8, max(WEBER) * 1.25, 100)
corr = [analysis.beta_max_correlations(x) for x in w]
for key, label, ls in (("clanet", "Clanet 2004 (3D)", "--"), ("laan", "Laan et al. 2014 (3D)", "-."),
                       ("pasandideh_fard", "Pasandideh-Fard 1996 (3D)", ":")):
    ax.plot(w, [c[key] for c in corr], "k", ls=ls, label=label)
ax.plot(we_ok, [results[we].beta_max() for we in we_ok], "o-", color="tab:red",
        label=f"SPH {DIM}D, D/dx = {RESOLUTION}, max over t* <= {T_END:g}")
ax.set_xscale("log")
ax.set_xlabel("We")
ax.set_ylabel("beta_max")
ax.grid(alpha=0.3, which="both")
ax.legend(fontsize=8)
plt.show()"""),
        ("md", """\
## Reading the results

* At a given t\\*, D\\* grows with We (the lamella is thinner and faster).
* The early-time law is kinematic: it holds for any We ≳ 100 until the lamella
  feels viscosity and surface tension.
* In 2D the correlations for β_max do not apply quantitatively: a planar
  lamella carries the displaced fluid along one direction only.
* At coarse resolution the contact band (1.5 dx) adds an offset
  ≈ 2 (band/D)^1/2 at the very first instants, and the lamella tip is
  resolved by few particles; compare resolutions before trusting β_max."""),
    ]


def impact_regimes() -> List[Cell]:
    return [
        ("md", """\
# Impact regimes: deposition, recoil, rebound and splash

A drop hits a flat wall; depending on the Weber number We = rho U^2 D / sigma,
the liquid (its Ohnesorge number Oh = mu / sqrt(sigma rho D)) and the wall's
contact angle it spreads and stays (deposition), spreads and pulls back
(recoil), leaves the wall (rebound) or sheds droplets from its rim (splash).
`dropsph.impact_map` runs a grid of impacts with the continuum surface force
and measures, per case, beta_max, the recoil ratio D*(t* = 10)/beta_max, the
contact time of a rebound, the splash fragments and the energy budget at
beta_max (docs/theory.md §11.9; the detectors are in `dropsph.regimes`).

The references are 3D: Laan et al. (2014) and Clanet et al. (2004) for
beta_max, Richard, Clanet & Quéré (2002) for the contact time on a
superhydrophobic wall, Mundo et al. (1995) K = We^1/2 Re^1/4 ≈ 57.7 for the
splash onset on a dry smooth wall. Ambient air, which sets the real splash
threshold, is not modelled."""),
        ("code", '''\
import os
import pathlib

# The test suite sets DROPSPH_NOTEBOOK_SMOKE=1 to run a tiny map.
SMOKE = os.environ.get("DROPSPH_NOTEBOOK_SMOKE") == "1"
WEBER = (10, 100) if SMOKE else (10, 30, 100)
LIQUIDS = ("water",)
ANGLES = (160.0,) if SMOKE else (90.0, 160.0)
RESOLUTION = 12 if SMOKE else 20       # D/dx
T_END = 1.0 if SMOKE else 12.0         # t*
# the full 2D map, stored with the repository (scripts/impact_map_study.py)
FULL = pathlib.Path(os.environ.get("DROPSPH_DOCS", "../docs")) / "impact_map" / "impact_map_2d.csv"'''),
        ("md", """\
## A small map, run here

Two workers run the cases side by side; at D/dx = 20 a 2D case to t* = 12
takes about 20 s."""),
        ("code", """\
from dropsph import impact_map

small = impact_map.impact_map(we=WEBER, liquids=LIQUIDS, contact_angles=ANGLES, resolutions=(RESOLUTION,),
                              t_end_star=T_END, sample_dt_star=0.25 if SMOKE else 0.1, max_workers=2,
                              progress=not SMOKE)
print(f"D/dx = {RESOLUTION}, cases: {(small.error == '').sum()} ok, {(small.error != '').sum()} failed")
small[["we", "liquid", "contact_angle_deg", "oh", "beta_max", "recoil_ratio", "contact_time_star",
       "splash_fragments", "regime", "run_time_s"]].round(3)"""),
        ("md", """\
## The full map

Four liquids (Oh from 0.0018 to 0.10), three walls and four Weber numbers,
loaded from the stored table; without it, the small map stands in."""),
        ("code", """\
import pandas as pd
from dropsph import plotting

full = pd.read_csv(FULL, keep_default_na=False, na_values=[""]) if FULL.exists() else small
full["error"] = full["error"].fillna("")
print(f"full map: {len(full)} cases from {FULL if FULL.exists() else 'the small map'}")
plotting.plot_impact_map(full)"""),
        ("code", """\
refs = impact_map.correlations(full[full.error == ""])
refs[["we", "liquid", "contact_angle_deg", "beta_max", "beta_laan", "beta_clanet", "contact_time_star",
      "contact_time_richard_star", "mundo_k", "regime"]].round(2)"""),
        ("md", """\
## Reading the map

* The correlations are for 3D drops; a planar (2D) drop spreads along one
  direction only, so its beta_max and contact time differ from them by a
  geometric factor, not by a tolerance (docs/validation.md compares 2D and 3D).
* At D/dx = 20 a lamella thinner than about two spacings breaks up: the
  splash fragments of the high-We cases are partly a resolution effect;
  compare resolutions before reading a splash threshold off the map.
* Fragments of fewer than three particles are not counted as splash."""),
    ]


NOTEBOOK_SPECS = {"spread_factor_vs_weber.ipynb": spread_factor_vs_weber, "impact_regimes.ipynb": impact_regimes}


def build(cells: List[Cell]) -> nbformat.NotebookNode:
    nb = new_notebook()
    nb.metadata["kernelspec"] = {"display_name": "Python 3", "language": "python", "name": "python3"}
    nb.metadata["language_info"] = {"name": "python"}
    for i, (kind, src) in enumerate(cells):
        cell = new_markdown_cell(src) if kind == "md" else new_code_cell(src)
        cell["id"] = f"cell-{i:02d}"  # stable ids: the file is reproducible
        nb.cells.append(cell)
    nbformat.validate(nb)
    return nb


def main(argv: List[str] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="only compare with the stored notebooks")
    parser.add_argument("--out", default=NOTEBOOKS, help="output folder (default notebooks/)")
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    status = 0
    for name, spec in NOTEBOOK_SPECS.items():
        text = nbformat.writes(build(spec())) + "\n"
        path = os.path.join(args.out, name)
        if args.check:
            old = open(path).read() if os.path.exists(path) else None
            if old != text:
                print(f"{path}: differs from scripts/make_notebooks.py (run it to regenerate)")
                status = 1
        else:
            with open(path, "w") as f:
                f.write(text)
            print(f"wrote {path}")
    return status


if __name__ == "__main__":
    sys.exit(main())
