"""A 2D drop impact written as a ParaView time series.

    python examples/drop_impact_vtk.py [OUT_FOLDER]

Open OUT_FOLDER/particles.pvd in ParaView (Point Gaussian, colour by
pressure; Threshold kind = 0 hides the wall).
"""

import sys

import dropsph
from dropsph import analysis, io, scenes


def main(out: str = "out/drop_vtk", resolution: int = 20, t_end_star: float = 1.0) -> None:
    scene = scenes.drop_impact(dim=2, we=483, resolution=resolution)
    sim = dropsph.Simulation(scene)
    m = scene.meta
    series = io.VTKSeries(out)
    series.write(sim)
    t_end = m["impact_time"] + t_end_star * m["time_scale"]
    while sim.time < t_end:
        sim.run(min(t_end, sim.time + 0.05 * m["time_scale"]))
        series.write(sim)
    d_star: float = analysis.spread_factor(sim)
    print(f"{len(series)} frames in {series.pvd_path}; D* = {d_star:.2f} at t* = {t_end_star}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/drop_vtk")
