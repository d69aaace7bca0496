"""Hard cases stay stable, or fail with a named error at the last
good state; never a silent NaN."""

import math
import warnings

import numpy as np
import pytest

import dropsph
from dropsph import Physics, Scene, Simulation, analysis, scenes


def _finite(sim):
    return all(np.all(np.isfinite(a)) for a in (sim.positions, sim.velocities, sim.densities, sim.pressures))


def _run_impact(we=None, speed=None, t_star=3.0, resolution=16, **phys):
    sigma, rho, D = 0.0728, 1000.0, 4.2e-3
    if speed is not None:
        we = rho * speed**2 * D / sigma
    sc = scenes.drop_impact(we=we, resolution=resolution, relax_time=2e-4, **phys)
    sim = Simulation(sc)
    m = sc.meta
    masses = np.array(sim.masses)
    e0 = sim.total_energy() if phys.get("energy") else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dropsph.StabilityWarning)
        sim.run(m["impact_time"] + t_star * m["time_scale"])
    return sim, masses, e0


@pytest.mark.parametrize("case", [dict(we=2000.0), dict(speed=10.0)], ids=["we2000", "10m/s"])
def test_fast_impacts_stay_finite_and_conserve_mass(case):
    # the drop-impact defaults, gradient correction included
    sim, masses, e0 = _run_impact(t_star=1.0, energy=True, **case)
    assert _finite(sim)
    assert np.array_equal(sim.masses, masses)  # mass bitwise constant
    fl = sim.fluid()
    # penetration guard would have raised; check no fluid below the wall surface by dx/2 too
    assert np.asarray(sim.positions)[fl][:, 1].min() > -0.5 * sim.scene.dx
    # energy (kinetic + internal + gravitational + IIF) must not grow beyond
    # its start (gravity's work is inside it as the potential): every
    # dissipative term moves energy into e or destroys it. 0.5% of the
    # impact kinetic energy allows for XSPH and Shepard, which are not
    # exactly conservative (docs/theory.md §5.3); measured +0.15% (We 2000) and
    # +0.10% (10 m/s). Before the artificial pressure's work was counted in
    # e, these gained +15% and +12%.
    ke0 = 0.5 * float(np.sum(masses[fl])) * sim.scene.meta["speed"] ** 2
    assert sim.total_energy() <= e0 + 0.005 * ke0, (sim.total_energy() - e0) / ke0


@pytest.mark.slow
@pytest.mark.parametrize("case", [dict(we=2000.0), dict(speed=10.0)], ids=["we2000", "10m/s"])
def test_fast_impacts_to_t3_long(case):
    """The issue's hard case in full: to t* = 3 at D/dx = 40 with the
    defaults: finite, mass exact, no fluid through the wall."""
    sim, masses, e0 = _run_impact(t_star=3.0, resolution=40, energy=True, **case)
    assert _finite(sim) and np.array_equal(sim.masses, masses)
    fl = sim.fluid()
    assert np.asarray(sim.positions)[fl][:, 1].min() > -0.5 * sim.scene.dx


def _energy_cell(res, name):
    # measured with the defaults (XSPH 0.3, the pec integrator), energy change
    # at t* = 3 in % of the impact kinetic energy (docs/validation.md); the
    # cells that hold: +0.21/+0.06 (D/dx 16), +0.87/+0.29 (24), +0.80 (40, 10 m/s)
    gains = {(40, "we2000"): "+2.37", (60, "we2000"): "+4.08", (60, "10m/s"): "+1.57"}
    marks = [] if res == 16 else [pytest.mark.slow]
    if (res, name) in gains:
        marks.append(pytest.mark.xfail(strict=True, reason=(
            f"measured: {gains[res, name]}% at D/dx {res}; XSPH moves particles off their velocity, so the IIF pair "
            "potential changes without the matching work; without XSPH every cell holds within 0.3% but the contact "
            "band opens and We 760 falls behind We 483 at t* = 1 (docs/validation.md)")))
    return marks


_ENERGY_GRID = [pytest.param(res, case, id=f"D/dx{res}-{name}", marks=_energy_cell(res, name))
                for res in (16, 24, 40, 60) for name, case in (("we2000", dict(we=2000.0)), ("10m/s", dict(speed=10.0)))]


@pytest.mark.parametrize("resolution, case", _ENERGY_GRID)
def test_fast_impacts_hold_their_energy_with_the_defaults(resolution, case):
    """docs/theory.md §11.8: with the drop-impact defaults the total energy
    (kinetic + internal + gravitational + IIF) at t* = 3 stays within 1% of
    the impact kinetic energy."""
    sim, masses, e0 = _run_impact(t_star=3.0, resolution=resolution, energy=True, **case)
    fl = sim.fluid()
    ke0 = 0.5 * float(np.sum(masses[fl])) * sim.scene.meta["speed"] ** 2
    assert abs(sim.total_energy() - e0) <= 0.01 * ke0, (sim.total_energy() - e0) / ke0


@pytest.mark.slow
@pytest.mark.parametrize("case", [dict(we=2000.0), dict(speed=10.0)], ids=["we2000", "10m/s"])
def test_fast_impacts_to_t3_hold_their_energy_without_xsph(case):
    """Energy to t* = 3 at D/dx = 40 with the defaults except XSPH (docs/theory.md
    §11.8 states energy conservation for epsilon = 0): within 1% of the
    impact kinetic energy (measured -0.05% at We 2000, +0.10% at 10 m/s)."""
    sim, masses, e0 = _run_impact(t_star=3.0, resolution=40, energy=True, xsph=0.0, **case)
    fl = sim.fluid()
    ke0 = 0.5 * float(np.sum(masses[fl])) * sim.scene.meta["speed"] ** 2
    assert abs(sim.total_energy() - e0) <= 0.01 * ke0, (sim.total_energy() - e0) / ke0


def _peer_dam_break(dx, physics):
    # PySPH's stock case: 1 m x 2 m column in a 4 m tank, its Wendland C2
    # kernel with h = 1.3 dx
    return scenes.dam_break(column_width=1.0, column_height=2.0, tank_length=4.0, dx=dx, kernel="wendland",
                            physics=physics.replace(sound_speed=10 * math.sqrt(2 * 9.81 * 2.0)))


def _peer_physics(preset, **extra):
    # "default": the dam-break builder's own physics (Riemann-SPH with the
    # limiter, artificial pressure 0.2); "classic": the preset, with the same
    # artificial pressure
    if preset == "default":
        return Physics(formulation="riemann", tensile_correction=0.2, **extra)
    return Physics.preset("classic", tensile_correction=0.2, **extra)


def _assert_peer_case_held(sim, dt0):
    assert sim.time >= 1.0 and _finite(sim)
    fl = sim.fluid()
    x = np.asarray(sim.positions)[fl]
    dx = sim.scene.dx
    # no leak: every fluid particle inside the tank's wall surfaces (x = 0,
    # x = 4 m, y = 0) to within the penetration guard's dx/2
    assert x[:, 1].min() > -0.5 * dx and x[:, 0].min() > -0.5 * dx, (x[:, 0].min() / dx, x[:, 1].min() / dx)
    assert x[:, 0].max() < 4.0 + 0.5 * dx, (x[:, 0].max() - 4.0) / dx
    assert sim.dt > 0.1 * dt0  # no collapse of the time step (PySPH's fell a hundredfold)


@pytest.mark.parametrize("preset", ["default", "classic"])
def test_peer_failure_case_runs_to_one_second(preset):
    # PySPH 1.0b2 blows up near t = 0.49 s at dx = 0.0125; coarse
    # version (dx = 0.05 m, 800 fluid particles) here, the full resolution
    # under the slow marker
    sim = Simulation(_peer_dam_break(0.05, _peer_physics(preset)))
    dt0 = sim.dt
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dropsph.StabilityWarning)
        sim.run(1.0)
    _assert_peer_case_held(sim, dt0)


@pytest.mark.slow
@pytest.mark.parametrize("preset", ["default", "classic"])
def test_peer_failure_case_full_resolution(preset):
    """PySPH's resolution dx = 0.0125 m (12 800 fluid particles, about 17 000
    steps to 1 s). This violent case needs particle shifting (A = 2) on top
    of the artificial pressure, for both formulations: without it the
    free-surface particles at the top of the column (Riemann, step ~4800) or
    in the run-up on the right wall (classic, step ~13 000) pair up closer
    than 0.1 dx and the clumping guard stops the run by name (measured
    2026-12-15, docs/validation.md)."""
    sim = Simulation(_peer_dam_break(0.0125, _peer_physics(preset, shifting=2.0)))
    dt0 = sim.dt
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dropsph.StabilityWarning)
        sim.run(1.0)
    _assert_peer_case_held(sim, dt0)


def test_isolated_particle_flies_ballistically():
    # a blob and one particle far away: the loner has no neighbours, so it
    # must follow x0 + v0 t + g t^2 / 2 exactly (both integrators are exact
    # for constant acceleration) without NaN
    dx = 0.01
    blob = scenes.lattice_block([0, 0], [0.05, 0.05], dx)
    loner = np.array([[1.0, 1.0]])
    x = np.vstack([blob, loner])
    v = np.zeros_like(x)
    v[-1] = [0.3, 0.5]
    sc = Scene(2, dx, x, fluid_velocities=v, physics=Physics.preset("default", sound_speed=10.0))
    sim = Simulation(sc)
    sim.step(200)
    t = sim.time
    expect = np.array([1.0 + 0.3 * t, 1.0 + 0.5 * t - 0.5 * 9.81 * t * t])
    assert np.allclose(sim.positions[len(blob)], expect, rtol=0, atol=1e-12)
    assert _finite(sim)
    assert sim.diagnostics()["gradient_correction_blended"] >= 1  # the loner's L is the identity


def test_particle_exactly_on_a_cell_edge():
    dx = 0.01
    x = scenes.lattice_block([0, 0], [0.06, 0.06], dx)
    h = 1.3 * dx
    # the neighbour cells have size 2h * 1.15 (support plus Verlet skin) from
    # the domain corner at min(x) - h: put particles exactly on cell edges
    cell = 2 * h * 1.15
    x[3] = [x[:, 0].min() - h + 2 * cell, x[3, 1]]
    x[7] = [x[7, 0], x[:, 1].min() - h + 2 * cell]
    sim = Simulation(Scene(2, dx, x, physics=Physics.preset("default", sound_speed=10.0, gravity=(0.0, 0.0))))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dropsph.StabilityWarning)
        sim.step(20)
    assert _finite(sim)


def test_near_coincident_pair_raises_named_clumping_error_not_nan():
    # two particles 1e-8 h apart: the pair is skipped (no 1/r blow-up), and
    # since nothing can separate them the clumping guard names them
    dx = 0.01
    x = scenes.lattice_block([0, 0], [0.06, 0.06], dx)
    x = np.vstack([x, x[10] + [1e-8 * 1.3 * dx, 0.0]])
    sim = Simulation(Scene(2, dx, x, physics=Physics(sound_speed=10.0, gravity=(0.0, 0.0))))
    before = np.array(sim.positions)
    with pytest.raises(dropsph.StabilityError, match="clumping") as info:
        sim.step(5)
    assert "dx apart" in str(info.value)
    assert sim.steps == 0 and np.array_equal(sim.positions, before)  # last good state


def test_negative_pressure_patch_does_not_clump():
    # docs/theory.md §12: a square patch at uniform p = -0.02 B, 1000 steps, default physics
    dx, rho0, c0 = 0.01, 1000.0, 10.0
    x = scenes.lattice_block([0, 0], [0.2, 0.2], dx)
    B = rho0 * c0**2 / 7
    rho = np.full(len(x), rho0 * (1 - 0.02) ** (1 / 7))
    sc = Scene(2, dx, x, fluid_densities=rho, physics=Physics.preset("default", sound_speed=c0, gravity=(0.0, 0.0)))
    sim = Simulation(sc)
    assert np.allclose(sim.pressures, -0.02 * B)
    sim.step(1000)
    assert _finite(sim)
    assert sim.diagnostics()["min_pair_distance_dx"] > 0.4, sim.diagnostics()


@pytest.mark.parametrize("preset", ["default", "paper"])
def test_paper_and_default_presets_are_stable_or_fail_by_name(preset):
    sc = scenes.drop_impact(we=760.0, resolution=16, relax_time=2e-4, physics=Physics.preset(preset, surface_tension=0.0728,
                                                                                           sound_speed=75.0))
    sim = Simulation(sc)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", dropsph.StabilityWarning)
            sim.run(sc.meta["impact_time"] + 1.0 * sc.meta["time_scale"])
    except (dropsph.DivergenceError, dropsph.StabilityError) as exc:
        assert str(exc)  # a named error, and the state is the last good one
    assert _finite(sim)


def test_thin_jet_breaking_keeps_correction_finite():
    # a thin sheet stretched by v_x = k x breaks into droplets: few
    # neighbours, near-singular correction matrices
    dx = 0.002
    x = scenes.lattice_block([-0.05, 0], [0.05, 2 * dx], dx)
    v = np.zeros_like(x)
    v[:, 0] = 20.0 * x[:, 0]
    sc = Scene(2, dx, x, fluid_velocities=v,
               physics=Physics.preset("default", sound_speed=20.0, gravity=(0.0, 0.0), surface_tension=0.0728))
    sim = Simulation(sc)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dropsph.StabilityWarning)
        sim.run(0.01)
    assert _finite(sim)
    assert sim.diagnostics()["gradient_correction_blended"] > 0


def _interior_pressure_std(sim, sc):
    n = sim.n_fluid
    x = np.asarray(sim.positions)[:n]
    p = np.asarray(sim.pressures)[:n]
    c = x.mean(axis=0)
    inner = np.linalg.norm(x - c, axis=1) < 0.5 * sc.meta.get("radius", 1e-3)
    return float(np.std(p[inner]))


def _sessile_long_run(t_caps):
    """A 1 mm sessile drop with gravity run for ``t_caps`` capillary times:
    the scene, the simulation, the initial fluid positions and the interior
    pressure noise after 2 capillary times."""
    sc = scenes.sessile_drop(radius=1e-3, dx=1e-3 / 6, gravity=(0.0, -9.81))
    sim = Simulation(sc)
    t_cap = sc.meta["capillary_time"]
    x0 = np.array(sim.positions[:sim.n_fluid])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dropsph.StabilityWarning)
        sim.run(2 * t_cap)
        noise0 = _interior_pressure_std(sim, sc)
        sim.run(t_caps * t_cap)
    return sc, sim, x0, noise0


def _assert_drop_held(sc, sim, x0):
    x = np.array(sim.positions[:sim.n_fluid])
    assert _finite(sim)
    # no drift of the centre of mass beyond a spacing, no particle escape
    assert abs(x[:, 0].mean() - x0[:, 0].mean()) < sc.dx
    assert np.linalg.norm(x - x.mean(axis=0), axis=1).max() < 3 * 1e-3
    return x


def test_sessile_drop_with_gravity_long_run_short_version():
    sc, sim, x0, _ = _sessile_long_run(4)
    _assert_drop_held(sc, sim, x0)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="measured (CSF, R/dx = 6, shifting 2): by 20 capillary times a particle "
                   "has left the drop, 3.95 mm from its centroid (limit 3 R = 3 mm); without shifting the "
                   "centre drifted 2.95 dx instead (limit 1 dx)")
def test_sessile_drop_with_gravity_20_capillary_times():
    """Long run: a drop at rest on the wall, gravity on, for 20
    capillary times: the centre of mass stays within a spacing, no particle
    escapes, nothing crosses the wall, and the interior pressure noise does
    not grow (its std at the end at most twice the one after 2 capillary
    times, once the start-up has settled)."""
    sc, sim, x0, noise0 = _sessile_long_run(20)
    x = _assert_drop_held(sc, sim, x0)
    assert x[:, 1].min() > sc.meta.get("wall_surface", 0.0) - 0.5 * sc.dx
    noise = _interior_pressure_std(sim, sc)
    assert noise <= 2 * noise0, (noise0, noise)


def test_drop_impact_sound_speed_keeps_mach_below_a_tenth():
    """docs/theory.md §3: c0 >= 10 U_max. The paper's 75 m/s for its own cases
    (U = 2.9 and 3.6 m/s), raised to 10 U = 100 m/s for a 10 m/s impact; an
    explicit sound_speed is kept."""
    sigma, rho, D = 0.0728, 1000.0, 4.2e-3
    for we, c0 in ((483.0, 75.0), (760.0, 75.0), (rho * 10.0**2 * D / sigma, 100.0)):
        sc = scenes.drop_impact(we=we, resolution=8, relax=False)
        assert sc.physics.sound_speed == pytest.approx(c0, rel=1e-12)
        assert sc.meta["speed"] / sc.physics.sound_speed <= 0.1 + 1e-12
    assert scenes.drop_impact(resolution=8, relax=False, sound_speed=50.0).physics.sound_speed == 50.0


@pytest.mark.parametrize("integrator", ["midpoint", "kdk", "pec"])
def test_far_field_particles_are_frozen_and_counted(integrator):
    """docs/theory.md §10.2 and 12: a fluid particle farther than the far-field
    radius from the origin is held where it crossed and counted; without the
    option it flies on ballistically (and the passes are absent). kdk and
    pec reuse rates between steps, which the hold pass must not upset."""
    def lone(**phys):
        return Simulation(Scene(2, 1e-3, [[0.0, 0.0]], fluid_velocities=[[10.0, 0.0]],
                                physics=Physics(sound_speed=50.0, integrator=integrator, **phys)))

    free, held = lone(), lone(far_field_radius=0.01)
    assert "far_field" not in [n for n, _ in free.passes()] and "far_field" not in free.timings()
    assert {"far_field", "far_field_hold"} <= {n for n, _ in held.passes()}
    for sim in (free, held):
        sim.run(3e-3)
    # ballistic: x = U t, y = -g t^2 / 2
    np.testing.assert_allclose(free.positions[0], [10.0 * free.time, -0.5 * 9.81 * free.time**2], rtol=1e-6)
    assert free.diagnostics()["far_field_frozen"] == 0
    # held: stopped within one step's travel beyond the radius, at rest
    r = float(np.linalg.norm(held.positions[0]))
    step = 10.0 * 3e-3 / held.steps * 2
    assert 0.01 < r < 0.01 + step, (r, step)
    assert np.all(held.velocities[0] == 0.0)
    assert held.diagnostics()["far_field_frozen"] == 1
    before = np.array(held.positions[0])
    held.step(50)
    assert np.array_equal(held.positions[0], before)


def test_far_field_checkpoint_restart_is_bitwise(tmp_path):
    # the frozen set follows from the positions alone, so a restart from a
    # checkpoint taken after a particle froze continues bitwise
    def scene():
        x = np.vstack([scenes.lattice_block([0, 0], [0.01, 0.01], 1e-3), [[0.02, 0.005]]])
        v = np.zeros_like(x)
        v[-1] = [40.0, 0.0]  # a particle outside the block's reach flies off
        return Scene(2, 1e-3, x, fluid_velocities=v,
                     physics=Physics(sound_speed=50.0, far_field_radius=0.03, integrator="kdk"))

    full = Simulation(scene())
    full.run(2e-3)
    assert full.diagnostics()["far_field_frozen"] == 1
    full.save(tmp_path / "ck")
    full.step(40)
    again = Simulation.load(tmp_path / "ck")
    again.step(40)
    assert np.asarray(again.positions).tobytes() == np.asarray(full.positions).tobytes()
    assert np.asarray(again.velocities).tobytes() == np.asarray(full.velocities).tobytes()


def test_drop_impact_freezes_beyond_20_diameters():
    sc = scenes.drop_impact(resolution=8, relax=False)
    assert sc.physics.far_field_radius == pytest.approx(20 * sc.meta["diameter"])


def test_coincident_pair_is_skipped_counted_and_warned():
    # docs/theory.md §12 "coincident particles: skip the pair, count it, warn".
    # With the clumping error switched off the run goes on: the pair is
    # skipped (no 1/r blow-up), counted, and a StabilityWarning names it.
    dx = 0.01
    x = scenes.lattice_block([0, 0], [0.06, 0.06], dx)
    x = np.vstack([x, x[10] + [1e-8 * 1.3 * dx, 0.0]])
    sim = Simulation(Scene(2, dx, x, physics=Physics(sound_speed=10.0, gravity=(0.0, 0.0))))
    sim.set_guard_limits(pair_distance_error=0.0)
    # the coincident pair is also a pair at 0 dx, below the 0.4 dx warning
    with pytest.warns(dropsph.StabilityWarning, match=r"0\.000 dx apart"):
        with pytest.warns(dropsph.StabilityWarning, match="closer than 1e-6 h"):
            sim.step(3)
    assert _finite(sim) and sim.steps == 3
    assert sim.diagnostics()["coincident_pairs"] >= 3


def _periodic_patch(pressure_of):
    dx, n, c0 = 0.01, 16, 10.0
    x = scenes.lattice_block([0, 0], [n * dx, n * dx], dx)
    p = pressure_of(np.rint(x / dx - 0.5).astype(int))
    rho = scenes.tait_density(p, 1000.0, c0)
    sc = Scene(2, dx, x, fluid_densities=rho, physics=Physics(sound_speed=c0, gravity=(0.0, 0.0)),
               domain=([0, 0], [n * dx, n * dx]), periodic=[True, True])
    return Simulation(sc), n * dx


def test_pressure_noise_reports_a_checkerboard_and_not_a_smooth_field():
    """docs/theory.md §12: pressure noise = std of p - (Shepard-smoothed p),
    reported by diagnostics(). Checked against the same sum done here with
    numpy on a periodic checkerboard p = +-100 Pa, and ~0 for uniform p."""
    sim, L = _periodic_patch(lambda ij: 100.0 * (-1.0) ** (ij[:, 0] + ij[:, 1]))
    x, p = np.asarray(sim.positions), np.asarray(sim.pressures)
    vol = np.asarray(sim.masses) / np.asarray(sim.densities)
    d = x[:, None, :] - x[None, :, :]
    d -= L * np.rint(d / L)  # periodic images
    w = analysis.kernel_w(np.linalg.norm(d, axis=2), sim.smoothing_length, 2)
    smooth = (w * (vol * p)[None, :]).sum(axis=1) / (w * vol[None, :]).sum(axis=1)
    expected = float(np.std(p - smooth))
    assert expected > 50.0  # a checkerboard survives the smoothing almost whole
    assert sim.diagnostics()["pressure_noise"] == pytest.approx(expected, rel=1e-9)
    uniform, _ = _periodic_patch(lambda ij: np.full(len(ij), 100.0))
    assert uniform.diagnostics()["pressure_noise"] < 1e-9
