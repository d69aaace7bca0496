"""The surface-energy model (`surface_tension_model="surface_energy"`,
docs/theory.md §7.7): what it is by construction, and what it was measured
to do (docs/calibration.md §7.2).

By construction its force is the exact gradient of an energy of the
positions: the Rust unit tests in src/physics/surface_tension/energy.rs
check it against central finite differences of the energy (with and
without the short-range repulsion, and beside a wall) and check that a
flat lattice surface costs sigma per area. Here: the pass is the model's
only surface pass, and a free drop's net force vanishes to round-off (the
CSF's does not). Its measured failures are strict xfails.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import dropsph
from dropsph import analysis, scenes

from dropsph.analysis import fit_damped_cosine, mode2_series

SIGMA = 0.0728
# the one configuration measured not to pair over 10 capillary times
# (docs/calibration.md §7.2): Monaghan-style repulsion 0.5, c0 = 40 m/s
HELD = dict(surface_tension_model="surface_energy", tensile_correction=0.5, sound_speed=40.0)


def test_the_model_has_one_pass_and_no_csf_fields():
    sim = dropsph.Simulation(scenes.static_drop(2, 1e-3, 1e-4, surface_tension_model="surface_energy"))
    assert [n for n, _ in sim.passes() if "surface" in n] == ["surface_energy"]
    assert sim.curvatures is None and sim.surface_normals is None and sim.virial_pressures is None


@pytest.mark.parametrize("dim, n", [(2, 10), (3, 5)])
def test_free_drop_conserves_momentum_to_round_off(dim, n):
    """Every force on a free drop is a pair force: the pressure, the
    viscous term and the surface energy's sum_j V_k V_j (g_k + g_j) grad W.
    So the net force is round-off of the force magnitude (CSF: 1.6e-5 of
    it, test_surface_tension_csf.py), after some steps of motion too."""
    sc = scenes.static_drop(dim, 1e-3, 1e-3 / n, **HELD)
    sim = dropsph.Simulation(sc)
    nf = sim.n_fluid
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sim.step(20)
    m = np.asarray(sim.masses)[:nf]
    f = m[:, None] * np.array(sim._engine.cached_rates()[0])[:nf]
    assert np.abs(f).sum() > 0
    assert np.linalg.norm(f.sum(axis=0)) < 1e-12 * np.linalg.norm(f, axis=1).sum()
    p = (m[:, None] * np.asarray(sim.velocities)[:nf]).sum(axis=0)
    scale = (m * np.linalg.norm(np.asarray(sim.velocities)[:nf], axis=1)).sum()
    assert np.linalg.norm(p) < 1e-10 * scale


def _closest_pair_over(sc, t_end, every):
    sim = dropsph.Simulation(sc)
    d = np.inf
    k = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        while sim.time < t_end - 1e-12:
            k += 1
            try:
                sim.run(min(k * every, t_end))
            except (dropsph.StabilityError, dropsph.DivergenceError):
                return 0.0
            d = min(d, sim.diagnostics()["min_pair_distance_dx"])
            if d < 0.4:
                break
    return d


@pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-17: at the automatic c0 (4.8 m/s) the static drop (R/dx = 10, Wendland h = 1.6 dx) pairs "
    "its last two rows at step 36; so it does with shifting=2 (step 54), tensile_correction 0.2-1.0 and c0 20, "
    "40, 80 m/s alone: the energy presses the last row onto the second with sigma/l = 1e4 Pa (docs/calibration.md "
    "§7.2)"))
def test_static_drop_does_not_pair_at_the_automatic_sound_speed():
    sc = scenes.static_drop(2, 1e-3, 1e-4, surface_tension_model="surface_energy")
    tc = sc.meta["capillary_time"]
    assert _closest_pair_over(sc, 10 * tc, 0.05 * tc) > 0.4


@pytest.mark.slow
def test_static_drop_holds_with_repulsion_and_a_stiff_sound_speed():
    """With the repulsion at 0.5 and c0 = 40 m/s the static drop (R/dx = 10)
    does not pair over 10 capillary times (measured 2026-12-17: closest pair
    0.507 dx; 0.50 at R/dx = 8 and 12)."""
    sc = scenes.static_drop(2, 1e-3, 1e-4, **HELD)
    tc = sc.meta["capillary_time"]
    assert _closest_pair_over(sc, 10 * tc, 0.05 * tc) > 0.4


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-17 (repulsion 0.5, c0 = 40 m/s): p_in = 1328, 1334, 1299 Pa at R/dx = 8, 10, 12 "
    "(18.2, 18.3, 17.8 sigma/R): an offset of about 0.13 sigma/l that does not depend on R, so no Laplace "
    "slope (free fit 9.1 sigma, p_inf 660 Pa); docs/calibration.md §7.2"))
def test_laplace_pressure_2d():
    R = 1e-3
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for n in (8, 10, 12):
            sc = scenes.static_drop(2, R, R / n, **HELD)
            sim = dropsph.Simulation(sc)
            tc = sc.meta["capillary_time"]
            ps = []
            for k in range(1, 13):
                sim.run(k * 0.25 * tc)
                if k > 8:
                    ps.append(analysis.mean_interior_pressure(sim))
            rows.append(float(np.mean(ps)))
    p = np.array(rows)
    laplace = SIGMA / R
    assert np.all(np.abs(p / laplace - 1) < 0.10), p / laplace


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=(
    "measured 2026-12-17 (R/dx = 12, repulsion 0.5, c0 = 40 m/s, viscosity_model='monaghan_cleary'): a clean "
    "oscillation (rms 0.5% of A) at omega = 330 against Rayleigh's 661 rad/s, decaying at 84 against 40 1/s: "
    "the relaxed drop's surface energy is 0.22 of 2 pi R sigma (docs/calibration.md §7.2)"))
def test_mode2_period_and_decay():
    R = 1e-3
    sc = scenes.oscillating_drop(2, R, R / 12, viscosity_model="monaghan_cleary", **HELD)
    sim = dropsph.Simulation(sc)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ts, qs = mode2_series(sim, 3)
    w, g, A, phi, c, rms = fit_damped_cosine(ts, qs, sc.meta["omega"], sc.meta["decay_rate"])
    assert rms < 0.1 * abs(A)
    assert w == pytest.approx(sc.meta["omega"], rel=0.10)
    assert g == pytest.approx(sc.meta["decay_rate"], rel=0.30)
