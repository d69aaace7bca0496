"""Particle-steps per second of the 2D dam break, by size and thread count."""

from __future__ import annotations

import argparse
import math
import platform
import time
from typing import Dict, List

from .. import Physics, Simulation, scenes, set_num_threads


def dam_break_scene(n_fluid: int, formulation: str = "classic", integrator: str = "midpoint"):
    """PySPH-like dam break (column 1 x 2 m in a 4 m tank, Wendland C2, h = 1.3 dx)
    with about ``n_fluid`` fluid particles.

    Parameters
    ----------
    n_fluid : int
        Approximate number of fluid particles (sets dx).
    formulation : {"classic", "riemann"}
        Fluid formulation.
    integrator : {"midpoint", "kdk", "pec"}
        Time integrator.

    Returns
    -------
    Scene
    """
    dx = math.sqrt(2.0 / n_fluid)
    phys = Physics(formulation=formulation, integrator=integrator, sound_speed=10 * math.sqrt(2 * 9.81 * 2.0),
                   artificial_viscosity=0.1 if formulation == "classic" else None, tensile_correction=0.2)
    return scenes.dam_break(column_width=1.0, column_height=2.0, tank_length=4.0, dx=dx, kernel="wendland",
                            physics=phys)


def measure(n_fluid: int, threads: int, steps: int, formulation: str, integrator: str) -> Dict[str, float]:
    """Time ``steps`` steps of the dam break after a 3-step warm-up.

    Parameters
    ----------
    n_fluid : int
        Approximate fluid particles.
    threads : int
        Worker threads.
    steps : int
        Timed steps.
    formulation, integrator : str
        As :func:`dam_break_scene`.

    Returns
    -------
    dict
        Sizes, ``seconds`` (wall) and ``particle_steps_per_s``.
    """
    set_num_threads(threads)
    sim = Simulation(dam_break_scene(n_fluid, formulation, integrator))
    sim.step(3)  # warm-up: first list build, page faults
    t0 = time.perf_counter()
    sim.step(steps)
    wall = time.perf_counter() - t0
    return dict(n_fluid=sim.n_fluid, n_particles=sim.n_particles, threads=threads, steps=steps, seconds=wall,
                particle_steps_per_s=sim.n_fluid * steps / wall)


def add_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``bench throughput``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The sub-command's parser.
    """
    p.add_argument("--sizes", type=int, nargs="+", default=[10_000, 100_000, 1_000_000], help="particle counts")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2], dest="thread_counts",
                   help="thread counts, each size run with each")
    p.add_argument("--steps", type=int, default=0, help="steps per size (default: about 2e7 particle-steps)")
    p.add_argument("--formulation", default="classic", choices=["classic", "riemann"], help="SPH formulation")
    p.add_argument("--integrator", default="pec", choices=["pec", "midpoint", "kdk"], help="time integrator")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``bench throughput`` and print the table.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments (see :func:`add_arguments`).

    Returns
    -------
    int
        Exit code.
    """
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}")
    print(f"2D dam break, {args.formulation}, {args.integrator}, Wendland C2, h = 1.3 dx (fluid particle-steps/s)")
    rows: List[Dict[str, float]] = []
    for n in args.sizes:
        base = None
        for t in args.thread_counts:
            steps = args.steps or max(5, int(2e7 / n))
            r = measure(n, t, steps, args.formulation, args.integrator)
            rows.append(r)
            base = base or r["particle_steps_per_s"]
            print(f"  n_fluid={r['n_fluid']:>8d}  threads={t}  steps={steps:>5d}  {r['seconds']:7.2f} s  "
                  f"{r['particle_steps_per_s'] / 1e6:6.2f} M particle-steps/s  speed-up {r['particle_steps_per_s'] / base:4.2f}")
    return 0
