"""Bad input: every case raises dropsph.SceneError (a
ValueError) naming the field, before any step runs.

Each case is checked at the Python door (``Scene``/``Physics``), and where
the Python layer converts or passes values through, also at the core's own
validation (by editing a valid Scene's attributes after construction, which
is what a user holding a Scene can do)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph import scenes
from dropsph.scenes import lattice_block, tank_walls

DX = 0.01
FLUID = lattice_block([0.0, 0.0], [0.1, 0.1], DX)  # 10 x 10, lowest row at y = dx/2
WALLS = tank_walls(2, [0.0, 0.0], [0.1, 0.15], DX, 3)  # 3 layers, surface y = 0, x = 0 and 0.1


def make(**kw):
    args = dict(dim=2, dx=DX, fluid_positions=FLUID, wall_positions=WALLS)
    args.update(kw)
    return dropsph.Scene(**args)


def with_row(points, row, value):
    out = np.array(points, dtype=float)
    out[row] = value
    return out


def test_scene_error_is_a_value_error_and_the_valid_scene_builds():
    assert issubclass(dropsph.SceneError, ValueError)
    dropsph.Simulation(make())  # the reference scene itself is valid


# ------------------------------------------------------------- Python door
PYTHON_CASES = {
    "nan position": (dict(fluid_positions=with_row(FLUID, 3, [math.nan, 0.05])), "fluid_positions"),
    "inf position": (dict(fluid_positions=with_row(FLUID, 0, [0.05, math.inf])), "fluid_positions"),
    "nan velocity": (dict(fluid_velocities=with_row(np.zeros_like(FLUID), 5, [math.nan, 0])), "fluid_velocities"),
    "inf density": (dict(fluid_densities=with_row(np.full(len(FLUID), 1000.0), 2, math.inf)), "fluid_densities"),
    "nan mass": (dict(fluid_masses=with_row(np.full(len(FLUID), 0.1), 2, math.nan)), "fluid_masses"),
    "negative mass": (dict(fluid_masses=with_row(np.full(len(FLUID), 0.1), 2, -0.1)), "fluid_masses"),
    "zero density": (dict(fluid_densities=with_row(np.full(len(FLUID), 1000.0), 1, 0.0)), "fluid_densities"),
    "nan wall": (dict(wall_positions=with_row(WALLS, 4, [math.nan, -0.005])), "wall_positions"),
    "zero dx": (dict(dx=0.0), "dx"),
    "negative dx": (dict(dx=-DX), "dx"),
    "nan dx": (dict(dx=math.nan), "dx"),
    "inf dx": (dict(dx=math.inf), "dx"),
    "zero smoothing_ratio (h = 0)": (dict(smoothing_ratio=0.0), "smoothing_ratio"),
    "negative smoothing_ratio": (dict(smoothing_ratio=-1.3), "smoothing_ratio"),
    "nan smoothing_ratio": (dict(smoothing_ratio=math.nan), "smoothing_ratio"),
    "positions (N, 3) in 2D": (dict(fluid_positions=np.zeros((4, 3))), "fluid_positions"),
    "positions 1D": (dict(fluid_positions=np.zeros(8)), "fluid_positions"),
    "positions 3D array": (dict(fluid_positions=np.zeros((2, 2, 2))), "fluid_positions"),
    "velocities wrong rows": (dict(fluid_velocities=np.zeros((3, 2))), "fluid_velocities"),
    "densities (N, 2)": (dict(fluid_densities=np.ones((len(FLUID), 2))), "fluid_densities"),
    "masses wrong length": (dict(fluid_masses=np.ones(len(FLUID) + 1)), "fluid_masses"),
    "walls (M, 3) in 2D": (dict(wall_positions=np.zeros((5, 3))), "wall_positions"),
    "complex dtype": (dict(fluid_positions=FLUID.astype(complex)), "fluid_positions"),
    "string dtype": (dict(fluid_positions=FLUID.astype(str)), "fluid_positions"),
    "object dtype": (dict(fluid_positions=np.array([[0.05, None]], dtype=object)), "fluid_positions"),
    "bool dtype": (dict(fluid_positions=np.ones((4, 2), dtype=bool)), "fluid_positions"),
    "unknown kernel": (dict(kernel="gaussian"), "kernel"),
    "dim 4": (dict(dim=4), "dim"),
    "no fluid": (dict(fluid_positions=np.zeros((0, 2))), "fluid_positions"),
}


@pytest.mark.parametrize("case", list(PYTHON_CASES))
def test_bad_scene_input_raises_scene_error_naming_the_field(case):
    kw, field = PYTHON_CASES[case]
    with pytest.raises(dropsph.SceneError, match=field):
        dropsph.Simulation(make(**kw))


# ---------------------------------------------------------- core validation
CORE_CASES = {
    "nan position": ("fluid_positions", with_row(FLUID, 3, [math.nan, 0.05]), "fluid_positions"),
    "inf velocity": ("fluid_velocities", with_row(np.zeros_like(FLUID), 3, [0.0, -math.inf]), "fluid_velocities"),
    "negative dx": ("dx", -DX, "dx"),
    "zero smoothing_ratio": ("smoothing_ratio", 0.0, "smoothing_ratio"),
    "unknown kernel": ("kernel", "gaussian", "kernel"),
    "positions (N, 3)": ("fluid_positions", np.zeros((4, 3)), "fluid_positions"),
    "densities too short": ("fluid_densities", np.ones(3), "fluid_densities"),
}


@pytest.mark.parametrize("case", list(CORE_CASES))
def test_core_validates_on_its_own(case):
    attr, value, field = CORE_CASES[case]
    scene = make()
    setattr(scene, attr, value)  # bypasses the Python checks
    with pytest.raises(dropsph.SceneError, match=field):
        dropsph.Simulation(scene)


# ------------------------------------------------------------------ walls
def test_fluid_on_a_wall_particle_is_rejected():
    bad = np.vstack([FLUID, WALLS[10]])
    with pytest.raises(dropsph.SceneError, match="fluid_positions"):
        dropsph.Simulation(make(fluid_positions=bad))


def test_fluid_just_below_the_wall_surface_is_rejected():
    # wall surface y_s = 0; top wall layer at y = -dx/2 on x = (i + 1/2) dx
    bad = np.vstack([FLUID[FLUID[:, 1] > DX], [[0.055, -0.2 * DX]]])
    with pytest.raises(dropsph.SceneError, match="fluid_positions"):
        dropsph.Simulation(make(fluid_positions=bad))


def test_fluid_below_the_wall_surface_between_wall_columns_is_rejected():
    # y = -dx/4 is below the floor surface y_s = 0, at x = 5 dx halfway
    # between two wall columns: 0.56 dx from the nearest wall particle
    bad = np.vstack([FLUID[FLUID[:, 1] > DX], [[5 * DX, -0.25 * DX]]])
    with pytest.raises(dropsph.SceneError, match="fluid_positions"):
        dropsph.Simulation(make(fluid_positions=bad))


def test_fluid_inside_the_wall_slab_off_the_wall_lattice_is_rejected():
    # inside the 3-layer floor, at the centre of four wall particles
    # (0.71 dx from each): still inside the wall
    bad = np.vstack([FLUID, [[5 * DX, -DX]]])
    with pytest.raises(dropsph.SceneError, match="fluid_positions"):
        dropsph.Simulation(make(fluid_positions=bad))


@pytest.mark.parametrize("layers", [1, 2])
def test_too_few_wall_layers_are_rejected(layers):
    # h = 1.3 dx needs ceil(2h/dx) = 3 layers (docs/theory.md §8)
    thin = tank_walls(2, [0.0, 0.0], [0.1, 0.15], DX, layers)
    with pytest.raises(dropsph.SceneError, match="wall_positions"):
        dropsph.Simulation(make(wall_positions=thin))


def test_wall_layers_follow_the_smoothing_length():
    # h = 1.6 dx needs 4 layers: the 3-layer tank is then too thin
    with pytest.raises(dropsph.SceneError, match="wall_positions"):
        dropsph.Simulation(make(smoothing_ratio=1.6))
    thick = tank_walls(2, [0.0, 0.0], [0.1, 0.15], DX, 4)
    dropsph.Simulation(make(smoothing_ratio=1.6, wall_positions=thick))


# ----------------------------------------------------------------- physics
PHYSICS_CASES = {
    "unknown option": (dict(no_such_option=1.0), "no_such_option"),
    "misspelt option": (dict(gravty=(0.0, -9.81)), "gravty"),
    "unknown formulation": (dict(formulation="sph"), "formulation"),
    "unknown wall_slip": (dict(wall_slip="partial"), "wall_slip"),
    "unknown integrator": (dict(integrator="euler"), "integrator"),
    "nan cfl": (dict(cfl=math.nan), "cfl"),
    "negative shepard_every": (dict(shepard_every=-1), "shepard_every"),
    "negative viscosity": (dict(viscosity=-1e-3), "viscosity"),
    "inf sound_speed": (dict(sound_speed=math.inf), "sound_speed"),
    "gravity with 4 components": (dict(gravity=(0.0, 0.0, 0.0, -9.81)), "gravity"),
    "nan gravity": (dict(gravity=(0.0, math.nan)), "gravity"),
}


@pytest.mark.parametrize("case", list(PHYSICS_CASES))
def test_bad_physics_option_raises_scene_error_naming_it(case):
    kw, field = PHYSICS_CASES[case]
    with pytest.raises(dropsph.SceneError, match=field):
        dropsph.Simulation(make(physics=dropsph.Physics(**kw)))


@pytest.mark.parametrize("kw, field", [
    (dict(cfl=0.0), "cfl"),  # accepted by Physics (>= 0) but a zero time step is meaningless
    (dict(cfl=2.0), "cfl"),
    (dict(gravity=(0.0, 0.0, -9.81)), "gravity"),  # 3 components for a 2D scene
])
def test_physics_rejected_by_the_scene_names_the_field(kw, field):
    with pytest.raises(dropsph.SceneError, match=field):
        dropsph.Simulation(make(physics=dropsph.Physics(**kw)))


def test_unknown_physics_option_reaching_the_core_is_rejected():
    args = make().engine_arguments()
    args["physics"] = dict(args["physics"], bogus_switch=True)
    with pytest.raises(dropsph.SceneError, match="bogus_switch"):
        dropsph._core.Engine(**args)


@pytest.mark.parametrize("builder", [scenes.hydrostatic_tank, scenes.dam_break, scenes.water_hammer])
def test_scene_builders_reject_unknown_options(builder):
    with pytest.raises(dropsph.SceneError, match="bogus"):
        builder(dx=0.01, bogus=1.0)


def test_builders_reject_non_positive_dx():
    for builder in (scenes.hydrostatic_tank, scenes.dam_break, scenes.taylor_green, scenes.water_hammer):
        with pytest.raises(dropsph.SceneError, match="dx"):
            builder(dx=-0.01)
