"""The surface-energy model (docs/theory.md §7.7) on the 2D static and
mode-2 drops, one configuration per call (docs/calibration.md §7.2).

    python scripts/surface_energy_trials.py static --n 10 --set shifting=2.0
    python scripts/surface_energy_trials.py mode2 --n 12 --set tensile_correction=0.3

Prints, for the static drop (R = 1 mm, 10 tau_cap), the closest pair
distance (in dx, smallest over samples every 0.05 tau_cap) and the first
time it fell below 0.4 dx, and the interior pressure over the last three
capillary times against sigma/R; for the mode-2 drop (R = 1 mm, 3 periods,
viscosity_model="monaghan_cleary") the same pairing numbers and the
damped-cosine fit against Rayleigh and Lamb. Pass --set key=value for any
Physics option (numbers are parsed as float).
"""

from __future__ import annotations

import argparse
import math
import warnings

import numpy as np

import dropsph
from dropsph import analysis, scenes
from dropsph.analysis import fit_damped_cosine, mode2_deformation


def _options(pairs):
    out = {}
    for kv in pairs:
        k, v = kv.split("=", 1)
        try:
            out[k] = float(v)
        except ValueError:
            out[k] = v
    return out


def _closest(sim):
    return sim.diagnostics()["min_pair_distance_dx"]


def static(n, opts, tau_end=10.0):
    R = 1e-3
    sc = scenes.static_drop(2, R, R / n, surface_tension_model="surface_energy", **opts)
    sim = dropsph.Simulation(sc)
    tc = sc.meta["capillary_time"]
    dmin, t_pair, ps = math.inf, None, []
    k = 0
    while sim.time < tau_end * tc - 1e-12:
        k += 1
        try:
            sim.run(min(k * 0.05 * tc, tau_end * tc))
        except Exception as e:  # a blown-up drop ends the run
            print(f"  stopped at {sim.time / tc:.2f} tau_cap: {e}")
            break
        d = _closest(sim)
        dmin = min(dmin, d)
        if d < 0.4 and t_pair is None:
            t_pair = sim.time / tc
        if d < 0.2:  # paired: nothing more to learn from this run
            break
        if sim.time >= (tau_end - 3.0) * tc - 1e-12:
            ps.append(analysis.mean_interior_pressure(sim))
    lap = sc.meta["laplace"]
    p = float(np.mean(ps)) if ps else float("nan")
    print(f"static R/dx={n} {opts}: c0 {sim.sound_speed:.2f} m/s, closest pair {dmin:.3f} dx, "
          f"paired at {t_pair if t_pair is None else round(t_pair, 2)} tau_cap, p_in {p:.1f} Pa = {p / lap:.3f} sigma/R, "
          f"steps {sim.steps}")
    return p, R


def mode2(n, opts, periods=3.0):
    R = 1e-3
    opts = dict(dict(viscosity_model="monaghan_cleary"), **opts)
    sc = scenes.oscillating_drop(2, R, R / n, surface_tension_model="surface_energy", **opts)
    sim = dropsph.Simulation(sc)
    T = sc.meta["period"]
    ts, qs = [sim.time], [mode2_deformation(sim)]
    dmin, t_pair = math.inf, None
    for k in range(1, int(periods * 40) + 1):
        try:
            sim.run(k * T / 40)
        except Exception as e:
            print(f"  stopped at {sim.time / T:.2f} T: {e}")
            break
        ts.append(sim.time)
        qs.append(mode2_deformation(sim))
        d = _closest(sim)
        dmin = min(dmin, d)
        if d < 0.4 and t_pair is None:
            t_pair = sim.time / T
        if d < 0.2:
            break
    w, g, A, phi, c, rms = fit_damped_cosine(np.array(ts), np.array(qs), sc.meta["omega"], sc.meta["decay_rate"])
    print(f"mode2 R/dx={n} {opts}: c0 {sim.sound_speed:.2f} m/s, closest pair {dmin:.3f} dx, paired at "
          f"{t_pair if t_pair is None else round(t_pair, 2)} T; omega {w:.1f} vs {sc.meta['omega']:.1f} rad/s "
          f"({(sc.meta['omega'] / w - 1) * 100:+.1f}% period), decay {g:.1f} vs {sc.meta['decay_rate']:.1f} 1/s, "
          f"rms {rms / abs(A):.3f} A")
    return w, g


def lattice_tension(ratio=1.6, rows=12):
    """The flat lattice surface (2D, Wendland, h = ratio dx, no repulsion):
    energy per area (1 by the choice of l) and the surface stress
    d(E/A0)/de for a tangential stretch (1 + e) of the fixed particles, at
    constant area (rows 1/(1 + e) apart) and with the rows held, in units of
    sigma. A liquid surface has the stress sigma."""
    dx = 1.0
    h = ratio * dx

    def W(r):
        q = r / h
        return np.where(q < 2, 7 / (4 * math.pi * h * h) * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)

    i = np.arange(-20, 21)
    X, Y = np.meshgrid(i * dx, i * dx)
    c_ref = dx * dx * W(np.hypot(X, Y)).sum()

    def energy(e, keep_area):
        dxt = dx * (1 + e)
        dxn = dx / (1 + e) if keep_area else dx
        ys = -(np.arange(rows) + 0.5) * dxn
        X, Y = np.meshgrid(i * dxt, ys, indexing="ij")
        c = np.array([dx * dx * W(np.hypot(X, Y - y)).sum() for y in ys])
        return dx * dx * ((c_ref - c) ** 2).sum()

    l = energy(0.0, True) / dx
    de = 1e-4
    for keep_area in (True, False):
        stress = (energy(de, keep_area) - energy(-de, keep_area)) / (2 * de) / dx / l
        print(f"lattice h = {ratio} dx, stretch {'at constant area' if keep_area else 'with the rows held'}: "
              f"energy per area 1.000 sigma, surface stress {stress:.3f} sigma")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case", choices=["static", "mode2", "laplace", "lattice"])
    ap.add_argument("--n", type=int, default=10, help="R/dx")
    ap.add_argument("--tau", type=float, default=10.0, help="static: capillary times")
    ap.add_argument("--periods", type=float, default=3.0)
    ap.add_argument("--set", action="append", default=[], help="Physics option key=value")
    a = ap.parse_args()
    opts = _options(a.set)
    warnings.simplefilter("ignore")
    if a.case == "lattice":
        lattice_tension()
    elif a.case == "static":
        static(a.n, opts, a.tau)
    elif a.case == "mode2":
        mode2(a.n, opts, a.periods)
    else:
        rows = [static(n, opts, a.tau) for n in (8, 10, 12)]
        p = np.array([r[0] for r in rows])
        x = np.array([1 / (r[1]) for r in rows])
        slope, p_inf = np.polyfit(x, p, 1)
        through = float(x @ p / (x @ x))
        print(f"laplace: free fit slope {slope / 0.0728:.3f} sigma (p_inf {p_inf:.1f} Pa), "
              f"through the origin {through / 0.0728:.3f} sigma")


if __name__ == "__main__":
    main()
