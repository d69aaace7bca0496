"""The physics options are described once, in the core's table
(src/options.rs, ``_core.physics_options()``): ``Physics()`` defaults, its
checks, its docstring, the typed stub and the README table follow it, and
every option travels from ``Physics`` into the engine."""

from __future__ import annotations

import ast
import math
import pathlib
import re

import numpy as np
import pytest

import dropsph
from dropsph import Physics, _core, _options
from dropsph.scene import PHYSICS_DEFAULTS, STANDARD_GRAVITY
from dropsph.scenes import lattice_block, tank_walls

SceneError = dropsph.SceneError
SCHEMA = _core.physics_options()
NAMES = [o["name"] for o in SCHEMA]
KINDS = {"bool", "float", "signed_float", "steps", "choice", "vector"}
STUB = pathlib.Path(dropsph.__file__).with_name("_core.pyi")
README = pathlib.Path(__file__).resolve().parents[1] / "README.md"

DX = 0.01
FLUID = lattice_block([0.0, 0.0], [0.05, 0.05], DX)
WALLS = tank_walls(2, [0.0, 0.0], [0.05, 0.08], DX, 3)


def tiny_scene(physics):
    return dropsph.Scene(2, DX, FLUID, wall_positions=WALLS, physics=physics)


def other_value(o):
    """A valid value other than the default (within the core's ranges)."""
    kind, default = o["kind"], o["default"]
    if kind == "bool":
        return not default
    if kind in ("float", "signed_float"):
        return 0.5 if default is None else default + 0.125
    if kind == "steps":
        return 7
    if kind == "choice":
        return next(c for c in o["choices"] if c != default)
    return (0.0, -1.0)  # vector


# ------------------------------------------------------------- the table
def test_the_table_is_well_formed():
    assert len(set(NAMES)) == len(NAMES)
    assert "surface_tension_model" in NAMES
    for o in SCHEMA:
        assert o["kind"] in KINDS, o
        assert o["doc"] and "\n" not in o["doc"], o["name"]
        assert o["optional"] == (o["default"] is None), o["name"]
        assert bool(o["choices"]) == (o["kind"] == "choice"), o["name"]
        if o["kind"] == "choice":
            assert o["default"] in o["choices"]
        assert o["none_means"]["rule"] in ("itself", "by_choice", "standard_gravity")


def test_physics_defaults_are_the_table_defaults():
    assert list(PHYSICS_DEFAULTS) == NAMES
    assert Physics().to_dict() == {o["name"]: o["default"] for o in SCHEMA}
    assert list(Physics.__slots__) == NAMES
    python_type = {"bool": bool, "float": float, "signed_float": float, "steps": int, "choice": str}
    for o in SCHEMA:
        if o["default"] is not None:
            assert type(o["default"]) is python_type[o["kind"]], o["name"]
    assert STANDARD_GRAVITY == 9.81


def test_none_defaults_are_filled_in_as_the_table_says():
    assert Physics().resolved(2)["gravity"] == [0.0, -9.81]
    assert Physics().resolved(3)["gravity"] == [0.0, 0.0, -9.81]
    assert Physics().resolved(2)["artificial_viscosity"] == 0.0
    assert Physics(formulation="classic").resolved(2)["artificial_viscosity"] == 0.1
    assert Physics(formulation="classic", artificial_viscosity=0.3).resolved(2)["artificial_viscosity"] == 0.3
    assert Physics(gravity=(0.0, 0.0)).resolved(2)["gravity"] == [0.0, 0.0]
    rule = next(o for o in SCHEMA if o["name"] == "artificial_viscosity")["none_means"]
    assert rule == {"rule": "by_choice", "option": "formulation", "values": {"riemann": 0.0, "classic": 0.1}}
    # nothing else is filled in: every other None reaches the core as None
    resolved = Physics().resolved(2)
    for o in SCHEMA:
        if o["none_means"]["rule"] == "itself" and o["optional"]:
            assert resolved[o["name"]] is None, o["name"]


# -------------------------------------------------------- docs and stub
def docstring_parameters(doc):
    """(name, type) of each entry of the numpydoc Parameters section."""
    section = doc.split("Parameters\n----------\n", 1)[1]
    return re.findall(r"^(\w+) : (.+)$", section, re.M)


def test_the_docstring_table_follows_the_table():
    doc = Physics.__doc__
    assert doc.endswith(_options.docstring_parameters())
    entries = docstring_parameters(doc)
    assert [n for n, _ in entries] == NAMES
    for (name, typ), o in zip(entries, SCHEMA):
        assert typ.startswith(_options.type_text(o)), name
        if o["unit"]:
            assert typ.endswith(f"[{o['unit']}]"), name
        if o["kind"] == "choice":
            assert all(f'"{c}"' in typ for c in o["choices"]), name
    assert 'surface_tension_model : {"csf", "iif_paper", "surface_energy"}' in doc


def stub_tree():
    return ast.parse(STUB.read_text())


def stub_class(name):
    return next(n for n in stub_tree().body if isinstance(n, ast.ClassDef) and n.name == name)


def test_the_stub_is_generated_from_the_table():
    text = STUB.read_text()
    _, stale = _options.replace_block(text, _options.STUB_BEGIN, _options.STUB_END, _options.stub_block())
    assert not stale, "python/dropsph/_core.pyi is stale: run python scripts/gen_stub.py"
    fields = {n.target.id: ast.unparse(n.annotation) for n in stub_class("_PhysicsDict").body
              if isinstance(n, ast.AnnAssign)}
    assert list(fields) == NAMES
    for o in SCHEMA:
        if o["kind"] == "choice":
            assert fields[o["name"]] == "Optional[Literal[" + ", ".join(repr(c) for c in o["choices"]) + "]]"
    engine_new = next(n for n in stub_class("Engine").body if isinstance(n, ast.FunctionDef) and n.name == "__new__")
    physics_arg = next(a for a in engine_new.args.kwonlyargs if a.arg == "physics")
    assert ast.unparse(physics_arg.annotation) == "_PhysicsDict"


def test_the_stub_describes_physics_options():
    tree = stub_tree()
    funcs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert ast.unparse(funcs["physics_options"].returns) == "List[_PhysicsOption]"
    all_names = next(n for n in tree.body if isinstance(n, ast.Assign) and n.targets[0].id == "__all__")
    assert "physics_options" in ast.literal_eval(all_names.value)
    option = stub_class("_PhysicsOption")
    keys = {n.target.id: n for n in option.body if isinstance(n, ast.AnnAssign)}
    assert set(keys) == set(SCHEMA[0])
    kinds = ast.literal_eval(keys["kind"].annotation.slice)
    assert set(kinds) == KINDS


@pytest.mark.skipif(not README.exists(), reason="run outside the source tree")
def test_the_readme_table_is_generated_from_the_table():
    text = README.read_text()
    _, stale = _options.replace_block(text, _options.README_BEGIN, _options.README_END, _options.readme_table())
    assert not stale, "README.md's option table is stale: run python scripts/gen_stub.py"
    for name in NAMES:
        assert f"| `{name}` |" in text


# --------------------------------------------------- into the engine
@pytest.mark.parametrize("name", NAMES)
def test_every_option_round_trips_into_the_engine(name):
    o = next(o for o in SCHEMA if o["name"] == name)
    value = other_value(o)
    p = Physics(**{name: value})
    d = p.to_dict()
    assert d[name] == value
    assert Physics(**d) == p
    assert repr(p) == f"Physics({name}={value!r})"
    scene = tiny_scene(p)
    sent = scene.engine_arguments()["physics"]
    assert sent[name] == (list(value) if o["kind"] == "vector" else value)
    sim = dropsph.Simulation(scene)  # the core accepts it
    if name == "sound_speed":
        assert sim.sound_speed == value


@pytest.mark.parametrize("name", NAMES)
def test_the_core_reads_every_option(name):
    # a wrong type sent straight to the engine is rejected naming the option,
    # so the core's loop over the table reaches every key
    args = tiny_scene(Physics()).engine_arguments()
    args["physics"] = dict(args["physics"], **{name: object()})
    with pytest.raises(TypeError, match=f"physics option '{name}'"):
        _core.Engine(**args)


@pytest.mark.parametrize("name", [o["name"] for o in SCHEMA if o["kind"] in ("choice", "steps")])
def test_the_core_checks_the_kind(name):
    o = next(o for o in SCHEMA if o["name"] == name)
    args = tiny_scene(Physics()).engine_arguments()
    args["physics"] = dict(args["physics"], **{name: "nope" if o["kind"] == "choice" else -1})
    with pytest.raises(dropsph.SceneError, match=f"^{name}: must be ") as info:
        _core.Engine(**args)
    assert info.value.field == name


def bad_values(o):
    """(value, exception) pairs ``Physics`` must reject for option ``o``."""
    kind = o["kind"]
    out = [("text", SceneError if kind == "choice" else TypeError)]
    if kind == "choice":
        out.append((None, SceneError))
    elif kind == "bool":
        out += [(1, TypeError), (None, TypeError)]
    elif kind == "steps":
        out += [(1.5, TypeError), (True, TypeError), (-1, SceneError)]
    elif kind == "vector":
        out += [((0.0, 0.0, 0.0, -9.81), SceneError), ((0.0, math.nan), SceneError)]
    else:
        out += [(True, TypeError), (math.inf, SceneError), (math.nan, SceneError)]
        if kind == "float":
            out.append((-1.0, SceneError))
        if not o["optional"]:
            out.append((None, TypeError))
    return out


@pytest.mark.parametrize("name", NAMES)
def test_bad_values_are_rejected_naming_the_option(name):
    o = next(o for o in SCHEMA if o["name"] == name)
    for value, exc in bad_values(o):
        with pytest.raises(exc, match=f"^{name}: "):
            Physics(**{name: value})
        p = Physics()
        with pytest.raises(exc, match=f"^{name}: "):
            setattr(p, name, value)
        assert p == Physics()  # a rejected value changes nothing


def test_messages_are_unchanged():
    cases = [
        (dict(formulation="sph"), SceneError, "formulation: must be one of ('riemann', 'classic'), got 'sph'"),
        (dict(surface_tension_model="iif"), SceneError,
         "surface_tension_model: must be one of ('csf', 'iif_paper', 'surface_energy'), got 'iif'"),
        (dict(energy=1), TypeError, "energy: must be a bool, got int"),
        (dict(shepard_every=2.0), TypeError, "shepard_every: must be an int number of steps, got float"),
        (dict(shepard_every=-3), SceneError, "shepard_every: must be >= 0, got -3"),
        (dict(gravity="down"), TypeError, "gravity: must be a sequence of 2 or 3 numbers in m/s^2, got 'down'"),
        (dict(gravity=(1.0,)), SceneError, "gravity: must be 2 or 3 finite components in m/s^2, got (1.0,)"),
        (dict(cfl="0.3"), TypeError, "cfl: must be a number, got str"),
        (dict(xsph=math.inf), SceneError, "xsph: must be finite, got inf"),
        (dict(damping=-0.5), SceneError, "damping: must be >= 0, got -0.5"),
    ]
    for kw, exc, message in cases:
        with pytest.raises(exc) as info:
            Physics(**kw)
        assert str(info.value) == message
    Physics(background_pressure=-1e3, wall_pressure_floor=-50.0)  # pressures may be negative
    with pytest.raises(SceneError, match=r"^gravty: unknown physics option \(did you mean 'gravity'\?\); known: "):
        Physics(gravty=(0.0, -9.81))
    with pytest.raises(SceneError, match="gravity: needs 2 components for a 2D scene"):
        tiny_scene(Physics(gravity=(0.0, 0.0, -9.81))).engine_arguments()


def test_numpy_scalars_are_accepted_and_converted():
    p = Physics(cfl=np.float32(0.5), shepard_every=np.int64(3), energy=np.bool_(True), gravity=np.array([0, -2]))
    assert (p.cfl, p.shepard_every, p.energy, p.gravity) == (0.5, 3, True, (0.0, -2.0))
    assert type(p.cfl) is float and type(p.shepard_every) is int and type(p.energy) is bool
