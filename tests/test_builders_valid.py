"""Every builder gives a scene that passes its own validation, at any
spacing and size in its documented range (property-based): the walls are
at least ceil(2h/dx) layers thick everywhere, whether or not the spacing
divides the geometry."""

from __future__ import annotations

import warnings

from hypothesis import given, settings, strategies as st

import dropsph
from dropsph import scenes


def _builds(scene):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        dropsph.Simulation(scene)


@settings(max_examples=30, deadline=None)
@given(width=st.floats(0.5, 1.5), height=st.floats(1.0, 2.5), length=st.floats(2.0, 4.5),
       cells=st.floats(12.0, 30.0), ratio=st.sampled_from([1.2, 1.3, 1.5, 1.6]))
def test_dam_break_builds_at_any_spacing(width, height, length, cells, ratio):
    # the spacings the issue found rejected (1/0.015 = 66.7 cells of the
    # 1 m column) are of this kind: the tank is not a whole number of spacings
    length = max(length, width + 0.1)
    _builds(scenes.dam_break(dim=2, column_width=width, column_height=height, tank_length=length,
                             dx=width / cells, smoothing_ratio=ratio))


def test_dam_break_spacings_that_were_rejected():
    for dx in (0.015, 0.013, 0.0175):
        _builds(scenes.dam_break(dim=2, column_width=1.0, column_height=2.0, tank_length=4.0, dx=dx))


@settings(max_examples=20, deadline=None)
@given(width=st.floats(0.1, 0.3), depth=st.floats(0.05, 0.15), cells=st.floats(10.0, 25.0))
def test_hydrostatic_tank_builds_at_any_spacing(width, depth, cells):
    _builds(scenes.hydrostatic_tank(2, width=width, depth=depth, dx=depth / cells))


@settings(max_examples=15, deadline=None)
@given(resolution=st.integers(8, 30), half_width=st.floats(1.5, 4.0), angle=st.floats(30.0, 160.0))
def test_drop_impact_builds_at_any_resolution(resolution, half_width, angle):
    _builds(scenes.drop_impact(resolution=resolution, relax=False, contact_angle=angle,
                               wall_half_width=half_width * 4.2e-3))


@settings(max_examples=15, deadline=None)
@given(cells=st.floats(6.0, 16.0), angle=st.floats(40.0, 150.0))
def test_sessile_drop_builds_at_any_spacing(cells, angle):
    _builds(scenes.sessile_drop(2, 1e-3, 1e-3 / cells, contact_angle=angle))
