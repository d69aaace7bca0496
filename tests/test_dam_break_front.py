"""Dam break 2D (docs/theory.md §11.5) with classical WCSPH (Monaghan
artificial viscosity alpha = 0.1, the classic default), c0 = 20 sqrt(2 g a),
Adami walls, midpoint predictor-corrector. The Riemann formulation (the
builder's default) and each correction switch are checked on the same case
with the amended criterion of §11.5 (15 % for T < 1.9) in
test_numerics_dam_break.py; the Riemann front runs further ahead before the
release phase ends (+9-14 % at T <= 1.22, the limiter leaves the expanding
surge toe almost undissipated).

Acceptance (11.5): |Z - Z_MM| / Z_MM <= 10 % for T <= 3.4, where Z is the
surge front over the column width a and T = t sqrt(2g/a); the front speed
dZ/dT stays below the Ritter (shallow-water) limit 2. The coarse dx = a/20
(800 fluid particles) keeps the run near ten seconds.

The front is ``analysis.front_position`` (largest fluid x plus dx/2, the edge
of the outermost particle's volume); the assertion messages also give the
bare largest x, so a failure shows whether the definition matters.
"""

from __future__ import annotations

import numpy as np
import pytest

from dropsph import scenes

from conftest import DAM_A, dam_front_report


def front_errors(r):
    """Relative front errors at the Martin & Moyce times (NaN if not reached)."""
    return r["Z_mm"] / scenes.MARTIN_MOYCE[:, 1] - 1


#: Classical WCSPH with Monaghan artificial viscosity.
CLASSIC = dict(formulation="classic")


def test_dam_break_front_within_10_percent_of_martin_moyce(dam_break):
    r = dam_break(20, **CLASSIC)
    # 10 % is the acceptance band of docs/theory.md §11.5 (SPH normally runs a
    # few per cent ahead of the experiment); it is not widened here.
    # NaN (a point not reached because the run stopped) fails the test too.
    assert r["error"] is None and np.all(np.abs(front_errors(r)) <= 0.10), dam_front_report(r)


def test_riemann_front_within_10_percent_after_the_release_phase(dam_break):
    """The builder's default (Riemann-SPH) after the release phase (T >= 1.9);
    its early lead is within the 15 % band of test_numerics_dam_break.py."""
    r = dam_break(20)
    late = scenes.MARTIN_MOYCE[:, 0] >= 1.9
    assert r["error"] is None and np.all(np.abs(front_errors(r)[late]) <= 0.10), dam_front_report(r)


@pytest.mark.parametrize("physics", [CLASSIC, {}], ids=["classic", "riemann"])
def test_dam_break_front_slower_than_ritter_limit(dam_break, physics):
    r = dam_break(20, **physics)
    T, Z = r["T"], r["Z"]
    # Slope over windows of 0.5 in T (5 samples): the front advances by whole
    # particles, so a shorter window would measure the discrete jumps of the
    # leading particle (dx/a = 0.05 per jump), not the front speed.
    slope = (Z[5:] - Z[:-5]) / (T[5:] - T[:-5])
    # The Ritter dam-break solution's front speed 2 sqrt(g H) is 2 in these
    # units, an upper bound for any real (dissipative, non-shallow) flow.
    assert slope.max() < 2.0, f"max dZ/dT = {slope.max():.3f} at T = {T[np.argmax(slope)]:.2f}"


def test_riemann_dam_break_no_fluid_crosses_a_wall_surface_and_mass_exact(dam_break):
    r = dam_break(20)
    # The floor surface is y = 0 and the left wall surface x = 0 (half a
    # spacing above / beside the outer wall layer): no fluid may cross them.
    assert r["min_y"] > 0.0, f"lowest fluid y = {r['min_y'] / r['dx']:.3f} dx"
    assert r["min_x"] > 0.0, f"leftmost fluid x = {r['min_x'] / r['dx']:.3f} dx"
    # Masses are never touched by the scheme (5.3): bitwise equality.
    assert r["masses0"].tobytes() == r["masses1"].tobytes()


def test_classic_dam_break_no_fluid_crosses_a_wall_surface_and_mass_exact(dam_break):
    """Classical WCSPH has no Riemann wall state that resists a slow
    approach, so it shows whether the walls suck: before the wall pressure
    was floored at p(rho0) (walls.rs), the free-surface particle at the top
    of the left wall crept 0.30 dx (a/20) to 0.43 dx (a/40) past the wall
    surface while sliding down it. With the floor and the builder's
    particle shifting it stays 0.07 dx (a/20) and 0.08 dx (a/40) inside;
    -0.1 dx allows for the discrete first contact of the surge toe."""
    r = dam_break(20, **CLASSIC)
    assert r["error"] is None, r["error"]
    assert r["min_x"] > -0.1 * r["dx"], f"leftmost fluid x = {r['min_x'] / r['dx']:.3f} dx"
    assert r["min_y"] > -0.1 * r["dx"], f"lowest fluid y = {r['min_y'] / r['dx']:.3f} dx"
    assert r["masses0"].tobytes() == r["masses1"].tobytes()


def test_walls_never_pull_on_the_fluid():
    """The Adami extrapolation is floored at the rest-state pressure: wall
    particles beside and above the free surface (where the hydrostatic term
    alone gives p_f - rho g dz < 0) hold p >= 0, while the floor under the
    released column still carries the hydrostatic load rho g 2a within 5 %."""
    import dropsph

    a = DAM_A
    sim = dropsph.Simulation(scenes.dam_break(dx=a / 20, formulation="classic"))
    sim.step(5)
    wall = np.asarray(sim.kinds) != 0
    x = np.asarray(sim.positions)[wall]
    p = np.asarray(sim.pressures)[wall]
    assert p.min() >= 0.0, f"wall pressure {p.min():.3f} Pa at {x[np.argmin(p)]}"
    # top wall layer under the column's middle: about rho g (2a + dx/2)
    under = (np.abs(x[:, 0] - 0.5 * a) < 0.3 * a) & (x[:, 1] < 0) & (x[:, 1] > -a / 20)
    expect = 1000.0 * 9.81 * (2 * a + 0.5 * a / 20)
    assert abs(p[under].mean() / expect - 1) < 0.05, (p[under].mean(), expect)


@pytest.mark.slow
@pytest.mark.parametrize("resolution", [30, 40])
def test_dam_break_front_at_finer_resolution(dam_break, resolution):
    """The same 10 % criterion at dx = a/30 and the spec's a/40 (measured
    maximum lead: 6.2 % at a/20, 9.1 % at a/30, 9.5 % at a/40)."""
    r = dam_break(resolution, **CLASSIC)
    assert r["error"] is None and np.all(np.abs(front_errors(r)) <= 0.10), dam_front_report(r)


def test_martin_moyce_table_is_the_published_one():
    """The reference data the tests compare with (docs/theory.md §11.5)."""
    want = [(0.832, 1.217), (1.219, 1.474), (1.997, 2.292), (2.547, 2.995), (3.345, 4.134)]
    assert np.array_equal(scenes.MARTIN_MOYCE, np.array(want))
    assert DAM_A == pytest.approx(2.25 * 0.0254)
