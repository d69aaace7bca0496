"""ParaView output (VTK unstructured grid of vertex cells, .pvd series)."""

import os

import numpy as np
import pytest

import dropsph
from dropsph import io as dio
from dropsph import scenes

meshio = pytest.importorskip("meshio")


def tiny_tank(**kw):
    return dropsph.Simulation(scenes.hydrostatic_tank(width=0.05, depth=0.04, dx=0.01, **kw))


def same_type(a, t):
    """Same kind and size, either byte order (legacy .vtk is big-endian)."""
    return a.dtype.newbyteorder("=") == np.dtype(t)


def assert_frame_matches(mesh, sim):
    d = sim.dim
    n = sim.n_particles
    assert mesh.points.shape == (n, 3)
    assert np.array_equal(mesh.points[:, :d], np.asarray(sim.positions))
    assert np.all(mesh.points[:, d:] == 0.0)
    assert len(mesh.cells) == 1 and mesh.cells[0].type == "vertex"
    assert np.array_equal(mesh.cells[0].data.ravel(), np.arange(n))
    pd = mesh.point_data
    assert np.array_equal(pd["velocity"][:, :d], np.asarray(sim.velocities))
    assert np.all(pd["velocity"][:, d:] == 0.0)
    for name, arr in (("pressure", sim.pressures), ("density", sim.densities), ("mass", sim.masses)):
        assert same_type(pd[name], np.float64)
        assert np.array_equal(pd[name], np.asarray(arr)), name
    assert same_type(pd["kind"], np.uint8) and np.array_equal(pd["kind"], np.asarray(sim.kinds))
    assert same_type(pd["id"], np.uint64) and np.array_equal(pd["id"], np.asarray(sim.ids))
    if sim.energies is None:
        assert "energy" not in pd
    else:
        assert np.array_equal(pd["energy"], np.asarray(sim.energies))


@pytest.mark.parametrize("suffix", [".vtu", ".vtk"])
def test_write_vtk_round_trips_exactly(tmp_path, suffix):
    sim = tiny_tank()
    sim.step(5)
    path = tmp_path / f"frame{suffix}"
    written = sim.write_vtk(path)
    assert written == str(path.resolve()) and path.exists()
    assert_frame_matches(meshio.read(path), sim)
    assert not [f for f in os.listdir(tmp_path) if f.startswith(".dropsph-")]  # no temporary left


def test_energy_written_when_enabled_and_3d_points(tmp_path):
    sim = dropsph.Simulation(scenes.drop_impact(dim=3, resolution=6, relax=False, energy=True))
    sim.step(2)
    assert sim.energies is not None
    dio.write_vtk(sim, tmp_path / "drop.vtu")
    assert_frame_matches(meshio.read(tmp_path / "drop.vtu"), sim)


def test_series_lists_frames_and_times(tmp_path):
    sim = tiny_tank()
    series = dio.VTKSeries(tmp_path / "vtk", name="tank")
    times = []
    for _ in range(3):
        sim.step(3)
        series.write(sim)
        times.append(sim.time)
        # after every frame the collection on disk is complete
        frames = dio.read_pvd(series.pvd_path)
        assert [t for t, _ in frames] == times
    assert len(series) == 3
    assert [os.path.basename(f) for _, f in frames] == ["tank_00000.vtu", "tank_00001.vtu", "tank_00002.vtu"]
    assert_frame_matches(meshio.read(frames[-1][1]), sim)
    # continuing a collection (e.g. after Simulation.load) keeps the frames
    more = dio.VTKSeries(tmp_path / "vtk", name="tank", append=True)
    sim.step(1)
    more.write(sim)
    assert [t for t, _ in dio.read_pvd(more.pvd_path)] == times + [sim.time]
    # a fresh series replaces the collection
    fresh = dio.VTKSeries(tmp_path / "vtk", name="tank")
    fresh.write(sim, time=1.5)
    assert [(t, os.path.basename(f)) for t, f in dio.read_pvd(fresh.pvd_path)] == [(1.5, "tank_00000.vtu")]


def test_bad_paths_raise_clear_errors(tmp_path):
    sim = tiny_tank()
    with pytest.raises(FileNotFoundError, match="does not exist"):
        sim.write_vtk(tmp_path / "missing" / "a.vtu")
    with pytest.raises(ValueError, match="suffix"):
        sim.write_vtk(tmp_path / "a.txt")
    with pytest.raises(ValueError, match="suffix"):
        sim.write_vtk(tmp_path / "noext")
    (tmp_path / "d.vtu").mkdir()
    with pytest.raises(IsADirectoryError):
        sim.write_vtk(tmp_path / "d.vtu")
    (tmp_path / "file").write_text("x")
    with pytest.raises(NotADirectoryError):
        dio.VTKSeries(tmp_path / "file")
    with pytest.raises(ValueError, match="name"):
        dio.VTKSeries(tmp_path, name="a/b")
    with pytest.raises(FileNotFoundError):
        dio.read_pvd(tmp_path / "none.pvd")
    (tmp_path / "bad.pvd").write_text("<VTKFile type='UnstructuredGrid'/>")
    with pytest.raises(ValueError, match="collection"):
        dio.read_pvd(tmp_path / "bad.pvd")


def test_impact_cli_writes_vtk_frames(tmp_path):
    from dropsph.cli import main

    out = tmp_path / "impact"
    rc = main(["impact", "--we", "483", "--resolution", "8", "--t-end", "0.2", "--out", str(out), "--no-progress",
               "--vtk", "--vtk-dt", "0.1"])
    assert rc == 0
    pvd = out / "vtk" / "we483" / "particles.pvd"
    frames = dio.read_pvd(pvd)
    assert len(frames) >= 3  # t* <= 0 (start), 0, 0.1, 0.2
    assert all(os.path.exists(f) for _, f in frames)
    ts = [t for t, _ in frames]
    assert ts == sorted(ts)
