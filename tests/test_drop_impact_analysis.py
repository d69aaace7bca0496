"""Drop-impact post-processing on synthetic data (docs/theory.md §10.3): the
spread factor and the Shepard pressure probes."""

import math

import numpy as np
import pytest

import dropsph
from dropsph import analysis, scenes

DX = 1e-4
D = 4.2e-3


def lamella(x_lo, x_hi, rows=(0.5, 1.0), dx=DX):
    """Particles every dx on [x_lo, x_hi] (inclusive) at heights rows * dx."""
    xs = np.arange(round((x_hi - x_lo) / dx) + 1) * dx + x_lo
    return np.concatenate([np.stack([xs, np.full_like(xs, r * dx)], axis=1) for r in rows])


# ------------------------------------------------------------------ spread factor
def test_flat_lamella_gives_its_exact_width():
    n = 41  # particles across, centred on x = 0
    pts = lamella(-20 * DX, 20 * DX)
    # a thick body above the contact band, wider than the lamella, must not count
    body = lamella(-30 * DX, 30 * DX, rows=(2.0, 3.0, 4.0))
    pts = np.concatenate([pts, body])
    d = analysis.spread_factor(positions=pts, dx=DX, diameter=D)
    assert d == pytest.approx(n * DX / D, rel=1e-12)


def test_flat_lamella_off_centre_and_wall_surface():
    pts = lamella(-5 * DX, 30 * DX)
    pts[:, 1] += 2e-3  # wall surface at y_s = 2 mm
    d = analysis.spread_factor(positions=pts, dx=DX, diameter=D, wall_surface=2e-3)
    assert d == pytest.approx(36 * DX / D, rel=1e-12)


def test_detached_droplet_is_excluded():
    main = lamella(-20 * DX, 20 * DX)
    # a splash droplet in the contact band, 3 dx beyond the lamella tip (gap > 2 dx)
    drop_r = lamella(23 * DX, 26 * DX)
    drop_l = lamella(-40 * DX, -36 * DX)
    pts = np.concatenate([main, drop_r, drop_l])
    d = analysis.spread_factor(positions=pts, dx=DX, diameter=D)
    assert d == pytest.approx(41 * DX / D, rel=1e-12)
    # a gap of exactly 2 dx is still contiguous (the rule is gap <= 2 dx)
    touching = lamella(22 * DX, 25 * DX)
    d2 = analysis.spread_factor(positions=np.concatenate([main, touching]), dx=DX, diameter=D)
    assert d2 == pytest.approx(46 * DX / D, rel=1e-12)


def test_droplet_above_the_band_is_ignored():
    main = lamella(-10 * DX, 10 * DX)
    flying = lamella(11 * DX, 40 * DX, rows=(1.6, 2.5))  # contiguous in x, but above the 1.5 dx band
    d = analysis.spread_factor(positions=np.concatenate([main, flying]), dx=DX, diameter=D)
    assert d == pytest.approx(21 * DX / D, rel=1e-12)
    # the band is a parameter (sensitivity study, docs/theory.md §10.3)
    d_wide = analysis.spread_factor(positions=np.concatenate([main, flying]), dx=DX, diameter=D, band=2.0)
    assert d_wide == pytest.approx(51 * DX / D, rel=1e-12)


def test_empty_contact_band_gives_zero():
    pts = lamella(-10 * DX, 10 * DX, rows=(3.0, 4.0))
    assert analysis.spread_factor(positions=pts, dx=DX, diameter=D) == 0.0
    assert analysis.spread_factor(positions=np.zeros((0, 2)), dx=DX, diameter=D) == 0.0


def test_3d_disc_lamella():
    g = np.arange(-12, 13) * DX
    X, Y = np.meshgrid(g, g, indexing="ij")
    disc = np.stack([X.ravel(), Y.ravel(), np.full(X.size, 0.5 * DX)], axis=1)
    disc = disc[np.linalg.norm(disc[:, :2], axis=1) <= 10 * DX + 1e-12]
    r_max = np.linalg.norm(disc[:, :2], axis=1).max()
    far = np.array([[16 * DX, 0.0, 0.5 * DX], [0.0, -17 * DX, 0.5 * DX]])  # detached droplets
    d = analysis.spread_factor(positions=np.concatenate([disc, far]), dx=DX, diameter=D)
    assert d == pytest.approx((2 * r_max + DX) / D, rel=1e-12)


def test_spread_factor_reads_the_scene():
    sc = scenes.drop_impact(resolution=12, relax=False)
    sim = dropsph.Simulation(sc)
    x = np.asarray(sim.positions)[sim.fluid()]
    # before contact the drop is above the band
    assert x[:, 1].min() > 1.5 * sc.dx
    assert analysis.spread_factor(sim) == 0.0
    moved = x.copy()
    moved[:, 1] -= x[:, 1].min() - 0.5 * sc.dx  # lowest particle at dx/2: touching
    d = analysis.spread_factor(sim, positions=moved)
    assert d == pytest.approx(analysis.spread_factor(positions=moved, dx=sc.dx, diameter=sc.meta["diameter"]))
    assert 0 < d < 1.0


def test_rioboo_helpers():
    t = np.linspace(0.01, 0.5, 50)
    dev = analysis.rioboo_deviation(t, 1.1 * analysis.rioboo(t))
    assert dev["max_abs"] == pytest.approx(0.1) and dev["mean"] == pytest.approx(0.1)
    assert dev["n"] == int(np.sum((t >= 0.05) & (t <= 0.3)))
    assert math.isnan(analysis.rioboo_deviation(t, t, window=(2.0, 3.0))["max_abs"])
    c = analysis.beta_max_correlations(483)
    # docs/theory.md §10.1 table
    assert c["clanet"] == pytest.approx(4.22, abs=0.005)
    assert c["laan"] == pytest.approx(4.79, abs=0.005)
    assert c["pasandideh_fard"] == pytest.approx(4.91, abs=0.005)
    c = analysis.beta_max_correlations(760)
    assert (c["clanet"], c["laan"], c["pasandideh_fard"]) == pytest.approx((4.73, 5.25, 5.29), abs=0.006)


# --------------------------------------------------------------------- probes
C0 = 75.0
RHO0 = 1000.0
B = RHO0 * C0**2 / 7


def linear_pressure(x):
    return 400.0 + 2.0e5 * x[:, 0] - 3.0e5 * x[:, 1]


def block_sim(with_wall=False):
    """A 24 x 24 fluid block on the dx lattice whose densities give a linear
    pressure field through the inverse Tait EOS; masses rho_j dx^2 so that
    every volume is exactly dx^2."""
    pts = scenes.lattice_block([0.0, 0.0], [24 * DX, 24 * DX], DX)
    p = linear_pressure(pts)
    rho = RHO0 * (1 + p / B) ** (1 / 7)
    walls = None
    if with_wall:
        walls = scenes.lattice_block([-10 * DX, -3 * DX], [34 * DX, 0.0], DX)
    sc = dropsph.Scene(2, DX, pts, fluid_densities=rho, fluid_masses=rho * DX**2, wall_positions=walls,
                       physics=dropsph.Physics(sound_speed=C0, gravity=(0.0, 0.0)))
    return dropsph.Simulation(sc)


def test_eos_gives_the_linear_field():
    sim = block_sim()
    x = np.asarray(sim.positions)
    np.testing.assert_allclose(np.asarray(sim.pressures), linear_pressure(x), rtol=0, atol=1e-8)


@pytest.mark.parametrize("point", [
    (12 * DX, 12 * DX),        # lattice node (between four particles)
    (11.5 * DX, 9.5 * DX),     # on a particle
    (8 * DX, 15.5 * DX),       # edge midpoint
    (14.5 * DX, 14 * DX),
])
def test_probe_reproduces_a_linear_field_exactly(point):
    sim = block_sim()
    exact = float(linear_pressure(np.array([point]))[0])
    v = analysis.interpolate(sim, point)
    assert v == pytest.approx(exact, rel=1e-12, abs=1e-9)
    # the same through the fluid+wall set when no wall is near
    assert analysis.interpolate(sim, point, particles="all") == pytest.approx(exact, rel=1e-12, abs=1e-9)


def test_probe_constant_field_anywhere():
    """Shepard interpolation is exact for a constant field at any point, even
    where the support is partial."""
    pts = scenes.lattice_block([0.0, 0.0], [10 * DX, 10 * DX], DX)
    rho = np.full(len(pts), RHO0 * (1 + 250.0 / B) ** (1 / 7))
    sim = dropsph.Simulation(dropsph.Scene(2, DX, pts, fluid_densities=rho,
                                           physics=dropsph.Physics(sound_speed=C0, gravity=(0.0, 0.0))))
    rng = np.random.default_rng(3)
    for pt in rng.uniform(0, 10 * DX, size=(10, 2)):
        assert analysis.interpolate(sim, pt) == pytest.approx(250.0, rel=1e-9)


def test_probe_is_nan_without_fluid_support():
    sim = block_sim(with_wall=True)
    # far away from everything
    assert math.isnan(analysis.interpolate(sim, (0.1, 0.1)))
    # outside the block by 2h: no particle in range
    h = sim.smoothing_length
    assert math.isnan(analysis.interpolate(sim, (12 * DX, 24 * DX + 2.01 * h)))
    # at the very edge of the kernel: a thin sliver of support < 0.25
    assert math.isnan(analysis.interpolate(sim, (12 * DX, 24 * DX + 1.5 * h)))
    # inside the wall, far from the fluid: no fluid support for P1/P2, and
    # the wall particles there have no fluid in their kernel either (P3)
    assert math.isnan(analysis.interpolate(sim, (-8 * DX, -1.5 * DX), particles="all"))
    assert math.isnan(analysis.interpolate(sim, (-8 * DX, -1.5 * DX), particles="wall"))
    # below the fluid the wall has fluid support: P3 is a value
    assert math.isfinite(analysis.interpolate(sim, (12 * DX, -0.5 * DX), particles="wall"))


def test_add_probe_records_the_field():
    sim = block_sim()
    pt = (12 * DX, 12 * DX)
    sim.add_probe("c", pt, interval=1e-6)
    sim.add_probe("out", (1.0, 1.0), interval=1e-6)
    t, v = sim.probes()["c"]
    assert t[0] == 0.0
    assert v[0] == pytest.approx(float(linear_pressure(np.array([pt]))[0]), rel=1e-12)
    sim.step(5)
    _, v_out = sim.probes()["out"]
    assert len(v_out) >= 1 and np.all(np.isnan(v_out))


def test_fluid_clusters_of_hand_built_sets():
    """Two separated blobs, one blob, and a chain that breaks: the labels
    count them, largest cluster first."""
    rng = np.random.default_rng(3)
    blob = rng.uniform(0.0, 1.0, (40, 2))
    two = np.vstack([blob, blob[:25] + [3.0, 0.0]])
    labels = analysis.fluid_clusters(two, 0.4)
    assert np.bincount(labels).tolist() == [40, 25]
    assert np.all(labels[:40] == 0) and np.all(labels[40:] == 1)
    assert np.all(analysis.fluid_clusters(blob, 0.4) == 0)
    chain = np.c_[np.arange(10) * 0.1, np.zeros(10)]
    chain[6:, 0] += 0.5
    assert analysis.fluid_clusters(chain, 0.15).tolist() == [0] * 6 + [1] * 4
    three_d = np.vstack([blob @ np.eye(2, 3), blob @ np.eye(2, 3) + [0.0, 0.0, 2.0]])
    assert np.bincount(analysis.fluid_clusters(three_d, 0.4)).tolist() == [40, 40]
