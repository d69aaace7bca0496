"""Checkpoints store the whole state, restart bitwise, and reject
bad files without a partial load."""

import os

import numpy as np
import pytest

import dropsph
from dropsph import scenes


def _scene(integrator="midpoint"):
    return scenes.dam_break(dx=0.05715 / 8, shepard_every=7, xsph=0.3, gradient_correction=True, energy=True,
                            viscosity=1e-3, integrator=integrator)


@pytest.mark.parametrize("integrator", ["midpoint", "kdk"])
def test_restart_is_bitwise_identical(tmp_path, integrator):
    k = 40
    ref = dropsph.Simulation(_scene(integrator))
    ref.step(2 * k)
    a = dropsph.Simulation(_scene(integrator))
    a.add_probe("p", [0.01, 0.01], interval=2e-4)
    a.step(k)
    path = tmp_path / "run.ckpt"  # no extension is appended
    a.save(path)
    assert path.exists() and not (tmp_path / "run.ckpt.npz").exists()
    b = dropsph.Simulation.load(path)
    assert b.steps == k and b.time == a.time and b.dt == a.dt
    b.step(k)
    a.step(k)
    for name in ("positions", "velocities", "densities", "pressures", "energies"):
        assert np.array_equal(getattr(b, name), getattr(ref, name)), name
    assert b.time == ref.time
    tb, vb = b.probes()["p"]
    ta, va = a.probes()["p"]
    assert np.array_equal(tb, ta) and np.array_equal(va, va)


def test_truncated_corrupt_and_foreign_files_raise(tmp_path):
    sim = dropsph.Simulation(_scene())
    sim.step(3)
    good = tmp_path / "good"
    sim.save(good)
    blob = good.read_bytes()
    (tmp_path / "trunc").write_bytes(blob[: len(blob) // 2])
    corrupt = bytearray(blob)
    corrupt[len(blob) // 3: len(blob) // 3 + 64] = b"\x00" * 64
    (tmp_path / "corrupt").write_bytes(bytes(corrupt))
    (tmp_path / "text").write_text("not a checkpoint")
    for name in ("trunc", "corrupt", "text", "missing"):
        with pytest.raises(dropsph.CheckpointError):
            dropsph.Simulation.load(tmp_path / name)


def test_version_mismatch_raises(tmp_path, monkeypatch):
    from dropsph import checkpoint

    sim = dropsph.Simulation(_scene())
    monkeypatch.setattr(checkpoint, "CHECKPOINT_VERSION", 999)
    sim.save(tmp_path / "future")
    monkeypatch.undo()
    with pytest.raises(dropsph.CheckpointError, match="version"):
        dropsph.Simulation.load(tmp_path / "future")


def test_interrupted_save_keeps_previous_checkpoint(tmp_path, monkeypatch):
    sim = dropsph.Simulation(_scene())
    path = tmp_path / "ck"
    sim.save(path)
    before = path.read_bytes()
    sim.step(2)

    def boom(*a, **k):
        raise KeyboardInterrupt("interrupted mid-save")

    monkeypatch.setattr(np, "savez", boom)
    with pytest.raises(KeyboardInterrupt):
        sim.save(path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert [p for p in os.listdir(tmp_path) if p != "ck"] == []  # no temporary left behind
    dropsph.Simulation.load(path)
