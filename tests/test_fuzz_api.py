"""Property-based fuzzing of the Python API. Whatever a user
passes, a scene either runs a few steps with finite state or is rejected
with SceneError/TypeError; nothing crashes the interpreter or hangs."""

import math
import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dropsph
from dropsph import Physics, Scene, Simulation

finite_or_not = st.one_of(st.floats(-1e3, 1e3), st.just(math.nan), st.just(math.inf), st.just(-math.inf))
numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5), st.just(None),
                    st.text(max_size=3), st.booleans())


@st.composite
def scenes(draw):
    dim = draw(st.sampled_from([2, 3, 1, 4, 2.5, "2"]))
    n = draw(st.integers(0, 30))
    d = dim if dim in (2, 3) else 2
    shape = draw(st.sampled_from([(n, d), (n, d + 1), (n,), (d, n)]))
    dtype = draw(st.sampled_from([np.float64, np.float32, np.int64, np.complex128, object]))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    x = rng.uniform(-0.05, 0.05, size=shape)
    if draw(st.booleans()) and x.size:
        x.flat[draw(st.integers(0, x.size - 1))] = draw(finite_or_not)
    try:
        # NaN or inf cast to int is part of the garbage drawn, not a finding
        with np.errstate(invalid="ignore", over="ignore"):
            x = x.astype(dtype)
    except (TypeError, ValueError):
        pass
    dx = draw(st.one_of(st.floats(-0.1, 0.1), st.just(0.01), numbers))
    physics_kwargs = draw(st.dictionaries(
        st.sampled_from(["cfl", "viscosity", "xsph", "shepard_every", "formulation", "sound_speed", "gravity",
                         "surface_tension", "bogus_option", "kernel"]),
        numbers, max_size=3))
    walls = draw(st.sampled_from([None, "good", "thin", "random"]))
    kernel = draw(st.sampled_from(["cubic", "wendland", "quintic", 3]))
    return dim, x, dx, physics_kwargs, walls, kernel


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_random_scenes_run_or_raise_cleanly(args):
    dim, x, dx, physics_kwargs, walls, kernel = args
    try:
        phys = Physics(sound_speed=10.0, **physics_kwargs)
        w = None
        if walls == "good" and dim == 2:
            w = dropsph.scenes.tank_walls(2, [-0.1, -0.1], [0.1, 0.1], 0.01, 3)
        elif walls == "thin" and dim == 2:
            w = dropsph.scenes.tank_walls(2, [-0.1, -0.1], [0.1, 0.1], 0.01, 1)
        elif walls == "random":
            w = np.random.default_rng(1).uniform(-0.2, 0.2, size=(10, 2))
        sc = Scene(dim, dx, x, wall_positions=w, kernel=kernel, physics=phys)
        sim = Simulation(sc)
    except (dropsph.SceneError, TypeError):
        return
    except (dropsph.DivergenceError, dropsph.StabilityError) as exc:
        assert str(exc)  # a named error before the first step is a clean rejection
        return
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            sim.step(3)
        except (dropsph.StabilityError, dropsph.DivergenceError):
            pass
    for a in (sim.positions, sim.velocities, sim.densities, sim.pressures):
        assert np.all(np.isfinite(a))


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(["step", "run", "set_velocities", "add_probe"]), numbers)
def test_random_method_arguments_raise_cleanly(method, value):
    sim = Simulation(Scene(2, 0.01, dropsph.scenes.lattice_block([0, 0], [0.05, 0.05], 0.01),
                           physics=Physics(sound_speed=10.0, gravity=(0.0, 0.0))))
    try:
        if method == "step":
            sim.step(value if not isinstance(value, int) or value < 5 else 5)
        elif method == "run":
            sim.run(value if not isinstance(value, (int, float)) or value is None or not value == value or value < 1e-3 else 1e-3)
        elif method == "set_velocities":
            sim.set_velocities(np.full((sim.n_fluid, 2), value) if not isinstance(value, str) else value)
        else:
            sim.add_probe("p", [value, value])
    except (dropsph.SceneError, TypeError, ValueError):
        pass
    assert np.all(np.isfinite(sim.positions))
