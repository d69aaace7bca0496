"""Accuracy versus cost: every accuracy option, measured side by side.

For each configuration (flux, correction, kernel, integrator) and each
reference case at three resolutions, one run measures the error against the
case's reference answer (docs/theory.md §11) and the cost (wall time, time per
particle-step, steps taken, peak memory of the run's own process). Each run
is a fresh process, so peak memory is the run's own and runs do not share
caches. Output: ``accuracy.csv``, ``accuracy.md`` and ``pareto.png``.

The surface-tension cases (``st_laplace``, ``st_mode2``) compare the
surface-tension models instead (``SURFACE_TENSION_CONFIGS``), each with the
kernel it is meant to run with; ``CASE_CONFIGS`` says which configurations
each case runs, so the flux options and the models are never crossed.
"""

from __future__ import annotations

import argparse
import csv
import math
import multiprocessing as mp
import os
import resource
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any, Callable, Dict, List, Tuple

import numpy as np

#: Configurations: Physics overrides (and a kernel) applied on top of each
#: case's own defaults. "riemann" is the baseline the others modify; the
#: configurations that name no integrator run the default one, and
#: "/kdk" and "/pec" name one of the other two, side by side.
CONFIGS: Dict[str, Dict[str, Any]] = {
    "riemann": dict(formulation="riemann", riemann_limiter=True),
    "riemann-full": dict(formulation="riemann", riemann_limiter=False),
    "classic": dict(formulation="classic"),
    "riemann+shepard": dict(formulation="riemann", shepard_every=20),
    "riemann+kgc": dict(formulation="riemann", gradient_correction=True),
    "riemann+xsph": dict(formulation="riemann", xsph=0.3),
    "riemann/wendland": dict(formulation="riemann", kernel="wendland"),
    "riemann/kdk": dict(formulation="riemann", integrator="kdk"),
    "riemann/pec": dict(formulation="riemann", integrator="pec"),
    "classic/kdk": dict(formulation="classic", integrator="kdk"),
    "classic/pec": dict(formulation="classic", integrator="pec"),
}

#: Surface-tension models, each with its kernel, on top of the drop builders'
#: own physics. "csf" keeps the builders' default Wendland C2 at h = 1.6 dx
#: (the support CSF needs, docs/calibration.md §7); "iif_paper" runs at the
#: paper's setting, cubic spline at h = 1.3 dx;
#: "csf/cubic" isolates the kernel from the model; "csf+monaghan_cleary"
#: changes only the viscous form, which matters for the oscillation's decay;
#: "csf/kdk" and "csf/pec" change only the integrator.
SURFACE_TENSION_CONFIGS: Dict[str, Dict[str, Any]] = {
    "csf": dict(surface_tension_model="csf"),
    "iif_paper": dict(surface_tension_model="iif_paper", kernel="cubic", smoothing_ratio=1.3),
    "csf/cubic": dict(surface_tension_model="csf", kernel="cubic", smoothing_ratio=1.3),
    "csf+monaghan_cleary": dict(surface_tension_model="csf", viscosity_model="monaghan_cleary"),
    "csf/kdk": dict(surface_tension_model="csf", integrator="kdk"),
    "csf/pec": dict(surface_tension_model="csf", integrator="pec"),
}

ALL_CONFIGS: Dict[str, Dict[str, Any]] = {**CONFIGS, **SURFACE_TENSION_CONFIGS}


def _hydrostatic(level: int, cfg: Dict[str, Any]) -> Tuple[Any, Callable, str]:
    from .. import Simulation, analysis, scenes

    H = 0.1
    kernel = cfg.pop("kernel", "cubic")
    sim = Simulation(scenes.hydrostatic_tank(depth=H, width=2 * H, dx=H / (10, 15, 20)[level], kernel=kernel, **cfg))
    return sim, lambda s: s.run(5 * math.sqrt(H / 9.81)), "l2 pressure error"


def _hydrostatic_metric(sim) -> float:
    from .. import analysis

    return analysis.hydrostatic_error(sim)["l2"]


def _dam_break(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    a = 0.05715
    kernel = cfg.pop("kernel", "cubic")
    sim = Simulation(scenes.dam_break(dx=a / (10, 15, 20)[level], kernel=kernel, **cfg))
    return sim


def _dam_break_run(sim) -> float:
    from .. import analysis, scenes

    a = 0.05715
    ts = math.sqrt(a / (2 * 9.81))
    err = 0.0
    for T, Z in scenes.MARTIN_MOYCE:
        sim.run(T * ts)
        err = max(err, abs(analysis.front_position(sim) / a / Z - 1))
    return err


def _taylor_green(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    kernel = cfg.pop("kernel", "cubic")
    return Simulation(scenes.taylor_green(dx=1.0 / (20, 30, 40)[level], kernel=kernel, **cfg))


def _taylor_green_run(sim) -> float:
    t, vmax = [], []
    fl = sim.fluid()
    for k in range(1, 11):
        sim.run(0.05 * k)
        t.append(sim.time)
        vmax.append(np.abs(np.asarray(sim.velocities)[fl]).max())
    rate = -np.polyfit(np.array(t), np.log(np.array(vmax)), 1)[0]
    exact = sim.scene.meta["decay_rate"]
    return abs(rate / exact - 1)


def _laplace(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    kernel = cfg.pop("kernel", "cubic")
    R = 1e-3
    return Simulation(scenes.static_drop(radius=R, dx=R / (8, 12, 16)[level], kernel=kernel, **cfg))


def _laplace_run(sim) -> float:
    from .. import analysis

    meta = sim.scene.meta
    sim.run(3 * meta["capillary_time"])
    return abs(analysis.mean_interior_pressure(sim) / meta["laplace"] - 1)


def _impact(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    kernel = cfg.pop("kernel", "cubic")
    return Simulation(scenes.drop_impact(resolution=(20, 30, 40)[level], kernel=kernel, **cfg))


def _impact_run(sim) -> float:
    from .. import analysis

    m = sim.scene.meta
    errs = []
    for ts in np.linspace(0.05, 0.3, 6):
        sim.run(m["impact_time"] + ts * m["time_scale"])
        errs.append(abs(analysis.spread_factor(sim) / analysis.rioboo(ts) - 1))
    return float(np.mean(errs))


#: Static drop of the surface-tension study: dx = 50 um, R/dx per level (the
#: radii of tests/test_surface_tension_csf.py::test_laplace_pressure).
ST_LAPLACE_DX = 5e-5
ST_LAPLACE_RADII = (8, 11, 15)
#: Mode-2 drop of the surface-tension study: R = 1 mm, R/dx per level.
ST_MODE2_RADII = (8, 12, 16)


def _st_laplace(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    n = ST_LAPLACE_RADII[level]
    return Simulation(scenes.static_drop(2, n * ST_LAPLACE_DX, ST_LAPLACE_DX, **cfg))


def _st_laplace_run(sim, t_end: float = 3.0) -> Tuple[float, str]:
    """Relax for ``t_end`` capillary times; p_in averaged over the last one
    (five samples a quarter capillary time apart), because the drop still
    breathes acoustically and one sample would measure the phase of that."""
    from .. import analysis

    meta = sim.scene.meta
    tc = meta["capillary_time"]
    ps = []
    for k in range(1, int(4 * t_end) + 1):
        sim.run(k * 0.25 * tc)
        if sim.time >= (t_end - 1.0) * tc - 1e-12:
            ps.append(analysis.mean_interior_pressure(sim))
    p_in = float(np.mean(ps))
    return abs(p_in / meta["laplace"] - 1), f"p_in {p_in:.0f} Pa vs sigma/R {meta['laplace']:.0f} Pa"


def _st_mode2(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    R = 1e-3
    return Simulation(scenes.oscillating_drop(2, R, R / ST_MODE2_RADII[level], **cfg))


def _st_mode2_run(sim, periods: float = 3.0, samples_per_period: int = 40) -> Tuple[float, str]:
    """Period error of the damped-cosine fit over ``periods`` theory periods.
    The note carries the fitted decay rate and the fit's rms residual over its
    amplitude, because the period alone can look plausible when the drop does
    not oscillate: an rms near 1 A (no oscillation in the signal) or a decay
    many times the theory's (an overdamped drop, whose fit is a decaying
    exponential) means the fitted "period" is not one."""
    from .. import analysis

    meta = sim.scene.meta
    T = meta["period"]
    ts, qs = analysis.mode2_series(sim, periods, samples_per_period)
    w, g, A, _, _, rms = analysis.fit_damped_cosine(ts, qs, meta["omega"], meta["decay_rate"])
    T_fit = 2 * math.pi / w
    return abs(T_fit / T - 1), (f"T_fit/T {T_fit / T:.3f}, decay {g:.0f} vs {meta['decay_rate']:.0f} 1/s, "
                                f"fit rms {rms / max(abs(A), 1e-300):.2f} A")


#: case -> (builder(level, physics overrides) -> Simulation, run+metric, metric description)
CASES: Dict[str, Tuple[Callable, Callable, str]] = {
    "hydrostatic": (lambda lv, c: _hydrostatic(lv, c)[0], lambda s: (s.run(5 * math.sqrt(0.1 / 9.81)), _hydrostatic_metric(s))[1],
                    "L2 pressure error at t = 5 sqrt(H/g), dx = H/10, H/15, H/20"),
    "dam_break": (_dam_break, _dam_break_run, "max |Z/Z_MM - 1| for T <= 3.4, dx = a/10, a/15, a/20"),
    "taylor_green": (_taylor_green, _taylor_green_run, "|decay rate / 8 pi^2 nu - 1| over t <= 0.5, L/dx = 20, 30, 40"),
    "laplace": (_laplace, _laplace_run, "|p_in / (sigma/R) - 1| after 3 capillary times, R/dx = 8, 12, 16"),
    "drop_impact": (_impact, _impact_run, "mean |D*/(2.8 t*^0.5) - 1| for t* in [0.05, 0.3], D/dx = 20, 30, 40"),
    "st_laplace": (_st_laplace, _st_laplace_run,
                   "2D static drop, |p_in / (sigma/R) - 1|, p_in averaged over the 3rd capillary time, "
                   "dx = 50 um, R/dx = 8, 11, 15"),
    "st_mode2": (_st_mode2, _st_mode2_run,
                 "2D mode-2 drop (R = 1 mm, V0 = 0.05 R omega), |T_fit / T - 1| of a damped-cosine fit "
                 "over 3 periods, R/dx = 8, 12, 16"),
}

#: case -> the configurations it runs (keys of ``ALL_CONFIGS``).
CASE_CONFIGS: Dict[str, List[str]] = {c: list(CONFIGS) for c in CASES}
CASE_CONFIGS["st_laplace"] = ["csf", "iif_paper", "csf/cubic", "csf/kdk", "csf/pec"]
CASE_CONFIGS["st_mode2"] = list(SURFACE_TENSION_CONFIGS)
#: The surface-tension part of the study.
SURFACE_TENSION_CASES = ["st_laplace", "st_mode2"]


def _evaluations(sim) -> int:
    """Rate evaluations the run made: the cost that does not depend on the
    machine's load (two per step for the midpoint integrator, about one for
    ``"kdk"`` and ``"pec"``)."""
    return int(sim.timings().get("fluid_rates", (0.0, 0))[1])


def run_one(case: str, config: str, level: int, threads: int) -> Dict[str, Any]:
    """One run in this process: error and cost.

    Parameters
    ----------
    case : str
        A key of ``CASES``.
    config : str
        A key of ``ALL_CONFIGS`` listed in ``CASE_CONFIGS[case]``.
    level : int
        Resolution level 0, 1 or 2.
    threads : int
        Worker threads.

    Returns
    -------
    dict
        ``error``, ``wall_s``, ``steps``, ``particles``,
        ``us_per_particle_step``, ``evaluations`` (rate evaluations),
        ``peak_rss_mb``, ``failed`` (message or ""),
        ``note`` (what the case adds to its error, or ""). A run stopped
        by a stability guard keeps its cost up to the stop.
    """
    import warnings

    from .. import set_num_threads

    warnings.simplefilter("ignore")
    set_num_threads(threads)
    build, measure, _ = CASES[case]
    if config not in CASE_CONFIGS[case]:
        raise ValueError(f"case {case!r} does not run config {config!r} (runs {CASE_CONFIGS[case]})")
    cfg = dict(ALL_CONFIGS[config])
    row: Dict[str, Any] = dict(case=case, config=config, level=level, note="")
    sim = None
    t0 = time.perf_counter()
    try:
        sim = build(level, cfg)
        err = measure(sim)
        wall = time.perf_counter() - t0
        if isinstance(err, tuple):
            err, row["note"] = err
        row.update(error=float(err), wall_s=wall, steps=sim.steps, particles=sim.n_fluid,
                   us_per_particle_step=1e6 * wall / max(1, sim.steps * sim.n_fluid), failed="",
                   evaluations=_evaluations(sim))
    except Exception as exc:  # a configuration that fails is a result too
        wall = time.perf_counter() - t0
        steps = sim.steps if sim is not None else 0
        cost = 1e6 * wall / (steps * sim.n_fluid) if steps else math.nan
        row.update(error=math.nan, wall_s=wall if steps else math.nan, steps=steps,
                   particles=sim.n_fluid if sim is not None else 0, us_per_particle_step=cost,
                   failed=f"{type(exc).__name__}: {str(exc)[:120]}")
    row["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return row


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``bench accuracy``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES), help="reference cases to run")
    p.add_argument("--configs", nargs="+", default=list(ALL_CONFIGS), choices=list(ALL_CONFIGS),
                   help="configurations to run; each case runs those of them it takes (CASE_CONFIGS)")
    p.add_argument("--levels", type=int, nargs="+", default=[0, 1, 2], choices=[0, 1, 2],
                   help="resolution levels of each case (0 is the coarsest)")
    p.add_argument("--threads", type=int, default=2, help="worker threads of the core")
    p.add_argument("--out", default="out/accuracy", help="output folder (accuracy.csv, accuracy.md, pareto.png)")
    p.set_defaults(func=run)


def write_outputs(rows: List[Dict[str, Any]], out: Path, preamble: str = "") -> None:
    """Write ``accuracy.csv``, ``accuracy.md`` and ``pareto.png``.

    Parameters
    ----------
    rows : list of dict
        Results of :func:`run_one`.
    out : pathlib.Path
        Output folder (created).
    preamble : str
        Text put before the tables of ``accuracy.md`` (how the runs were made).
    """
    out.mkdir(parents=True, exist_ok=True)
    keys = ["case", "config", "level", "particles", "error", "wall_s", "us_per_particle_step", "steps",
            "evaluations", "peak_rss_mb", "failed", "note"]
    with open(out / "accuracy.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k) for k in keys})
    # a title, so that the page has one on the documentation site
    lines = ["# Accuracy against cost", ""] + ([preamble, ""] if preamble else [])
    for case in dict.fromkeys(r["case"] for r in rows):
        lines += [f"**{case}**: {CASES[case][2]}", "",
                  "| config | particles | error | wall s | us/particle-step | steps | evaluations | peak MB |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|"]
        for r in (r for r in rows if r["case"] == case):
            note = f" ({r['note']})" if r.get("note") else ""
            if r["failed"] and r["steps"]:
                # stopped by a guard after some steps: its cost so far is still a measurement
                lines.append(f"| {r['config']} | {r['particles']} | failed: {r['failed'][:60]} | {r['wall_s']:.1f} | "
                             f"{r['us_per_particle_step']:.2f} | {r['steps']} | | {r['peak_rss_mb']:.0f} |")
            elif r["failed"]:
                lines.append(f"| {r['config']} | - | failed: {r['failed'][:60]} | | | | | |")
            else:
                lines.append(f"| {r['config']} | {r['particles']} | {r['error']:.3g}{note} | {r['wall_s']:.1f} | "
                             f"{r['us_per_particle_step']:.2f} | {r['steps']} | {r.get('evaluations', '')} | "
                             f"{r['peak_rss_mb']:.0f} |")
        lines.append("")
    (out / "accuracy.md").write_text("\n".join(lines))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from matplotlib.ticker import NullFormatter

    cases = list(dict.fromkeys(r["case"] for r in rows))
    configs = list(dict.fromkeys(r["config"] for r in rows))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(1, len(cases), figsize=(4.2 * len(cases), 4), squeeze=False)
    handles: Dict[str, Any] = {}
    for ax, case in zip(axes[0], cases):
        for k, cfg in enumerate(configs):
            pts = sorted((r["wall_s"], r["error"]) for r in rows
                         if r["case"] == case and r["config"] == cfg and not r["failed"])
            if pts:
                x, y = zip(*pts)
                # colour and marker by configuration, so a panel that lacks
                # some configurations does not shift the others' colours
                (handles[cfg],) = ax.plot(x, y, marker="osd^v<>p*h"[k % 10], color=colours[k % len(colours)],
                                          label=cfg)
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(NullFormatter())  # minor labels overlap on short ranges
        ax.set_yscale("log")
        ax.set_xlabel("wall time (s)")
        ax.set_ylabel("error")
        ax.set_title(case)
        ax.grid(True, which="both", alpha=0.3)
    # one legend for every configuration, also those the first panel does not run
    axes[0][0].legend([handles[c] for c in configs if c in handles], [c for c in configs if c in handles], fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "pareto.png", dpi=110)
    plt.close(fig)


def run(args: argparse.Namespace) -> int:
    """Run ``bench accuracy``: every job in a fresh process.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (see :func:`add_arguments`).

    Returns
    -------
    int
        Exit code.
    """
    jobs = [(c, g, lv) for c in args.cases for g in args.configs if g in CASE_CONFIGS[c] for lv in args.levels]
    rows: List[Dict[str, Any]] = []
    ctx = mp.get_context("spawn")
    # the cost columns are only comparable between runs made under the same load
    load0 = os.getloadavg()
    print(f"{len(jobs)} runs, each in a fresh process, {args.threads} thread(s), "
          f"load average {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}")
    for c, g, lv in jobs:
        with ProcessPoolExecutor(max_workers=1, mp_context=ctx) as ex:
            r = ex.submit(run_one, c, g, lv, args.threads).result()
        rows.append(r)
        status = r["failed"] or (f"error {r['error']:.3g}  {r['wall_s']:.1f} s  {r['us_per_particle_step']:.2f} us/p-step  "
                                 f"{r['steps']} steps  {r.get('evaluations', '')} evaluations")
        print(f"  {c:13s} {g:19s} level {lv}: {status}", flush=True)
    load1 = os.getloadavg()
    preamble = (f"{len(jobs)} runs, each in a fresh process, {args.threads} thread(s), on {os.cpu_count()} cores; "
                f"1-minute load average {load0[0]:.2f} before and {load1[0]:.2f} after "
                f"(5-minute {load0[1]:.2f} / {load1[1]:.2f}).")
    write_outputs(rows, Path(args.out), preamble)
    print(f"wrote {args.out}/accuracy.csv, accuracy.md, pareto.png")
    return 0
