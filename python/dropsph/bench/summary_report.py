"""The page of ``bench all``: the measured figures as a markdown table,
with the date, the command, the machine, the commit and the load beside
each figure (the figures themselves are measured in
:mod:`dropsph.bench.summary`).
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
from typing import Any, Dict, Optional

from .. import __version__


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _fmt_ratio(x: Optional[float]) -> str:
    return "n/a" if x is None else f"{x:.2f}×"


def _met(ok: Optional[bool]) -> str:
    return "n/a" if ok is None else ("yes" if ok else "no")


def report(res: Dict[str, Any], command: str, quick: bool, threads: int, commit: str = "?") -> str:
    """The markdown page of one run.

    Parameters
    ----------
    res : dict
        Results of the figures (keys ``peers``, ``paper_2d``, ``impact_3d``,
        ``small``, ``memory``).
    command : str
        The command line, for the record.
    quick : bool
        The run was ``--quick``.
    threads : int
        Worker threads.
    commit : str
        The code's git commit when the run started.

    Returns
    -------
    str
    """
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    mid, pec = res["peers"]
    p2, i3, sm, mem = res["paper_2d"], res["impact_3d"], res["small"], res["memory"]
    lines = [
        "# Benchmarks",
        "",
        "Every figure of the performance targets, measured in one run by `python -m dropsph bench all`",
        "(python/dropsph/bench/summary.py; what each figure is: its docstrings). Timings on a shared machine",
        "vary with the load: the load average (1 min) before / after each figure is beside it.",
        "",
    ]
    if quick:
        lines += ["**Quick run (`--quick`): tiny sizes, a smoke test; these numbers mean nothing.**", ""]
    lines += [
        f"* date: {now}",
        f"* command: `{command}`",
        f"* machine: {_cpu_model()}, {os.cpu_count()} cores, {threads} worker thread(s); "
        f"python {platform.python_version()}",
        f"* dropsph {__version__}, commit {commit}",
        "",
        "| case | measured | load | goal | met |",
        "|---|---|---|---|---|",
    ]

    def peer_row(r: Dict[str, Any], name: str, goal: float) -> str:
        cell = (f"{_fmt_ratio(r['ratio'])} (PySPH {r['peer_seconds']:.2f} s, {r['peer_steps']} steps; dropsph "
                f"{r['seconds']:.2f} s, {r['steps']} steps)" if r["ratio"] is not None
                else f"dropsph {r['seconds']:.2f} s, {r['steps']} steps; {r['note']}")
        load = r["load"] + (f" (PySPH {r['peer_load']})" if r["peer_load"] else "")
        ok = None if r["ratio"] is None else r["ratio"] >= goal
        return f"| {name} | {cell} | {load} | ≥ {goal:g}× | {_met(ok)} |"

    lines.append(peer_row(mid, f"peer dam break ({mid['n']} particles to t = {mid['t_end']:.3g} s), "
                               "`integrator=\"midpoint\"` (two evaluations per step), PySPH/dropsph time", 3))
    lines.append(peer_row(pec, "same case, the default `integrator=\"pec\"`", 5))
    t2 = f"t* = {p2['t_star']:g}"
    lines.append(f"| 2D paper case, We 483, D/dx {p2['resolution']} ({p2['n']} particles): stepping to {t2} | "
                 f"{p2['seconds']:.1f} s ({p2['steps']} steps) | {p2['load']} | < 18 s | "
                 f"{_met(None if quick else p2['seconds'] < 18)} |")
    lines.append(f"| 3D impact, We 483, D/dx {i3['resolution']} ({i3['n']} particles, {i3['n_fluid']} fluid): "
                 f"building the scene with its relaxation, empty cache | {i3['cold']:.1f} s | {i3['cold_load']} | "
                 f"< 30 s | {_met(None if quick else i3['cold'] < 30)} |")
    lines.append(f"| same, relaxed drop from the cache | {i3['warm']:.1f} s | {i3['warm_load']} | < 30 s | "
                 f"{_met(None if quick else i3['warm'] < 30)} |")
    stepping = f"stepping to t* = {i3['t_star']:g}" if i3["t_star"] is not None else f"{i3['steps']} steps"
    lines.append(f"| same, {stepping} | {i3['seconds']:.1f} s ({i3['steps']} steps; {i3['active_walls']} active "
                 f"wall particles at the end) | {i3['load']} | < 30 s | {_met(None if quick else i3['seconds'] < 30)} |")
    ratio = sm["rate_big"] / sm["rate_small"]
    lines.append(f"| small scene: paper case D/dx {sm['resolution']} ({sm['n_small']} particles) against the dam "
                 f"break at {sm['n_big']} (pec) | {sm['rate_small'] / 1e6:.2f} vs {sm['rate_big'] / 1e6:.2f} M "
                 f"particle-steps/s ({ratio:.1f}× slower per particle-step) | {sm['load_small']}; "
                 f"{sm['load_big']} | within 2× | {_met(None if quick else ratio <= 2)} |")
    for m in mem:
        lines.append(f"| peak memory, 2D, every effect on, {m['n_particles']} particles | "
                     f"{m['bytes_per_particle_above_baseline']:.0f} B/particle above the interpreter "
                     f"({m['bytes_per_particle']:.0f} B/particle in all) | - | ≤ 300 B/particle | "
                     f"{_met(None if quick else m['bytes_per_particle_above_baseline'] <= 300)} |")
    lines += [
        "",
        "Notes:",
        "",
        "* The peer case is PySPH's own 2D dam break (python/dropsph/bench/peer_scripts/), both codes to the "
        "same physical end time, PySPH with `--openmp` on the same threads; the PySPH time is the best of two "
        "runs after a compiling one.",
        "* t* = (t - t_impact) U / D. Stepping times exclude the scene build; the 3D build times include "
        "the relaxation of the drop (alone, without the wall), the first with an empty cache folder.",
        "* The small-scene figure counts all particles of the drop impact (fluid and wall) and the fluid "
        "particles of the dam break, as `bench throughput` does.",
        "* Peak memory is `ru_maxrss` of a fresh interpreter that builds the scene and steps it "
        "(`bench memory`).",
    ]
    if mid["note"]:
        lines.append(f"* {mid['note']}.")
    return "\n".join(lines) + "\n"
