"""Cost of each surface-tension model: particle-steps per second and the
share of the step its passes take, on a 2D and a 3D static drop.

    python scripts/surface_tension_cost.py [--steps 400]

Prints one row per (dimension, model, kernel, h/dx). Timings come from
``sim.timings()`` in one run per row, side by side; the machine is shared,
so read the ratios, not the absolute rates.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import dropsph
from dropsph import scenes

CASES = [
    (2, 15, 5e-5, "csf", "wendland", 1.6),
    (2, 15, 5e-5, "iif_paper", "wendland", 1.6),
    (2, 15, 5e-5, "csf", "cubic", 1.3),
    (2, 15, 5e-5, "iif_paper", "cubic", 1.3),
    (3, 8, 1e-4, "csf", "wendland", 1.6),
    (3, 8, 1e-4, "iif_paper", "cubic", 1.3),
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=400)
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}, threads {dropsph.get_num_threads()}")
    print("| dim | model | kernel, h/dx | particles | particle-steps/s | surface-tension share |")
    print("|---|---|---|---|---|---|")
    for dim, n, dx, model, kernel, ratio in CASES:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sim = dropsph.Simulation(scenes.static_drop(dim, n * dx, dx, surface_tension_model=model,
                                                        kernel=kernel, smoothing_ratio=ratio))
            sim.step(20)
            sim.reset_timings()
            t0 = time.perf_counter()
            sim.step(args.steps)
            wall = time.perf_counter() - t0
        tim = sim.timings()
        total = sum(sec for sec, _ in tim.values())
        st = sum(sec for k, (sec, _) in tim.items() if k.startswith("surface"))
        print(f"| {dim} | {model} | {kernel}, {ratio} | {sim.n_fluid} | {sim.n_fluid * args.steps / wall:.3g} "
              f"| {st / total:.1%} |")


if __name__ == "__main__":
    main()
