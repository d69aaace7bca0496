"""Time to solution against PySPH on PySPH's own 2D dam break.

PySPH 1.0b2 is installed on first use into a private virtual environment
(it is not a dependency of dropsph and this is never run in CI). Both codes
run the same case: column 1 m x 2 m in a 4 m tank, classic WCSPH with
Monaghan viscosity, Wendland C2 kernel with support 2h, h = 1.3 dx,
m = rho0 dx^2, to the same physical end time (PySPH's, after its steps).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

from .. import Simulation, set_num_threads
from .throughput import dam_break_scene

VENV = Path(os.environ.get("DROPSPH_PEER_VENV", Path.home() / ".cache" / "dropsph" / "pysph-venv"))


def _peer_script() -> Path:
    """PySPH's side of the benchmark, shipped with the package as a plain
    file (``dropsph/bench/peer_scripts/pysph_dam_break.py``; it is run by
    PySPH's interpreter, never imported by dropsph)."""
    script = Path(__file__).resolve().parent / "peer_scripts" / "pysph_dam_break.py"
    if not script.exists():
        raise FileNotFoundError(f"{script}: the PySPH peer script is missing from this installation")
    return script


def ensure_pysph() -> Path:
    """Install PySPH 1.0b2 into a private venv (once) and return its python.

    Returns
    -------
    pathlib.Path
    """
    py = VENV / "bin" / "python"
    if not py.exists():
        print(f"installing PySPH 1.0b2 into {VENV} (one-off, a few minutes)...", flush=True)
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "--pre", "pysph==1.0b2"], check=True)
    return py


def run_pysph(py: Path, dx: float, steps: int, threads: int) -> dict:
    """Run PySPH's dam break and parse its ``BENCH`` line.

    Parameters
    ----------
    py : pathlib.Path
        Python of the PySPH venv.
    dx : float
        Particle spacing in m.
    steps : int
        PySPH steps.
    threads : int
        OpenMP threads (1: serial).

    Returns
    -------
    dict
        The ``key=value`` pairs of the line (strings), e.g. ``solve_s``, ``t_end``.
    """
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), HOME=str(VENV.parent / "pysph-home"))
    cmd = [str(py), str(_peer_script()), "--dx", str(dx), "--max-steps", str(steps), "--disable-output", "-q",
           "-d", str(VENV.parent / "pysph-run")]
    if threads > 1:
        cmd.append("--openmp")
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    line = next(ln for ln in out.splitlines() if ln.startswith("BENCH"))
    return {k: v for k, v in re.findall(r"(\w+)=(\S+)", line)}


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``bench peers``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("--dx", type=float, default=0.0125, help="particle spacing in m of both codes")
    p.add_argument("--steps", type=int, default=1000, help="PySPH steps (sets the end time)")
    p.add_argument("--threads", type=int, default=2, help="threads of each code")
    p.add_argument("--integrator", default="pec", choices=["pec", "midpoint", "kdk"],
                   help="pec: one evaluation per step, like PySPH's PEC (default)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``bench peers``: PySPH and dropsph to the same end time.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (see :func:`add_arguments`).

    Returns
    -------
    int
        Exit code.
    """
    py = ensure_pysph()
    run_pysph(py, args.dx, 10, args.threads)  # compiles PySPH's generated code once
    # best of two timed runs (the first may still pay one-off costs)
    peer = min((run_pysph(py, args.dx, args.steps, args.threads) for _ in range(2)),
               key=lambda r: float(r["solve_s"]))
    t_end = float(peer["t_end"])
    peer_s = float(peer["solve_s"])
    set_num_threads(args.threads)
    n_fluid = int(round(2.0 / args.dx**2))
    sim = Simulation(dam_break_scene(n_fluid, "classic", args.integrator))
    t0 = time.perf_counter()
    sim.run(t_end)
    ours = time.perf_counter() - t0
    print(f"peer case: 2D dam break, dx = {args.dx}, t_end = {t_end:.4g} s, {args.threads} thread(s)")
    print(f"  PySPH 1.0b2 : {peer_s:8.2f} s  ({peer['steps']} steps, {peer['npart']} particles, "
          f"{float(peer['particle_steps_per_s']) / 1e6:.2f} M particle-steps/s)")
    print(f"  dropsph     : {ours:8.2f} s  ({sim.steps} steps, {sim.n_particles} particles, "
          f"{sim.n_particles * sim.steps / ours / 1e6:.2f} M particle-steps/s, {args.integrator})")
    print(f"  time-to-solution ratio PySPH/dropsph = {peer_s / ours:.2f}")
    return 0
