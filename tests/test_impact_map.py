"""The impact map: its detectors on inputs with a known answer, the map at a
tiny size, and the regime it finds for the We 10 drop on a neutral and a
superhydrophobic wall (docs/theory.md §11.9)."""

import math

import numpy as np
import pytest

from dropsph import analysis, impact_map, liquids, regimes, scenes


def test_fragments_of_hand_built_sets():
    drop = np.array([(i * 0.1, j * 0.1) for i in range(-5, 6) for j in range(3)])
    far = np.array([(2.0 + 0.1 * i, 0.5) for i in range(3)])
    near = np.array([(-0.3, 0.8)])
    x = np.vstack([drop, far, near])
    labels = analysis.fluid_clusters(x, 0.15)
    assert np.bincount(labels).tolist() == [33, 3, 1]
    d = regimes.fragment_distances(x, labels)
    assert d == pytest.approx([2.1, 0.3])
    assert regimes.splash_fragments(d, 1.0) == 1
    assert regimes.fragment_distances(x, labels, min_particles=3) == pytest.approx([2.1])
    # a chain that breaks: one cluster, then two
    chain = np.array([(0.1 * i, 0.0) for i in range(10)])
    assert regimes.main_liquid(analysis.fluid_clusters(chain, 0.15)).all()
    broken = chain.copy()
    broken[7:, 0] += 0.5
    labels = analysis.fluid_clusters(broken, 0.15)
    assert regimes.fragment_distances(broken, labels) == pytest.approx([1.3])


def test_recoil_and_contact_time_of_synthetic_series():
    t = np.linspace(0, 12, 121)
    spread = 3.0 * np.sin(np.minimum(t, 2.0) * math.pi / 4) * np.exp(-0.1 * np.maximum(t - 2, 0))
    beta, t_max = regimes.max_spread(t, spread)
    assert beta == pytest.approx(3.0) and t_max == pytest.approx(2.0)
    assert regimes.recoil_ratio(t, spread) == pytest.approx(math.exp(-0.8), rel=1e-9)
    assert regimes.recoils(t, spread)
    flat = np.minimum(t, 2.0)
    assert not regimes.recoils(t, flat) and regimes.recoil_ratio(t, flat) == pytest.approx(1.0)
    assert math.isnan(regimes.recoil_ratio(t[t < 8], spread[t < 8]))
    # lowest height: on the wall from t* 0.5 to 4.0, then off
    lowest = np.where((t >= 0.5) & (t < 4.0), 0.0, 1.0)
    assert regimes.contact_time(t, lowest, lift=0.5) == pytest.approx(4.0)
    assert math.isnan(regimes.contact_time(t, np.zeros_like(t), lift=0.5))
    # a drop that lands again and spreads further: beta_max is the first contact's
    again = np.where(t < 4.0, spread, 4.0)
    assert regimes.max_spread(t, again, before=4.0) == pytest.approx((3.0, 2.0))
    assert regimes.max_spread(t, again)[0] == 4.0
    assert regimes.regime(0, 4.0, True) == "rebound"
    assert regimes.regime(2, math.nan, True) == "splash"
    assert regimes.regime(0, math.nan, True) == "recoil"
    assert regimes.regime(0, math.nan, False) == "deposition"


@pytest.mark.parametrize("dim, tol", [(2, 0.08), (3, 0.12)])
def test_interface_area_of_a_drop(dim, tol):
    """The free-surface count gives a disc's perimeter and a sphere's area."""
    dx = 1e-4
    for n in (8, 12):
        x = scenes.drop_particles(dim, n * dx, dx)
        a_lv, a_sl = regimes.interface_areas(x, None, dx, 1.3 * dx, wall_surface=-1.0)
        exact = 2 * math.pi * n * dx if dim == 2 else 4 * math.pi * (n * dx) ** 2
        assert a_lv == pytest.approx(exact, rel=tol) and a_sl == 0.0


def test_interface_areas_of_a_film_on_a_wall():
    """A film 40 dx long and 3 rows thick: its top and ends are free surface
    (46 dx, counted 44 dx: the two lower corners sit in wall neighbours),
    its underside is wetted (40 dx)."""
    dx = 1e-4
    film = np.array([(i * dx, (j + 0.5) * dx) for i in range(40) for j in range(3)])
    wall = np.array([(i * dx, -(k + 0.5) * dx) for i in range(-10, 50) for k in range(4)])
    a_lv, a_sl = regimes.interface_areas(film, wall, dx, 1.3 * dx)
    assert a_lv == pytest.approx(46 * dx, rel=0.1)
    assert a_sl == pytest.approx(40 * dx)


def test_energy_budget_adds_up():
    shares = regimes.energy_budget(2.0, 0.5, 1.0, 1.6, potential0=0.2, potential=0.0)
    assert shares["kinetic"] == 0.25 and shares["surface"] == pytest.approx(0.3)
    assert shares["gravity"] == pytest.approx(0.1)
    assert shares["kinetic"] + shares["surface"] + shares["dissipated"] == pytest.approx(1 + shares["gravity"])
    assert regimes.surface_energy(1.0, 0.5, 0.07, 90.0) == pytest.approx(0.07)


def test_liquids_span_the_ohnesorge_number():
    oh = {name: lq.ohnesorge(impact_map.PAPER_DIAMETER) for name, lq in liquids.LIQUIDS.items()}
    assert oh["water"] == pytest.approx(0.0018, rel=0.05)
    assert oh["glycerol80"] > 0.09 and oh["ethanol"] == pytest.approx(0.0044, rel=0.05)
    with pytest.raises(ValueError, match="presets"):
        liquids.liquid("honey")


def test_reference_correlations():
    """Richard et al.'s contact time is sqrt(We)-proportional in t*."""
    water = liquids.liquid("water")
    d = impact_map.PAPER_DIAMETER
    tau = regimes.richard_contact_time(water.density, d / 2, water.surface_tension)
    assert tau * water.impact_speed(10, d) / d == pytest.approx(2.6 * math.sqrt(10 / 8), rel=1e-9)
    assert regimes.mundo_k(100.0, 10000.0) == pytest.approx(100.0)


def test_tiny_map_has_every_column(tmp_path):
    """Two We, one liquid, one wall, 2D D/dx 12, to t* = 1: every column a
    run of that length defines is finite (the recoil ratio needs t* = 10,
    the contact time a rebound), and the table round-trips through Parquet."""
    frame = impact_map.impact_map(we=(10, 100), liquids=("water",), contact_angles=(90.0,), resolutions=(12,),
                                  t_end_star=1.0, sample_dt_star=0.25, max_workers=2, out=str(tmp_path),
                                  progress=False)
    assert list(frame.we) == [10.0, 100.0] and (frame.error == "").all(), frame.error.tolist()
    for col in ("beta_max", "t_star_beta_max", "energy_kinetic", "energy_surface", "energy_dissipated",
                "oh", "re", "run_time_s", "particle_steps_per_s"):
        assert np.isfinite(frame[col]).all(), col
    assert set(frame.regime) <= {"splash", "rebound", "recoil", "deposition"}
    import pandas as pd

    again = pd.read_parquet(tmp_path / "impact_map.parquet")
    assert again.shape == frame.shape and (tmp_path / "impact_map.csv").exists()
    refs = impact_map.correlations(frame)
    assert np.isfinite(refs[["beta_laan", "beta_clanet", "contact_time_richard_star", "mundo_k"]]).all().all()


@pytest.mark.parametrize("theta, rebounds", [(160.0, True), (90.0, False)])
def test_we10_rebounds_only_from_the_superhydrophobic_wall(theta, rebounds):
    """In 2D at D/dx 20 the We 10 water drop leaves a 160 deg wall and stays
    on a 90 deg one, where it recoils (measured: off the wall at t* 5.5 on
    160 deg; on 90 deg beta_max 3.84 and D*(10) 0.57 beta_max)."""
    row = impact_map.impact_case(10.0, contact_angle=theta, t_end_star=8.0, sample_dt_star=0.25)
    assert row["error"] == ""
    assert row["rebounds"] is rebounds, row
    if not rebounds:
        assert row["recoils"] and row["regime"] == "recoil"
