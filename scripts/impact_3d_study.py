"""3D drop impact: beta_max against Clanet et al. 2004 and Laan et al. 2014.

Runs the We sweep of the paper's water drop (D = 4.2 mm, Oh = 0.001808,
docs/theory.md §10.1) in 3D (sphere on a square wall patch) and, for comparison,
in 2D (the paper's planar drop, the main job's resolution), to the same
t*; writes

* ``docs/figures/beta_max_3d.png``: beta_max against We with the Clanet
  (0.9 We^1/4), Laan and Pasandideh-Fard curves, and D*(t*) of each case;
* ``docs/impact_3d.csv`` and ``docs/impact_3d.md``: one row per case
  (failures recorded with their error);
* ``docs/impact_3d_series.csv``: D*(t*) of every case.

The 3D records in docs/validation.md (section 2) were produced by::

    RAYON_NUM_THREADS=1 nice python scripts/impact_3d_study.py --we 100 200 483 760 --resolution 16

(about 15 minutes on one core of the project's machine). ``--plot-only``
redraws the figure and tables from the CSV files.
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time
import traceback
import warnings
from typing import Any, Dict, List

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

COLUMNS = ("dim", "we", "re", "resolution", "n_fluid", "n_wall", "steps", "run_time_s", "t_end_star",
           "t_star_reached", "beta_max", "t_star_at_beta_max", "clanet", "laan", "pasandideh_fard",
           "beta_over_clanet", "beta_over_laan", "completed", "error")


def run_case(dim: int, we: float, resolution: int, t_end: float, wall_half_width: float,
             probe_dt: float) -> Dict[str, Any]:
    """One impact; never raises (a failure is recorded in ``error``)."""
    from dropsph import analysis
    from dropsph.impact import run_impact

    corr = analysis.beta_max_correlations(we)
    row: Dict[str, Any] = dict(dim=dim, we=we, re=analysis.weber_numbers(we)["re"], resolution=resolution,
                               t_end_star=t_end, clanet=corr["clanet"], laan=corr["laan"],
                               pasandideh_fard=corr["pasandideh_fard"], completed=False, error="")
    series: Dict[str, Any] = dict(t_star=[], d_star=[])
    t0 = time.perf_counter()
    try:
        kw: Dict[str, Any] = {}
        if dim == 3:
            kw["wall_half_width"] = wall_half_width * 4.2e-3
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            r = run_impact(we, dim=dim, resolution=resolution, t_end_star=t_end, progress=False,
                           probe_dt=probe_dt, snapshot_t_star=[], on_error="stop", **kw)
        s = r.summary()
        row.update(n_fluid=r.n_fluid, n_wall=r.n_wall, steps=r.steps, run_time_s=r.run_time,
                   t_star_reached=s["t_star_reached"], beta_max=s["beta_max"],
                   t_star_at_beta_max=s["t_star_at_beta_max"], completed=r.error is None, error=r.error or "")
        series = dict(t_star=list(map(float, r.t_star)), d_star=list(map(float, r.d_star)))
    except Exception as exc:  # recorded honestly, the other cases go on
        row["error"] = f"{type(exc).__name__}: {exc}"
        traceback.print_exc()
    row.setdefault("run_time_s", time.perf_counter() - t0)
    b = row.get("beta_max", math.nan)
    row["beta_over_clanet"] = b / row["clanet"]
    row["beta_over_laan"] = b / row["laan"]
    row["series"] = series
    return row


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.6g}"
    return str(v)


def write_tables(rows: List[Dict[str, Any]], csv_path: str, md_path: str, series_path: str, command: str) -> None:
    rows = sorted(rows, key=lambda r: (-int(r["dim"]), float(r["we"])))
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([_fmt(r.get(c, "")) for c in COLUMNS])
    with open(series_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(("dim", "we", "resolution", "t_star", "d_star"))
        for r in rows:
            for t, d in zip(r["series"]["t_star"], r["series"]["d_star"]):
                w.writerow((r["dim"], _fmt(float(r["we"])), r["resolution"], f"{t:.4f}", f"{d:.5g}"))
    lines = ["# 3D drop impact study", "", f"`{command}`", "",
             "| dim | We | Re | D/dx | fluid / wall particles | steps | run s | t* reached | beta_max | t* at max "
             "| Clanet 0.9 We^1/4 | Laan 2014 | beta/Clanet | beta/Laan | error |",
             "|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        def g(k: str, fmt: str = "{:.2f}") -> str:
            v = r.get(k, math.nan)
            try:
                v = float(v)
            except (TypeError, ValueError):
                return ""
            return "" if not math.isfinite(v) else fmt.format(v)

        parts = (f"{r.get('n_fluid', '')} / {r.get('n_wall', '')}" if r.get("n_fluid", "") != "" else "")
        lines.append(
            f"| {r['dim']}D | {float(r['we']):g} | {g('re', '{:.0f}')} | {r['resolution']} | {parts} | "
            f"{g('steps', '{:.0f}')} | {g('run_time_s', '{:.0f}')} | {g('t_star_reached')} | {g('beta_max')} | "
            f"{g('t_star_at_beta_max')} | {g('clanet')} | {g('laan')} | {g('beta_over_clanet')} | "
            f"{g('beta_over_laan')} | {str(r.get('error', '')).replace('|', '/') or '-'} |")
    with open(md_path, "w") as f:
        f.write("\n".join(lines) + "\n")


def read_tables(csv_path: str, series_path: str) -> List[Dict[str, Any]]:
    rows: List[Dict[str, Any]] = []
    with open(csv_path) as f:
        for r in csv.DictReader(f):
            rows.append(dict(r, series=dict(t_star=[], d_star=[])))
    if os.path.exists(series_path):
        with open(series_path) as f:
            for s in csv.DictReader(f):
                for r in rows:
                    if r["dim"] == s["dim"] and float(r["we"]) == float(s["we"]):
                        r["series"]["t_star"].append(float(s["t_star"]))
                        r["series"]["d_star"].append(float(s["d_star"]))
    return rows


def plot(rows: List[Dict[str, Any]], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from dropsph import analysis

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4.3))
    we_all = [float(r["we"]) for r in rows]
    we = np.geomspace(min(we_all + [80.0]) * 0.9, max(we_all + [1000.0]) * 1.1, 100)
    corr = [analysis.beta_max_correlations(w) for w in we]
    ax.plot(we, [c["clanet"] for c in corr], "k-", label="Clanet et al. 2004: 0.9 We$^{1/4}$")
    ax.plot(we, [c["laan"] for c in corr], "k--", label="Laan et al. 2014 (Oh = 0.0018)")
    ax.plot(we, [c["pasandideh_fard"] for c in corr], "k:", label=r"Pasandideh-Fard 1996 ($\theta$ = 90°)")
    for dim, colour, marker in ((3, "C0", "o"), (2, "C3", "s")):
        sel = [r for r in rows if int(r["dim"]) == dim]
        if not sel:
            continue
        res = sel[0]["resolution"]
        ok = [r for r in sel if str(r["completed"]) == "True"]
        bad = [r for r in sel if str(r["completed"]) != "True" and _fmt(r.get("beta_max", "")) not in ("", "nan")]
        ax.plot([float(r["we"]) for r in ok], [float(r["beta_max"]) for r in ok], marker, color=colour,
                label=f"dropsph {dim}D, D/dx = {res}" + (" (planar drop)" if dim == 2 else ""))
        if bad:
            ax.plot([float(r["we"]) for r in bad], [float(r["beta_max"]) for r in bad], "x", color=colour,
                    label=f"{dim}D stopped by a guard (value reached)")
        rising = [r for r in ok if float(r["t_star_at_beta_max"]) >= float(r["t_end_star"]) - 0.02]
        if rising:
            ax.plot([float(r["we"]) for r in rising], [float(r["beta_max"]) for r in rising], "^", ms=12,
                    mfc="none", color=colour, label=f"{dim}D still spreading at the end (t* = "
                                                    f"{float(rising[0]['t_end_star']):g}): lower bound")
        for r in sel:
            s = r["series"]
            if s["t_star"]:
                ax2.plot(s["t_star"], s["d_star"], "-" if dim == 3 else ":", color=colour,
                         alpha=0.4 + 0.6 * float(r["we"]) / max(we_all))
                ax2.annotate(f"{float(r['we']):g}", (s["t_star"][-1], s["d_star"][-1]), fontsize=7, color=colour)
    ax.set_xscale("log")
    ax.set_xlabel("We")
    ax.set_ylabel(r"$\beta_{max}$ = max D*")
    ax.set_title("Maximum spread factor")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    t = np.linspace(0, 0.5, 50)
    ax2.plot(t, analysis.rioboo(t), "k-", lw=0.8, label="Rioboo 2.8 t*$^{1/2}$")
    ax2.plot([], [], "C0-", label="3D")
    ax2.plot([], [], "C3:", label="2D")
    ax2.set_xlabel("t* = (t - t$_{imp}$) U / D")
    ax2.set_ylabel("D*")
    ax2.set_title("Spread factor (labels: We)")
    ax2.legend(fontsize=7)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: Any = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--we", type=float, nargs="+", default=[100.0, 200.0, 483.0, 760.0])
    p.add_argument("--resolution", type=int, default=16, help="3D D/dx (default 16)")
    p.add_argument("--resolution-2d", type=int, default=30, dest="resolution_2d",
                   help="2D D/dx of the comparison runs (default 30, the main job's); 0 skips 2D")
    p.add_argument("--t-end", type=float, default=5.0, dest="t_end", help="end of each run in t* (default 5)")
    p.add_argument("--wall-half-width", type=float, default=3.0, dest="wall_half_width",
                   help="3D wall patch half width in D (default 3)")
    p.add_argument("--probe-dt", type=float, default=1e-5, dest="probe_dt", help="monitor interval in s")
    p.add_argument("--workers", type=int, default=1, help="cases run in parallel (default 1)")
    p.add_argument("--figure", default=os.path.join(ROOT, "docs", "figures", "beta_max_3d.png"))
    p.add_argument("--table", default=os.path.join(ROOT, "docs", "impact_3d"),
                   help="base path of the .csv, .md and _series.csv tables")
    p.add_argument("--plot-only", action="store_true", dest="plot_only")
    args = p.parse_args(argv)
    csv_path, md_path, series_path = args.table + ".csv", args.table + ".md", args.table + "_series.csv"
    command = "RAYON_NUM_THREADS=1 nice python scripts/impact_3d_study.py " + " ".join(
        sys.argv[1:] if argv is None else argv)
    os.makedirs(os.path.dirname(os.path.abspath(args.figure)), exist_ok=True)
    os.makedirs(os.path.dirname(os.path.abspath(csv_path)), exist_ok=True)
    if args.plot_only:
        rows = read_tables(csv_path, series_path)
        plot(rows, args.figure)
        print(f"wrote {args.figure}")
        return 0
    cases = [(3, we, args.resolution) for we in args.we]
    if args.resolution_2d > 0:
        cases += [(2, we, args.resolution_2d) for we in args.we]
    rows: List[Dict[str, Any]] = []
    t0 = time.time()

    def done(row: Dict[str, Any]) -> None:
        rows.append(row)
        print(f"[{time.time() - t0:6.0f} s] {row['dim']}D We {row['we']:g} D/dx {row['resolution']}: "
              f"beta_max {row.get('beta_max', math.nan):.3f} (Clanet {row['clanet']:.2f}, Laan {row['laan']:.2f}), "
              f"{row.get('steps', 0)} steps, {row['run_time_s']:.0f} s {row['error']}", flush=True)
        write_tables(rows, csv_path, md_path, series_path, command)  # partial results survive

    if args.workers > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(args.workers, mp_context=mp.get_context("spawn")) as ex:
            futs = [ex.submit(run_case, d, we, res, args.t_end, args.wall_half_width, args.probe_dt)
                    for d, we, res in cases]
            for fut in as_completed(futs):
                done(fut.result())
    else:
        for d, we, res in cases:
            done(run_case(d, we, res, args.t_end, args.wall_half_width, args.probe_dt))
    plot(rows, args.figure)
    print(f"wrote {args.figure}, {csv_path}, {md_path}, {series_path} in {time.time() - t0:.0f} s")
    return 0 if all(r["completed"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
