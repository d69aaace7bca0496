"""Accuracy versus cost: every accuracy option, measured side by side.

For each configuration (flux, correction, kernel, integrator) and each
reference case at three resolutions, one run measures the error against the
case's reference answer (docs/theory.md §11) and the cost (wall time, time per
particle-step, steps taken, peak memory of the run's own process). Each run
is a fresh process, so peak memory is the run's own and runs do not share
caches. Output: ``accuracy.csv``, ``accuracy.md`` and ``pareto.png``.

The surface-tension cases (``st_laplace``, ``st_mode2``, ``st_decay``) compare the
surface-tension models instead (``SURFACE_TENSION_CONFIGS``), each with the
kernel it is meant to run with; ``CASE_CONFIGS`` says which configurations
each case runs, so the flux options and the models are never crossed. The
configurations and the cases are defined in :mod:`dropsph.bench.accuracy_cases`;
this module runs them and writes the results.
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
from typing import Any, Dict, List

# the names callers know as ``accuracy.CASES`` and so on
from .accuracy_cases import (  # noqa: F401
    ALL_CONFIGS,
    CASE_CONFIGS,
    CASES,
    CONFIGS,
    SURFACE_TENSION_CASES,
    SURFACE_TENSION_CONFIGS,
)


def _evaluations(sim: Any) -> int:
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
