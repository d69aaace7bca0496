"""Quick start: a coarse 2D dam break, its front against Martin & Moyce.

    python examples/quickstart.py
"""

import math

import numpy as np

import dropsph
from dropsph import analysis, scenes


def main() -> None:
    a = 0.05715
    sim = dropsph.Simulation(scenes.dam_break(dx=a / 10))
    t_scale = math.sqrt(a / (2 * 9.81))
    for T, Z in scenes.MARTIN_MOYCE:
        sim.run(float(T) * t_scale)
        z = analysis.front_position(sim) / a
        print(f"T = {T:.3f}  Z = {z:.3f}  (Martin & Moyce {Z:.3f})")
    positions: np.ndarray = sim.positions
    print(f"{sim.steps} steps, {positions.shape[0]} particles, passes: {[p for p, _ in sim.passes()]}")


if __name__ == "__main__":
    main()
