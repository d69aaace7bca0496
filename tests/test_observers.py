"""Recorders: the core samples probes and series on its own clocks while it
steps (docs/theory.md §10.3). Each measure is checked against the numpy
reference of dropsph.analysis on the same state, the clock rule (the first
step on or after each tick), and that recording changes nothing in the run
and never brings the run back to Python per step."""

import math

import numpy as np
import pytest

import dropsph
from dropsph import analysis, scenes


def _impact(dim=2, resolution=12):
    return scenes.drop_impact(dim=dim, resolution=resolution, relax=False)


def _state(sim):
    return [np.array(getattr(sim, k)) for k in ("positions", "velocities", "densities", "pressures")]


def test_recording_does_not_change_the_run():
    sc = _impact()
    plain, watched = dropsph.Simulation(sc), dropsph.Simulation(sc)
    m = sc.meta
    watched.add_recorder("r", 2e-6)
    watched.observe("r", "p", "point", point=[0.0, m["radius"]], particles="all")
    watched.observe("r", "d", "spread", dx=sc.dx, diameter=m["diameter"])
    t_end = m["impact_time"] + 0.2 * m["time_scale"]
    plain.run(t_end)
    watched.run(t_end)
    assert plain.steps == watched.steps
    for a, b in zip(_state(plain), _state(watched)):
        assert np.array_equal(a, b)


def test_samples_are_taken_at_the_first_step_on_or_after_each_tick():
    sc = _impact()
    sim = dropsph.Simulation(sc)
    interval = 3e-6
    sim.add_recorder("r", interval, start=1e-5, until=4e-5)
    sim.observe("r", "f", "finite")
    step_times = [sim.time]
    while sim.time < 6e-5:
        sim.step(1)
        step_times.append(sim.time)
    t, v = sim.recorded("r")["f"]
    ticks = 1e-5 + interval * np.arange(11)  # 1e-5 .. 4e-5
    steps = np.array(step_times)
    expected = sorted({float(steps[np.searchsorted(steps, tk * (1 - 1e-12))]) for tk in ticks})
    assert np.array_equal(t, expected), (t, expected)
    assert np.all(v == 1.0)


def test_point_probe_matches_the_numpy_interpolation():
    sc = _impact()
    sim = dropsph.Simulation(sc)
    m = sc.meta
    points = {"p1": ([0.0, m["radius"]], "fluid"), "p2": ([0.0, 0.5 * sc.dx], "all"),
              "p3": ([0.0, -0.5 * sc.dx], "wall")}
    sim.add_recorder("r", 1.0)  # one sample, at the start of the next step
    for name, (pt, which) in points.items():
        sim.observe("r", name, "point", point=pt, particles=which)
    sim.run(m["impact_time"] + 0.3 * m["time_scale"])
    rec = sim.recorded("r")
    # the reference on the state of the only sample: rebuild it
    ref_sim = dropsph.Simulation(sc)
    for name, (pt, which) in points.items():
        ref = analysis.interpolate(ref_sim, pt, particles=which)
        got = rec[name][1][0]
        if math.isnan(ref):
            assert math.isnan(got)
        else:
            assert got == pytest.approx(ref, rel=1e-12, abs=1e-9)
    # after contact P2 and P3 carry values: compare them on the final state
    sim.add_recorder("now", 1.0)
    for name, (pt, which) in points.items():
        sim.observe("now", name, "point", point=pt, particles=which)
    sim._engine.sample_due()
    now = sim.recorded("now")
    for name, (pt, which) in points.items():
        ref = analysis.interpolate(sim, pt, particles=which)
        assert math.isfinite(ref), name
        assert now[name][1][0] == pytest.approx(ref, rel=1e-12)


@pytest.mark.parametrize("dim", [2, 3])
def test_spread_lowest_and_particle_measures_match_numpy(dim):
    sc = _impact(dim=dim, resolution=12 if dim == 2 else 8)
    sim = dropsph.Simulation(sc)
    m = sc.meta
    sim.run(m["impact_time"] + 0.4 * m["time_scale"])
    fl = sim.fluid()
    ident = int(np.asarray(sim.ids)[fl][7])
    sim.add_recorder("now", 1.0)
    for band in (1.0, 1.5, 2.0):
        sim.observe("now", f"d{band}", "spread", band=band, dx=sc.dx, diameter=m["diameter"],
                    wall_surface=m.get("wall_surface", 0.0))
    sim.observe("now", "low", "lowest", wall_surface=m.get("wall_surface", 0.0), dx=sc.dx)
    sim.observe("now", "p7", "particle", id=ident, quantity="pressure")
    sim._engine.sample_due()
    now = sim.recorded("now")
    for band in (1.0, 1.5, 2.0):
        ref = analysis.spread_factor(sim, band=band)
        assert ref > 0
        assert now[f"d{band}"][1][0] == pytest.approx(ref, rel=1e-12)
    x = np.asarray(sim.positions)[fl]
    assert now["low"][1][0] == pytest.approx((x[:, -1].min() - m.get("wall_surface", 0.0)) / sc.dx, rel=1e-12)
    i = int(np.flatnonzero(np.asarray(sim.ids) == ident)[0])
    assert now["p7"][1][0] == float(np.asarray(sim.pressures)[i])


class _CountingEngine:
    """Delegates to the core and counts the calls that step it."""

    def __init__(self, engine):
        self._e = engine
        self.calls = 0

    def __getattr__(self, name):
        attr = getattr(self._e, name)
        if name in ("step", "run_until"):
            def counted(*a, **k):
                self.calls += 1
                return attr(*a, **k)
            return counted
        return attr


def test_a_run_with_probes_stays_in_the_core():
    sc = scenes.dam_break(dx=0.05715 / 12)
    sim = dropsph.Simulation(sc)
    sim.add_probe("p", [0.02, 0.01], interval=1e-4)
    counting = _CountingEngine(sim._engine)
    sim._engine = counting
    steps = sim.run(0.05)
    assert steps > 50
    assert counting.calls == 1
    t, v = sim.probes()["p"]
    assert len(t) > 100 and np.all(np.diff(t) > 0)


def test_recorder_arguments_are_checked():
    sim = dropsph.Simulation(_impact())
    with pytest.raises(dropsph.SceneError, match="interval"):
        sim.add_recorder("r", -1.0)
    sim.add_recorder("r", 1e-6)
    with pytest.raises(dropsph.SceneError, match="exists"):
        sim.add_recorder("r", 1e-6)
    with pytest.raises(dropsph.SceneError, match="unknown measure"):
        sim.observe("r", "x", "velocity")
    with pytest.raises(dropsph.SceneError, match="point"):
        sim.observe("r", "x", "point", point=[0.0, 0.0, 0.0])
    with pytest.raises(dropsph.SceneError, match="diameter"):
        sim.observe("r", "x", "spread", dx=1e-4)
    with pytest.raises(dropsph.SceneError, match="no recorder"):
        sim.observe("q", "x", "finite")
