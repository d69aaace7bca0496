"""Every figure of the performance targets, measured in one run.

``python -m dropsph bench all`` measures, one after the other on the same
machine: the peer dam break against PySPH (both of dropsph's integrators
that matter, side by side with PySPH's ``--openmp`` run), the paper's 2D
drop impact at D/dx = 80 to t* = 1, the 3D impact at D/dx = 30 (building
the scene with its relaxation, cold and from the cache, and stepping to
t* = 0.5), the throughput of a small scene against a large one, and the
peak memory per particle in 2D with every effect on. It writes the table to
``docs/benchmarks.md`` (or ``--output``) with the date, the command, the
core count and the load average before and after each figure: timings on a
shared machine mean little without the load beside them.

t* is counted from the moment of impact, t = t_impact + t* D/U, as the
impact command does. PySPH is run only if it is already installed in the
private environment of ``bench peers`` (which installs it); otherwise the
output says so. ``--quick`` runs every figure at a tiny size in a few
seconds (a smoke test of this script; its numbers mean nothing).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

from .. import Simulation, get_num_threads, scenes, set_num_threads
from . import memory, peers, throughput
from .summary_report import report

DEFAULT_OUTPUT = Path("docs") / "benchmarks.md"


def _load() -> str:
    """The 1-minute load average (Linux), or '?'."""
    try:
        with open("/proc/loadavg") as f:
            return f.read().split()[0]
    except OSError:
        return "?"


def _git_commit() -> str:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                             timeout=10)
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return out.stdout.strip() + (" (with uncommitted changes)" if dirty else "") if out.returncode == 0 else "?"
    except (OSError, subprocess.SubprocessError):
        return "?"


def _timed(fn: Callable[[], Any]) -> Dict[str, Any]:
    """Run ``fn`` and return its result with wall seconds and the load
    average before and after."""
    before = _load()
    t0 = time.perf_counter()
    result = fn()
    return dict(result=result, seconds=time.perf_counter() - t0, load=f"{before} / {_load()}")


def _step_to(sim: Simulation, t_star: float) -> int:
    m = sim.scene.meta
    return sim.run(m["impact_time"] + t_star * m["time_scale"])


def find_pysph() -> Optional[Path]:
    """The python of the PySPH environment of ``bench peers``, if PySPH is
    installed there (this never installs it).

    Returns
    -------
    pathlib.Path or None
    """
    py = peers.VENV / "bin" / "python"
    if not py.exists():
        return None
    ok = subprocess.run([str(py), "-c", "import pysph"], capture_output=True).returncode == 0
    return py if ok else None


# ------------------------------------------------------------------ figures
def peer_case(quick: bool, threads: int) -> List[Dict[str, Any]]:
    """The peer dam break: PySPH (if installed) and dropsph's midpoint and
    pec integrators to the same end time, side by side.

    Parameters
    ----------
    quick : bool
        Tiny size, no PySPH.
    threads : int
        Threads of both codes.

    Returns
    -------
    list of dict
        One row per integrator: ``seconds``, ``steps``, ``load``, ``ratio``
        (PySPH's time over dropsph's, or None) and ``note``.
    """
    dx, steps = (0.1, 20) if quick else (0.0125, 1000)
    note = ""
    peer = None
    py = None if quick else find_pysph()
    if quick:
        note = "PySPH not run (--quick)"
    elif py is None:
        note = (f"PySPH is not installed in {peers.VENV}: no ratio (`python -m dropsph bench peers` installs it "
                "there)")
    else:
        try:
            peers.run_pysph(py, dx, 10, threads)  # PySPH compiles its generated code once
            runs = [_timed(lambda: peers.run_pysph(py, dx, steps, threads)) for _ in range(2)]
            best = min(runs, key=lambda r: float(r["result"]["solve_s"]))
            peer = dict(best["result"], load=best["load"])
        except (FileNotFoundError, subprocess.CalledProcessError, StopIteration) as exc:
            note = f"PySPH run failed: {exc}"
    # without PySPH: about the end time of its run, `steps` steps of dt
    # 0.125 h / c0 (h = 1.3 dx, c0 = 10 sqrt(2 g H), H = 2 m)
    t_end = float(peer["t_end"]) if peer else steps * 0.125 * 1.3 * dx / (10 * (2 * 9.81 * 2.0) ** 0.5)
    set_num_threads(threads)
    rows = []
    for integrator in ("midpoint", "pec"):
        sim = Simulation(throughput.dam_break_scene(int(round(2.0 / dx**2)), "classic", integrator))
        r = _timed(lambda: sim.run(t_end))
        ratio = float(peer["solve_s"]) / r["seconds"] if peer else None
        rows.append(dict(integrator=integrator, seconds=r["seconds"], steps=sim.steps, n=sim.n_particles,
                         t_end=t_end, load=r["load"], ratio=ratio, note=note,
                         peer_seconds=float(peer["solve_s"]) if peer else None,
                         peer_steps=peer["steps"] if peer else None, peer_load=peer["load"] if peer else None))
    return rows


def paper_2d(quick: bool) -> Dict[str, Any]:
    """The paper's 2D case, We 483, stepped from the relaxed drop to t* = 1.

    Parameters
    ----------
    quick : bool
        D/dx = 16 to t* = 0.05 instead of D/dx = 80 to t* = 1.

    Returns
    -------
    dict
    """
    resolution, t_star = (16, 0.05) if quick else (80, 1.0)
    sim = Simulation(scenes.drop_impact(dim=2, we=483, resolution=resolution))
    r = _timed(lambda: _step_to(sim, t_star))
    return dict(resolution=resolution, t_star=t_star, n=sim.n_particles, steps=r["result"], seconds=r["seconds"],
                load=r["load"])


def impact_3d(quick: bool) -> Dict[str, Any]:
    """The 3D impact, We 483: the scene build with its relaxation, first
    with an empty cache and then from the cache, and the stepping to t* = 0.5.

    Parameters
    ----------
    quick : bool
        D/dx = 8 and 10 steps instead of D/dx = 30 to t* = 0.5.

    Returns
    -------
    dict
    """
    resolution = 8 if quick else 30
    before = os.environ.get("DROPSPH_CACHE_DIR")
    with tempfile.TemporaryDirectory(prefix="dropsph-bench-cache-") as tmp:
        os.environ["DROPSPH_CACHE_DIR"] = tmp
        try:
            cold = _timed(lambda: scenes.drop_impact(dim=3, we=483, resolution=resolution))
            warm = _timed(lambda: scenes.drop_impact(dim=3, we=483, resolution=resolution))
        finally:
            if before is None:
                os.environ.pop("DROPSPH_CACHE_DIR", None)
            else:
                os.environ["DROPSPH_CACHE_DIR"] = before
    scene = warm["result"]
    sim = Simulation(scene)
    if quick:
        step = _timed(lambda: sim.step(10) or 10)
        t_star = None
    else:
        t_star = 0.5
        step = _timed(lambda: _step_to(sim, t_star))
    return dict(resolution=resolution, n=scene.n_fluid + scene.n_wall, n_fluid=scene.n_fluid, cold=cold["seconds"],
                cold_load=cold["load"], warm=warm["seconds"], warm_load=warm["load"], steps=step["result"],
                seconds=step["seconds"], load=step["load"], t_star=t_star,
                active_walls=sim.diagnostics()["active_walls"])


def small_scene(quick: bool) -> Dict[str, Any]:
    """Particle-steps per second of the paper's 2D case at D/dx = 30 (all
    particles) against the 2D dam break at 10^5 fluid particles (pec).

    Parameters
    ----------
    quick : bool
        D/dx = 16 and 5000 particles, a few steps.

    Returns
    -------
    dict
    """
    resolution, steps = (16, 50) if quick else (30, 3000)
    sim = Simulation(scenes.drop_impact(dim=2, we=483, resolution=resolution))
    sim.step(3)
    small = _timed(lambda: sim.step(steps))
    rate_small = sim.n_particles * steps / small["seconds"]
    n_big, big_steps = (5000, 5) if quick else (100_000, 200)
    big = _timed(lambda: throughput.measure(n_big, get_num_threads(), big_steps, "classic", "pec"))
    return dict(resolution=resolution, n_small=sim.n_particles, rate_small=rate_small, load_small=small["load"],
                n_big=big["result"]["n_fluid"], rate_big=big["result"]["particle_steps_per_s"], load_big=big["load"])


def peak_memory(quick: bool) -> List[Dict[str, Any]]:
    """Peak resident memory per particle, 2D, every effect on (``bench
    memory``, each size in a fresh interpreter).

    Parameters
    ----------
    quick : bool
        2000 fluid particles, one step.

    Returns
    -------
    list of dict
    """
    sizes, steps = ([2000], 1) if quick else ([100_000, 1_000_000], 3)
    return [memory.measure(n, steps) for n in sizes]


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``bench all``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("--quick", action="store_true", help="tiny sizes: a smoke test in a few seconds")
    p.add_argument("--threads", type=int, default=2, help="threads of the multi-threaded figures")
    p.add_argument("--output", default=str(DEFAULT_OUTPUT), help="markdown file to write (default docs/benchmarks.md)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Measure every figure and write the page.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (see :func:`add_arguments`).

    Returns
    -------
    int
        Exit code.
    """
    set_num_threads(args.threads)
    commit = _git_commit()  # the code that runs (it may change during a long run)
    res: Dict[str, Any] = {}
    # memory first: a child process starts with its parent's resident size
    # as its ru_maxrss, so it must be spawned before this process holds the
    # larger scenes
    steps = [("memory", lambda: peak_memory(args.quick)), ("peers", lambda: peer_case(args.quick, args.threads)),
             ("paper_2d", lambda: paper_2d(args.quick)), ("impact_3d", lambda: impact_3d(args.quick)),
             ("small", lambda: small_scene(args.quick))]
    for name, fn in steps:
        print(f"bench all: {name} (load {_load()})...", flush=True)
        set_num_threads(args.threads)
        res[name] = fn()
    command = "python -m dropsph bench all" + (" --quick" if args.quick else "")
    if args.threads != 2:
        command += f" --threads {args.threads}"
    text = report(res, command, args.quick, args.threads, commit)
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    p = argparse.ArgumentParser(prog="python -m dropsph.bench.summary")
    add_arguments(p)
    sys.exit(run(p.parse_args()))
