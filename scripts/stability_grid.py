"""Stability of the documented configurations: which ones pair or clump.

Runs each configuration with both kernels on two cases and records whether
it reaches the end without a stability error:

* the small dam break: a column a x 2a = 0.1 x 0.2 m in a tank 0.5 m long,
  ``scenes.dam_break(column_width=0.1, column_height=0.2, tank_length=0.5,
  dx=a/N)``, N = 20, 30, 40, to T = t sqrt(2g/a) = 3.4;
* the paper's 2D impact, ``scenes.drop_impact(dim=2, we=483, resolution=N)``,
  D/dx = 20, 30, 40, to t* = (t - t_imp) U / D = 3.

Configurations (``CONFIGS``): the builder's own defaults, each correction
toggled alone relative to them (dam break: switched on, as the builder
leaves them off; impact: switched off, as the builder has them on), and
the three presets of :meth:`dropsph.Physics.preset` with the case's own
physical parameters (dam break: the builder's c0 and, as its docstring asks
of a preset, ``shifting=2``; impact: sigma, mu, contact angle, c0, no-slip
wall, far-field radius and the wall pressure floor of the builder).
Kernels: cubic spline and Wendland C2, both at the two builders' default
h = 1.3 dx (``kernel="wendland"`` alone; the IIF strength is calibrated
there, not at the 1.6 dx of the static drop builders).

Usage::

    python scripts/stability_grid.py --quick --out grid_quick
    python scripts/stability_grid.py --resolutions 30 40 --out grid_full

Writes ``<out>/stability_grid.csv`` and ``<out>/stability_grid.md``
(rows are appended to the CSV as cells finish, so a partial run keeps what
ran).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import platform
import sys
import time
import warnings
from typing import Any, Dict, List, Optional, Tuple

import dropsph
from dropsph import DivergenceError, Physics, Simulation, StabilityError, StabilityWarning, scenes

#: Kernels and their smoothing ratio h/dx (the dam-break and impact
#: builders' default for both).
KERNELS: Dict[str, float] = {"cubic": 1.3, "wendland": 1.3}

#: Dam break: column a x 2a in a tank 5a long, a = 0.1 m.
DAM_A = 0.1
DAM_T_END = 3.4  # T = t sqrt(2 g / a)

#: Impact: the paper's 2D case.
IMPACT_WE = 483.0
IMPACT_T_END = 3.0  # t* = (t - t_imp) U / D

RESOLUTIONS = (20, 30, 40)

#: Configuration name -> (dam-break kind, impact kind, options).
#: kind "builder": the options are overrides of the builder's defaults;
#: kind "preset": ``physics=Physics.preset(name)`` plus the case's parameters.
CONFIGS: Dict[str, Tuple[str, Dict[str, Any], Dict[str, Any]]] = {
    "builder": ("builder", {}, {}),
    "shepard": ("builder", {"shepard_every": 20}, {"shepard_every": 0}),
    "gradient_correction": ("builder", {"gradient_correction": True}, {"gradient_correction": False}),
    "xsph": ("builder", {"xsph": 0.3}, {"xsph": 0.0}),
    "preset:default": ("preset", {}, {}),
    "preset:paper": ("preset", {}, {}),
    "preset:classic": ("preset", {}, {}),
}

CASES = ("dam_break", "impact")

FIELDS = ["config", "kernel", "case", "resolution", "options", "t_end", "reached", "steps", "wall_s",
          "outcome", "min_pair_dx", "warnings", "pair_warnings", "compression_warnings", "first_warning",
          "n_fluid"]


def describe(config: str, case: str) -> str:
    """What the cell runs, in words (the options relative to the builder)."""
    kind, dam, imp = CONFIGS[config]
    if kind == "preset":
        name = config.split(":", 1)[1]
        extra = "c0 of the builder, shifting=2" if case == "dam_break" else (
            "sigma, mu, contact angle, c0, no-slip wall, far field and wall floor of the builder")
        return f"Physics.preset('{name}') + {extra}"
    opts = dam if case == "dam_break" else imp
    return "builder defaults" + "".join(f", {k}={v}" for k, v in opts.items())


def build(config: str, kernel: str, case: str, n: int) -> Tuple[Any, float, float]:
    """The scene, its end time (s) and its time scale (s)."""
    kind, dam, imp = CONFIGS[config]
    ratio = KERNELS[kernel]
    if case == "dam_break":
        common = dict(column_width=DAM_A, column_height=2 * DAM_A, tank_length=0.5, dx=DAM_A / n,
                      kernel=kernel, smoothing_ratio=ratio)
        if kind == "preset":
            base = scenes.dam_break(**{**common, "dx": DAM_A / 8})  # the builder's c0
            phys = Physics.preset(config.split(":", 1)[1], sound_speed=base.physics.sound_speed, shifting=2.0)
            scene = scenes.dam_break(physics=phys, **common)
        else:
            scene = scenes.dam_break(**common, **dam)
        ts = scene.meta["time_scale"]
        return scene, DAM_T_END * ts, ts
    common = dict(dim=2, we=IMPACT_WE, resolution=n, kernel=kernel, smoothing_ratio=ratio)
    if kind == "preset":
        base = scenes.drop_impact(dim=2, we=IMPACT_WE, resolution=8, relax=False).physics
        case_opts = {k: getattr(base, k) for k in ("viscosity", "surface_tension", "contact_angle", "sound_speed",
                                                     "wall_slip", "far_field_radius")}
        phys = Physics.preset(config.split(":", 1)[1], **case_opts)
        scene = scenes.drop_impact(physics=phys, **common)
    else:
        scene = scenes.drop_impact(**common, **imp)
    meta = scene.meta
    return scene, meta["impact_time"] + IMPACT_T_END * meta["time_scale"], meta["time_scale"]


def run_cell(config: str, kernel: str, case: str, n: int) -> Dict[str, Any]:
    """Run one cell; never raises for a guard error (it is the outcome)."""
    dropsph.set_num_threads(int(os.environ.get("GRID_THREADS", "2")))
    t0 = time.perf_counter()
    scene, t_end, ts = build(config, kernel, case, n)
    origin = scene.meta.get("impact_time", 0.0) if case == "impact" else 0.0
    sim = Simulation(scene)
    outcome = "ok"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", StabilityWarning)
        try:
            # in 20 pieces, so that the Python warnings (one per hazard per
            # call) count how long a hazard lasted; the core's step sizes
            # do not depend on the pieces
            for k in range(1, 21):
                sim.run(origin + (t_end - origin) * k / 20 if case == "impact" else t_end * k / 20)
        except (StabilityError, DivergenceError) as exc:
            outcome = f"{type(exc).__name__}: {str(exc).splitlines()[0]}"
    stab = [w for w in caught if issubclass(w.category, StabilityWarning)]
    diag = sim.diagnostics()
    wall = time.perf_counter() - t0
    return dict(
        config=config, kernel=kernel, case=case, resolution=n, options=describe(config, case),
        t_end=DAM_T_END if case == "dam_break" else IMPACT_T_END,
        reached=round((sim.time - origin) / ts, 3), steps=sim.steps, wall_s=round(wall, 1), outcome=outcome,
        min_pair_dx=round(float(diag["min_pair_distance_dx"]), 3), warnings=len(stab),
        pair_warnings=diag.get("pair_distance_warnings"), compression_warnings=diag.get("compression_warnings"),
        first_warning=str(stab[0].message).splitlines()[0] if stab else "", n_fluid=sim.n_fluid,
    )


def markdown(rows: List[Dict[str, Any]]) -> str:
    """The rows as a Markdown table."""
    head = ("| config | kernel | case | N | reached | steps | wall s | outcome | closest pair (dx) | warnings |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n")
    lines = []
    for r in rows:
        end = "T" if r["case"] == "dam_break" else "t*"
        out = r["outcome"].replace("|", "/")
        lines.append(f"| {r['config']} | {r['kernel']} | {r['case']} | {r['resolution']} | "
                     f"{end} = {float(r['reached']):.3g} / {float(r['t_end']):g} | {r['steps']} | {r['wall_s']} | "
                     f"{out} | {float(r['min_pair_dx']):.3f} | {r['warnings']} |")
    return head + "\n".join(lines) + "\n"


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="only the smallest resolution (20)")
    ap.add_argument("--out", default="stability_grid", help="output folder")
    ap.add_argument("--resolutions", type=int, nargs="+", default=None, help="N (default 20 30 40)")
    ap.add_argument("--configs", nargs="+", default=None, choices=list(CONFIGS))
    ap.add_argument("--kernels", nargs="+", default=None, choices=list(KERNELS))
    ap.add_argument("--cases", nargs="+", default=None, choices=list(CASES))
    args = ap.parse_args(argv)
    res = [RESOLUTIONS[0]] if args.quick else (args.resolutions or list(RESOLUTIONS))
    os.makedirs(args.out, exist_ok=True)
    csv_path = os.path.join(args.out, "stability_grid.csv")
    done: List[Dict[str, Any]] = []
    if os.path.exists(csv_path):
        with open(csv_path, newline="") as f:
            done = list(csv.DictReader(f))
    have = {(r["config"], r["kernel"], r["case"], int(r["resolution"])) for r in done}
    print(f"# dropsph {dropsph.__version__}, {platform.machine()}, {os.cpu_count()} cpus, "
          f"load {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} {os.getloadavg()[2]:.2f}", flush=True)
    new_file = not os.path.exists(csv_path)
    with open(csv_path, "a", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        if new_file:
            w.writeheader()
        for n in res:
            for case in args.cases or CASES:
                for kernel in args.kernels or KERNELS:
                    for config in args.configs or CONFIGS:
                        if (config, kernel, case, n) in have:
                            continue
                        row = run_cell(config, kernel, case, n)
                        done.append(row)
                        w.writerow(row)
                        f.flush()
                        print(f"{config:20s} {kernel:8s} {case:9s} {n:3d} reached {row['reached']:.3f} "
                              f"steps {row['steps']:6d} {row['wall_s']:7.1f} s  pair {row['min_pair_dx']:.3f}  "
                              f"warn {row['warnings']}  {row['outcome']}  "
                              f"(load {os.getloadavg()[0]:.2f})", flush=True)
    done.sort(key=lambda r: (r["case"], int(r["resolution"]), r["kernel"], list(CONFIGS).index(r["config"])))
    with open(os.path.join(args.out, "stability_grid.md"), "w") as f:
        f.write(markdown(done))
    return 0


if __name__ == "__main__":
    sys.exit(main())
