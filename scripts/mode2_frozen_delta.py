"""A trial of fix option 1 of docs/calibration.md §7.1: the mode-2 drop with
the CSF's surface delta n_i.m_i frozen per particle at its t = 0 value.

Not a model (the delta of a particle that changes rows would be wrong): a
test of the mechanism. The engine keeps its own CSF; after every step the
velocity is corrected by dt (a_frozen - a_csf), both forces rebuilt in
numpy from the state (first-order operator splitting; the engine then
evaluates its rates afresh at the corrected state). ``--control`` applies
the same splitting with the unchanged force, to show what the splitting
itself does.

    nice -n 5 python scripts/mode2_frozen_delta.py [--control] [--periods 3]
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

import dropsph
from dropsph import scenes
from dropsph.analysis import fit_damped_cosine, mode2_deformation
from mode2_csf_curl import csf_force


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--control", action="store_true")
    ap.add_argument("--periods", type=float, default=3.0)
    ap.add_argument("--mu", type=float, default=0.01)
    a = ap.parse_args(argv)
    R, sigma = 1e-3, 0.0728
    sc = scenes.oscillating_drop(2, R, R / 12, viscosity=a.mu, viscosity_model="monaghan_cleary", integrator="kdk")
    sim = dropsph.Simulation(sc)
    nf, h, dx, T = sim.n_fluid, sim.smoothing_length, sc.dx, sc.meta["period"]
    m = np.array(sim.masses)[:nf]
    f0 = {}
    csf_force(np.array(sim.positions)[:nf], np.array(sim.densities)[:nf], m, h, dx, sigma, None, f0)
    delta0 = f0["out_delta"]
    ts, qs = [0.0], [mode2_deformation(sim)]
    next_sample = T / 40
    failed = ""
    while sim.time < a.periods * T - 1e-12:
        t0 = sim.time
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", dropsph.StabilityWarning)
                sim.step(1)
        except dropsph.StabilityError as e:
            failed = f"; stopped at t = {sim.time / T:.2f} T: {str(e).split(':')[0]} ({str(e).split(':')[1].strip()})"
            break
        dt = sim.time - t0
        x, rho = np.array(sim.positions)[:nf], np.array(sim.densities)[:nf]
        a_e = csf_force(x, rho, m, h, dx, sigma)[2]
        a_v = a_e if a.control else csf_force(x, rho, m, h, dx, sigma, None, {"delta": delta0})[2]
        sim.set_velocities(np.array(sim.velocities)[:nf] + dt * (a_v - a_e))
        if sim.time >= next_sample - 1e-12:
            ts.append(sim.time)
            qs.append(mode2_deformation(sim))
            next_sample += T / 40
    w, g, A, phi, c, rms = fit_damped_cosine(np.array(ts), np.array(qs), sc.meta["omega"], sc.meta["decay_rate"])
    print(f"{'control' if a.control else 'delta frozen'}, mu {a.mu}: omega {w:.1f} rad/s (Rayleigh "
          f"{sc.meta['omega']:.1f}), decay {g:.2f} 1/s (Lamb {sc.meta['decay_rate']:.1f}), rms/A {rms / abs(A):.3f}, "
          f"{sim.steps} steps, fit over {ts[-1] / T:.2f} T{failed}")


if __name__ == "__main__":
    main()
