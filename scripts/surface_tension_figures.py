"""The surface-tension figure of the README: each model against Laplace,
Rayleigh and a low-We impact.

    python scripts/surface_tension_figures.py [--out docs/figures/surface_tension.png]

Panels: (a) interior pressure of static drops against k sigma / R (2D and
3D); (b) the mode-2 deformation of a 2D drop against Rayleigh's damped
cosine; (c) the spread factor of a We 10 impact on a 160 deg wall. Takes
about three minutes on two cores.
"""

from __future__ import annotations

import argparse
import math
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dropsph  # noqa: E402
from dropsph import analysis, scenes  # noqa: E402

SIGMA = 0.0728
IIF = dict(surface_tension_model="iif_paper", kernel="cubic", smoothing_ratio=1.3)


def interior_pressure(dim, n, dx, t_end=3.0, **kw):
    sc = scenes.static_drop(dim, n * dx, dx, **kw)
    sim = dropsph.Simulation(sc)
    tc = sc.meta["capillary_time"]
    ps = []
    for k in range(1, int(4 * t_end) + 1):
        sim.run(k * 0.25 * tc)
        if sim.time >= (t_end - 1.0) * tc - 1e-12:
            ps.append(analysis.mean_interior_pressure(sim, include_virial=True))
    return float(np.mean(ps))


def mode2(n, periods=3, **kw):
    sc = scenes.oscillating_drop(2, 1e-3, 1e-3 / n, **kw)
    sim = dropsph.Simulation(sc)
    ts, qs = analysis.mode2_series(sim, periods)
    return sc.meta, np.array(ts), np.array(qs)


def impact(theta, t_end, sound_speed, **kw):
    sc = scenes.drop_impact(we=10, resolution=20, contact_angle=theta, sound_speed=sound_speed, **kw)
    sim = dropsph.Simulation(sc)
    ti, ts, dx, D = sc.meta["impact_time"], sc.meta["time_scale"], sc.dx, sc.meta["diameter"]
    nf, h = sim.n_fluid, sim.smoothing_length
    out = []
    for k in range(1, int(2 * t_end) + 1):
        try:
            sim.run(ti + 0.5 * k * ts)
        except (dropsph.StabilityError, dropsph.DivergenceError) as exc:
            return np.array(out), f"stopped at t* = {(sim.time - ti) / ts:.2f}: {str(exc).split(':')[0]}"
        x = np.asarray(sim.positions)[:nf]
        labels = analysis.fluid_clusters(x, 2 * h)
        main = (np.bincount(labels) >= 0.1 * nf)[labels]
        band = main & (x[:, -1] < 1.5 * dx)
        out.append((0.5 * k, (x[band, 0].max() - x[band, 0].min() + dx) / D if band.any() else 0.0))
    return np.array(out), None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/figures/surface_tension.png")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))

    # (a) Laplace
    for dim, radii, dx, marker in ((2, (8, 11, 15), 5e-5, "o"), (3, (6, 8, 10), 1e-4, "s")):
        k = 1 if dim == 2 else 2
        x = [k * SIGMA / (n * dx) for n in radii]
        ax[0].plot(x, [interior_pressure(dim, n, dx) for n in radii], marker, color="C0",
                   label=f"CSF {dim}D")
        if dim == 2:
            ax[0].plot(x, [interior_pressure(dim, n, dx, **IIF) for n in radii], marker, color="C3",
                       label="IIF 2D (p_EOS + p_vir)")
    xs = np.linspace(0, 400, 2)
    ax[0].plot(xs, xs, "k--", lw=1, label="Laplace")
    ax[0].set(xlabel="k sigma / R (Pa)", ylabel="interior pressure (Pa)", title="(a) Laplace pressure")
    ax[0].legend(fontsize=8)

    # (b) mode-2 oscillation
    for kw, colour, name in ((dict(), "C0", "CSF"), (IIF, "C3", "IIF")):
        meta, t, q = mode2(12, **kw)
        ax[1].plot(t / meta["period"], q / q.max(), color=colour, label=name)
    tt = np.linspace(0, 3, 300)
    ax[1].plot(tt, np.exp(-meta["decay_rate"] * tt * meta["period"]) * np.sin(2 * math.pi * tt) /
               np.exp(-meta["decay_rate"] * 0.25 * meta["period"]), "k--", lw=1, label="Rayleigh, 4 nu/R^2")
    ax[1].set(xlabel="t / T_Rayleigh", ylabel="deformation (normalised)", title="(b) mode-2 drop, R/dx = 12")
    ax[1].legend(fontsize=8)

    # (c) low-We impact on a superhydrophobic wall
    # c0 from docs/theory.md §3: 10 U and the capillary term give 4 m/s for
    # CSF (10 m/s used); the IIF's bulk pressure needs 21 m/s (25 m/s used)
    for kw, colour, name in ((dict(surface_tension_model="csf", shifting=2.0, sound_speed=10.0), "C0",
                              "CSF + shifting, c0 = 10 m/s"),
                             (dict(sound_speed=25.0), "C3", "IIF, c0 = 25 m/s")):
        s, stop = impact(160.0, 10.0, **kw)
        ax[2].plot(s[:, 0], s[:, 1], "o-", ms=3, color=colour, label=name + (f" ({stop})" if stop else ""))
    ax[2].set(xlabel="t*", ylabel="D*", title="(c) We 10 on a 160 deg wall, D/dx = 20")
    ax[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
