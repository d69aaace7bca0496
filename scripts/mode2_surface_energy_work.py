"""Work of the surface-energy force on the 2D mode-2 drop, per half period
(docs/calibration.md §7.2; the idea of scripts/mode2_energy_budget.py).

The force of `surface_tension_model="surface_energy"` is the exact gradient
of E_s (docs/theory.md §7.7), so its work between two states is
E_s(start) - E_s(end), whatever the path. This script recomputes E_s in
numpy from the positions (the same lattice sums for c_ref and l as the
engine), samples it at the zero crossings of the deformation
q = <x^2> - <y^2> (the drop round at both ends, as in the budget), and
gives the work of each half period as its share of the amplitude decay
rate, gamma_s = -W / (2 E dt), E the kinetic energy at the crossing (the
mode's energy there). Negative is energy fed into the oscillation; a force
that is the gradient of a function of the shape alone would give zero.

    nice -n 5 python scripts/mode2_surface_energy_work.py --set sound_speed=40 --set tensile_correction=0.5
    nice -n 5 python scripts/mode2_surface_energy_work.py --relax 5 --set sound_speed=40 --set tensile_correction=0.5

With --relax TAU the drop first relaxes at rest for TAU capillary times
(the ring packing is far from the energy's minimum), then gets the mode-2
flow of `scenes.oscillating_drop` about its centre of mass; the times are
then counted from that moment, and a damped cosine is fitted to q.
"""

from __future__ import annotations

import argparse
import math
import warnings

import numpy as np
from scipy.spatial import cKDTree

import dropsph
from dropsph import scenes
from dropsph.analysis import fit_damped_cosine, mode2_deformation

SIGMA = 0.0728


def wendland_2d(r, h):
    q = r / h
    return np.where(q < 2, 7 / (4 * math.pi * h * h) * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)


def lattice_params(h, dx, eps):
    """c_ref, l and 1/W(dx) of the flat square lattice (as SurfaceEnergyParams::new)."""
    inv_w_dx = 1 / float(wendland_2d(dx, h))
    reach = int(math.ceil(2 * h / dx)) + 1
    i, k = np.meshgrid(np.arange(-reach, reach + 1), np.arange(-reach, reach + 1), indexing="ij")

    def sums(k0, full):
        keep = np.ones_like(i, bool) if full else (k0 + k >= 0)
        r = np.hypot(i, k)[keep] * dx
        w = wendland_2d(r, h)
        f = w * inv_w_dx
        g = 0.2 * w * f**4
        return dx * dx * w.sum(), dx * dx * g[r > 0].sum()

    c_ref = sums(reach, True)[0]
    l = 0.0
    for k0 in range(reach + 1):
        c, d = sums(k0, False)
        s = c_ref - c
        l += dx * s * s * (1 + 4 * eps * d)
    return c_ref, l, inv_w_dx


def surface_energy(x, V, h, c_ref, l, inv_w_dx, eps):
    t = cKDTree(x)
    pairs = t.query_pairs(2 * h, output_type="ndarray")
    r = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    w = wendland_2d(r, h)
    g = 0.2 * w * (w * inv_w_dx) ** 4
    c = V * float(wendland_2d(0.0, h))
    d = np.zeros(len(x))
    for a, b in ((0, 1), (1, 0)):
        np.add.at(c, pairs[:, a], V[pairs[:, b]] * w)
        np.add.at(d, pairs[:, a], V[pairs[:, b]] * g)
    s = c_ref - c
    return SIGMA / l * float((V * s * s * (1 + 4 * eps * d)).sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=12, help="R/dx")
    ap.add_argument("--periods", type=float, default=3.0)
    ap.add_argument("--relax", type=float, default=0.0, help="capillary times at rest first")
    ap.add_argument("--set", action="append", default=[], help="Physics option key=value")
    a = ap.parse_args()
    opts = dict(viscosity_model="monaghan_cleary")
    for kv in a.set:
        k, v = kv.split("=", 1)
        try:
            opts[k] = float(v)
        except ValueError:
            opts[k] = v
    warnings.simplefilter("ignore")
    R = 1e-3
    sc = scenes.oscillating_drop(2, R, R / a.n, surface_tension_model="surface_energy", **opts)
    sim = dropsph.Simulation(sc)
    nf = sim.n_fluid
    h = sim.smoothing_length
    eps = float(opts.get("tensile_correction", 0.0))
    c_ref, l, inv_w_dx = lattice_params(h, R / a.n, eps)
    V = np.asarray(sim.masses)[:nf] / 1000.0
    T = sc.meta["period"]
    steps_per_period = 400
    t0 = 0.0
    if a.relax > 0:
        v_mode = np.asarray(sim.velocities)[:nf].copy()
        sim.set_velocities(np.zeros_like(v_mode))
        sim.run(a.relax * math.sqrt(1000.0 * R**3 / SIGMA))
        x = np.asarray(sim.positions)[:nf]
        xc = x - (V[:, None] * x).sum(axis=0) / V.sum()
        V0 = sc.meta["amplitude"]
        sim.set_velocities(np.stack([V0 * xc[:, 0] / R, -V0 * xc[:, 1] / R], axis=1))
        t0 = sim.time
        print(f"relaxed for {a.relax} tau_cap: E_s = {surface_energy(x, V, h, c_ref, l, inv_w_dx, eps) * 1e6:.2f} uJ/m "
              f"({surface_energy(x, V, h, c_ref, l, inv_w_dx, eps) / (2 * math.pi * R * SIGMA):.3f} of 2 pi R sigma), "
              f"closest pair {sim.diagnostics()['min_pair_distance_dx']:.3f} dx")

    def state():
        x = np.asarray(sim.positions)[:nf]
        return mode2_deformation(sim), surface_energy(x, V, h, c_ref, l, inv_w_dx, eps), sim.kinetic_energy(), sim.time - t0

    prev = state()
    crossings, series = [], [prev]
    dmin = math.inf
    for k in range(1, int(a.periods * steps_per_period) + 1):
        sim.run(t0 + k * T / steps_per_period)
        cur = state()
        series.append(cur)
        dmin = min(dmin, sim.diagnostics()["min_pair_distance_dx"])
        if prev[0] * cur[0] < 0:
            crossings.append(cur)
        prev = cur
    ts = np.array([s[3] for s in series])
    qs = np.array([s[0] for s in series])
    w, g, A, phi, c, rms = fit_damped_cosine(ts, qs, sc.meta["omega"], sc.meta["decay_rate"])
    print(f"fit: omega {w:.1f} vs {sc.meta['omega']:.1f} rad/s, decay {g:.1f} vs {sc.meta['decay_rate']:.1f} 1/s, "
          f"rms {rms / abs(A):.3f} A; closest pair {dmin:.3f} dx")
    print(f"c_ref {c_ref:.5f}, l {l / (R / a.n):.4f} dx, options {opts}")
    print("crossing t/T, E_s (uJ/m), KE (uJ/m)")
    for q, e, ke, t in crossings:
        print(f"  {t / T:.3f}  {e * 1e6:.4f}  {ke * 1e6:.4f}")
    for (q1, e1, k1, t1), (q2, e2, k2, t2) in zip(crossings, crossings[1:]):
        work = e1 - e2
        ke = 0.5 * (k1 + k2)
        print(f"half period {t1 / T:.2f}-{t2 / T:.2f} T: surface work {work * 1e6:+.4f} uJ/m, "
              f"share of the decay {-work / (2 * ke * (t2 - t1)):+.2f} 1/s, "
              f"measured decay {math.log(k1 / k2) / (2 * (t2 - t1)):+.2f} 1/s")


if __name__ == "__main__":
    main()
