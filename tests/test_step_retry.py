"""Steps that recover (docs/theory.md §12): a step that fails a guard is
rolled back and retried with half the dt, up to ``max_retries`` times,
before its error is raised; the dt then grows back by doubling."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import dropsph
from dropsph import Physics, Scene, Simulation, scenes

STATE = ("positions", "velocities", "densities", "pressures")


def _slab(integrator="midpoint", speed=10.5, sound_speed=40.0, cfl=1.0, n=(16, 6)):
    """A water-hammer slab: a block resting on the floor of a tank, moving
    down at ``speed`` (Mach 0.26 at the defaults), no gravity. At cfl 1 the
    midpoint step over-shoots the compression at the floor past the 30 %
    guard (measured 30.1 % at step 19); retried once at dt/2 that step
    passes and the run goes on to 300 steps (peak 29.4 %; a run at cfl 0.5
    peaks at 29.5 %). cfl 1 is at the edge of stability, so the size and
    speed are part of the case (12 x 6 and 24 x 6 pass without retries)."""
    dx = 1e-3
    x = scenes.lattice_block([4 * dx, 0.0], [(4 + n[0]) * dx, n[1] * dx], dx)
    v = np.zeros_like(x)
    v[:, 1] = -speed
    w = scenes.tank_walls(2, [0.0, 0.0], [(8 + n[0]) * dx, (n[1] + 4) * dx], dx, scenes.wall_layers(1.3))
    ph = Physics.preset("default", sound_speed=sound_speed, cfl=cfl, gravity=(0.0, 0.0), integrator=integrator)
    return Scene(2, dx, x, fluid_velocities=v, wall_positions=w, physics=ph)


def _steps(sim, n):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dropsph.StabilityWarning)
        sim.step(n)


def _state(sim):
    return {k: np.array(getattr(sim, k)).tobytes() for k in STATE} | {"time": sim.time, "dt": sim.dt}


def test_retry_saves_a_slab_that_fails_at_the_default_dt():
    stopped = Simulation(_slab())
    stopped.set_guard_limits(max_retries=0)
    with pytest.raises(dropsph.StabilityError, match="excess compression") as info:
        _steps(stopped, 300)
    assert info.value.retries == 0 and info.value.dt is None
    assert "retr" not in str(info.value)
    assert stopped.diagnostics()["step_retries"] == 0

    sim = Simulation(_slab())  # default: 3 retries
    _steps(sim, 300)
    d = sim.diagnostics()
    assert sim.steps == 300 and all(np.all(np.isfinite(getattr(sim, k))) for k in STATE)
    assert d["retried_steps"] >= 1 and d["step_retries"] >= d["retried_steps"], d
    assert d["max_compression"] < 0.30
    # back at the adaptive dt by the end: the cap was lifted
    assert d["dt_retry_cap"] is None


def test_dt_recovers_by_doubling_after_a_retried_step():
    sim = Simulation(_slab())
    dts, caps = [], []
    while sim.diagnostics()["retried_steps"] == 0:
        before = sim.time
        _steps(sim, 1)
        dts.append(sim.time - before)
    full = sim.dt  # no longer than the step that passed
    caps.append(sim.diagnostics()["dt_retry_cap"])
    assert caps[0] is not None and caps[0] == pytest.approx(dts[-1], rel=1e-12)
    assert full == caps[0]
    k = sim.diagnostics()["step_retries"]
    for _ in range(k + 2):
        before = sim.time
        _steps(sim, 1)
        took = sim.time - before
        cap = sim.diagnostics()["dt_retry_cap"]
        if cap is None:
            break
        assert cap == pytest.approx(2 * took, rel=1e-12) or cap == pytest.approx(took, rel=1e-12)
    assert sim.diagnostics()["dt_retry_cap"] is None, "the cap must be lifted within as many steps as halvings"


@pytest.mark.parametrize("integrator", ["kdk", "pec"])
def test_reusing_integrators_retry_and_get_further(integrator):
    # kdk and pec reuse the rates of the last evaluation; after a failed
    # attempt those belong to it, so the retry must evaluate afresh. The
    # slab at cfl 1 is beyond both integrators' stability in the end (the
    # over-shoot grows over many steps), but every failure is retried and
    # each run gets further than without retries.
    plain = Simulation(_slab(integrator))
    plain.set_guard_limits(max_retries=0)
    with pytest.raises(dropsph.StabilityError):
        _steps(plain, 300)
    sim = Simulation(_slab(integrator))
    try:
        _steps(sim, 300)
    except dropsph.StabilityError as exc:
        # a step failing at its full dt is always retried; one held down by
        # the recovery cap may have no halving left, and says so
        assert exc.dt is not None and "failed after" in str(exc)
    d = sim.diagnostics()
    assert d["step_retries"] > 0 and d["retried_steps"] > 0, d
    assert sim.steps > plain.steps
    assert all(np.all(np.isfinite(getattr(sim, k))) for k in STATE)


def test_retried_run_is_bitwise_the_same_on_one_and_two_threads(restore_threads):
    # 288 fluid particles, enough for the loops to split over two threads;
    # this slab retries (2 retries of 1 step) and stops with particle
    # clumping at step 121 after its retries
    def run(threads):
        dropsph.set_num_threads(threads)
        sim = Simulation(_slab(n=(16, 18)))
        try:
            _steps(sim, 300)
            msg = None
        except dropsph.StabilityError as exc:
            msg = str(exc)
        d = sim.diagnostics()
        return _state(sim), (d["step_retries"], d["retried_steps"], d["dt_retry_cap"], sim.steps, msg)

    one, two = run(1), run(2)
    assert one[1][0] > 0, "the case must retry, or the comparison proves nothing"
    assert one == two


def _coincident():
    dx = 0.01
    x = scenes.lattice_block([0, 0], [0.06, 0.06], dx)
    x = np.vstack([x, x[10] + [1e-8 * 1.3 * dx, 0.0]])
    return Simulation(Scene(2, dx, x, physics=Physics(sound_speed=10.0, gravity=(0.0, 0.0))))


@pytest.mark.parametrize("retries", [3, 5])
def test_hopeless_case_raises_the_same_error_after_its_retries(retries):
    # two particles 1e-8 h apart: no dt separates them
    sim = _coincident()
    if retries != 3:
        sim.set_guard_limits(max_retries=retries)
    before = np.array(sim.positions)
    dt = sim.dt
    with pytest.raises(dropsph.StabilityError, match="clumping") as info:
        sim.step(5)
    msg = str(info.value)
    assert "dx apart" in msg and "at step 1" in msg  # the pair, the step, the quantity
    assert f"failed after {retries} retries with dt down to" in msg, msg
    assert info.value.retries == retries and info.value.hazard == "particle clumping"
    assert info.value.dt == dt / 2**retries
    d = sim.diagnostics()
    assert d["step_retries"] == retries and d["retried_steps"] == 0
    assert sim.steps == 0 and np.array_equal(sim.positions, before)  # last good state
    assert sim.dt == dt


@pytest.mark.parametrize("integrator", ["midpoint", "kdk", "pec"])
def test_run_without_retries_is_bitwise_unchanged(integrator):
    # the dam break never trips a guard: with retries allowed (default) and
    # disabled it must give the same bits, through step() and run()
    def run(max_retries):
        sim = Simulation(scenes.dam_break(dx=0.05715 / 10, integrator=integrator, shepard_every=7))
        sim.set_guard_limits(max_retries=max_retries)
        _steps(sim, 60)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", dropsph.StabilityWarning)
            sim.run(sim.time + 25.5 * sim.dt)  # ends on a shortened step
        d = sim.diagnostics()
        assert d["step_retries"] == 0 and d["retried_steps"] == 0 and d["dt_retry_cap"] is None
        return _state(sim) | {"steps": sim.steps}

    assert run(3) == run(0)


def test_checkpoint_during_recovery_continues_bitwise(tmp_path):
    sim = Simulation(_slab())
    sim.set_guard_limits(max_retries=4)
    while sim.diagnostics()["dt_retry_cap"] is None:
        _steps(sim, 1)
    d0 = sim.diagnostics()
    sim.save(tmp_path / "ck")
    again = Simulation.load(tmp_path / "ck")
    assert again.dt == sim.dt
    d1 = again.diagnostics()
    for k in ("step_retries", "retried_steps", "dt_retry_cap"):
        assert d1[k] == d0[k], k
    _steps(sim, 80)
    _steps(again, 80)
    assert _state(again) == _state(sim)
    for k in ("step_retries", "retried_steps", "dt_retry_cap"):
        assert again.diagnostics()[k] == sim.diagnostics()[k], k
    # the guard limits travel with the checkpoint
    assert again._engine.guard_limits()["max_retries"] == 4


@pytest.mark.parametrize("bad", [-1, 21])
def test_max_retries_is_checked(bad):
    sim = _coincident()
    with pytest.raises(dropsph.SceneError, match="max_retries"):
        sim.set_guard_limits(max_retries=bad)


@pytest.mark.slow
def test_ten_metre_per_second_impact_at_48_per_diameter():
    """The 10 m/s drop (We 5769) at D/dx = 48 with the defaults (cfl 0.25)
    runs through contact to t* = 0.3; a full gradient correction of the
    free-surface layer makes it clump at contact (docs/validation.md §4)."""
    sigma, rho, D = 0.0728, 1000.0, 4.2e-3
    sc = scenes.drop_impact(we=rho * 10.0**2 * D / sigma, resolution=48, relax_time=2e-4, energy=True)
    sim = Simulation(sc)
    m = sc.meta
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dropsph.StabilityWarning)
        try:
            sim.run(m["impact_time"] + 0.3 * m["time_scale"])
        except dropsph.StabilityError as exc:
            assert exc.retries == 3 and "after 3 retries" in str(exc)
            raise
    assert all(np.all(np.isfinite(getattr(sim, k))) for k in STATE)


@pytest.mark.parametrize("integrator", ["midpoint", "kdk", "pec"])
def test_failed_step_rolls_back_to_its_start_bitwise(integrator):
    # the roll-back keeps fluid pressures only through the densities (the
    # EOS gives them back exactly) and wall pressures as they were
    failed = Simulation(_slab(integrator))
    failed.set_guard_limits(max_retries=0)
    with pytest.raises(dropsph.StabilityError, match="excess compression"):
        _steps(failed, 300)
    twin = Simulation(_slab(integrator))
    _steps(twin, failed.steps)
    assert failed.steps > 0 and _state(failed) == _state(twin)
