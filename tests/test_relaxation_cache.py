"""The relaxed drop of ``scenes.drop_impact`` comes from a disk cache keyed by
a content hash: a hit is bitwise the scene a fresh relaxation gives, a
different input never hits, and a corrupt, truncated or unwritable cache
falls back to relaxing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dropsph import relaxation, scenes

ARRAYS = ("fluid_positions", "fluid_velocities", "fluid_densities", "fluid_masses", "wall_positions")


def _build(dim=2, **kw):
    kw.setdefault("resolution", 12 if dim == 2 else 8)
    kw.setdefault("relax_time", 5e-5)
    return scenes.drop_impact(dim=dim, **kw)


def _assert_same_scene(a, b):
    for name in ARRAYS:
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name
    assert a.physics == b.physics
    assert a.meta.keys() == b.meta.keys()
    for k in a.meta:
        assert np.array_equal(a.meta[k], b.meta[k]), k


def _entries(folder: Path):
    return sorted((folder / "relaxed").glob("*.npz"))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("DROPSPH_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def _count_relaxations(monkeypatch):
    """A list that gets one entry per relaxation run."""
    from dropsph import simulation

    runs = []

    class Counting(simulation.Simulation):
        def run(self, *a, **k):
            runs.append(1)
            return super().run(*a, **k)

    monkeypatch.setattr(simulation, "Simulation", Counting)
    return runs


@pytest.mark.parametrize("dim", [2, 3])
def test_cache_hit_is_bitwise_a_fresh_relaxation(cache, monkeypatch, dim):
    runs = _count_relaxations(monkeypatch)
    fresh = _build(dim, relax_cache=False)
    assert runs == [1] and not _entries(cache)
    first = _build(dim)
    assert runs == [1, 1] and len(_entries(cache)) == 1
    second = _build(dim)
    assert runs == [1, 1], "the second build relaxed again instead of reading the cache"
    _assert_same_scene(fresh, first)
    _assert_same_scene(fresh, second)


def test_every_input_of_the_relaxation_is_in_the_key(cache):
    base = _build()
    _build(resolution=14)
    _build(kernel="wendland")
    _build(we=600.0)  # the impact speed: not part of the relaxation, same entry
    _build(viscosity=2e-3)
    _build(relax_time=6e-5)
    _build(surface_tension_model="csf")
    assert len(_entries(cache)) == 6
    _assert_same_scene(base, _build())
    assert len(_entries(cache)) == 6


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty", "other_key"])
def test_damaged_entry_is_relaxed_again(cache, monkeypatch, damage):
    fresh = _build(relax_cache=False)
    _build()
    (entry,) = _entries(cache)
    data = entry.read_bytes()
    if damage == "garbage":
        entry.write_bytes(b"not a cache entry" * 50)
    elif damage == "truncated":
        entry.write_bytes(data[: len(data) // 2])
    elif damage == "empty":
        entry.write_bytes(b"")
    else:
        _build(resolution=14)
        (other_entry,) = [e for e in _entries(cache) if e != entry]
        entry.write_bytes(other_entry.read_bytes())
    runs = _count_relaxations(monkeypatch)
    _assert_same_scene(fresh, _build())
    assert runs == [1]
    # the entry was rewritten and serves the next build
    _assert_same_scene(fresh, _build())
    assert runs == [1]


def test_unwritable_cache_still_builds(tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("the cache folder cannot be created below a file")
    monkeypatch.setenv("DROPSPH_CACHE_DIR", str(blocker / "cache"))
    fresh = _build(relax_cache=False)
    _assert_same_scene(fresh, _build())
    _assert_same_scene(fresh, _build())
    assert list(tmp_path.iterdir()) == [blocker]


def test_cache_folder_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("DROPSPH_CACHE_DIR", str(tmp_path / "own"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert relaxation.cache_dir() == tmp_path / "own"
    monkeypatch.delenv("DROPSPH_CACHE_DIR")
    assert relaxation.cache_dir() == tmp_path / "xdg" / "dropsph"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert relaxation.cache_dir() == tmp_path / "home" / ".cache" / "dropsph"
