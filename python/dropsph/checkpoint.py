"""Checkpoints: the full state of a :class:`dropsph.Simulation` in one npz
file, written atomically, and read back so that the run continues bitwise
as if it had not stopped."""

from __future__ import annotations

import json
import math
import os
import tempfile
import zipfile
from typing import Any

import numpy as np

from . import _core
from .scene import Physics, Scene

CHECKPOINT_FORMAT = "dropsph-checkpoint"
#: 2: the recorders (clocks, measures, series) replace the probe list
CHECKPOINT_VERSION = 2


class CheckpointError(ValueError):
    """A checkpoint file is missing, corrupt, truncated or of another version."""


def save(sim: Any, path: "os.PathLike[str] | str") -> None:
    """Write ``sim`` to ``path`` (see :meth:`dropsph.Simulation.save`).

    Parameters
    ----------
    sim : Simulation
        The simulation to save.
    path : str or os.PathLike
        Target file; its folder must exist.
    """

    path = os.fspath(path)
    sc = sim.scene
    dt0, counters = sim._engine.checkpoint_extras()
    energies = sim.energies
    header = dict(
        format=CHECKPOINT_FORMAT, version=CHECKPOINT_VERSION, dropsph=_core.__version__,
        dim=sc.dim, dx=sc.dx, smoothing_ratio=sc.smoothing_ratio, kernel=sc.kernel,
        rest_density=sc.rest_density, physics=sc.physics.to_dict(), name=sc.name,
        periodic=sc.periodic, domain=None if sc.domain is None else [list(map(float, sc.domain[0])), list(map(float, sc.domain[1]))],
        meta=_jsonable(sc.meta), time=sim.time, steps=sim.steps, dt=sim.dt, dt0_acoustic=dt0,
        counters=[int(c) for c in counters],
        guard_limits=dict(sim._engine.guard_limits()),
        retry_state=list(sim._engine.retry_state()),
        recorders=_recorders(sim),
    )
    arrays = dict(
        header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8),
        fluid_positions=sc.fluid_positions, fluid_velocities=sc.fluid_velocities,
        fluid_densities=sc.fluid_densities, fluid_masses=sc.fluid_masses, wall_positions=sc.wall_positions,
        positions=np.array(sim.positions), velocities=np.array(sim.velocities),
        densities=np.array(sim.densities), pressures=np.array(sim.pressures),
        energies=np.zeros(0) if energies is None else np.array(energies),
        neighbour_reference=np.array(sim._engine.neighbour_reference()),
    )
    acc, drho, de, xsph, valid = sim._engine.cached_rates()
    header["rates_valid"] = bool(valid)
    arrays["header"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    arrays.update(rate_acc=np.array(acc, dtype=float).reshape(len(acc), sc.dim), rate_drho=np.array(drho, dtype=float),
                  rate_de=np.array(de, dtype=float),
                  rate_xsph=np.array(xsph, dtype=float).reshape(len(xsph), sc.dim))
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".dropsph-", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **arrays)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise



def _recorders(sim: Any) -> list:
    """The recorders as JSON: each clock, its measures as given, and the
    series recorded so far."""
    out = []
    for name, spec in sim._recorders.items():
        (start, interval, until, next_tick), series = sim._engine.recorded(name)
        values = {k: (list(map(float, t)), list(map(float, v))) for k, t, v in series}
        out.append(dict(name=name, start=start, interval=interval, until=until, next=int(next_tick),
                        measures=[dict(m, t=values[m["name"]][0], v=values[m["name"]][1])
                                  for m in spec["measures"]]))
    return out


def _restore_recorders(sim: Any, recorders: list) -> None:
    # first every clock and measure (adding one may sample it at once),
    # then the saved series and next ticks over whatever that sampled
    for r in recorders:
        sim.add_recorder(r["name"], r["interval"], start=r["start"], until=r["until"])
        for m in r["measures"]:
            sim.observe(r["name"], m["name"], m["measure"], **m["options"])
    for r in recorders:
        sim._engine.restore_recorded(r["name"], int(r["next"]),
                                     [(m["name"], [float(x) for x in m["t"]], [float(x) for x in m["v"]])
                                      for m in r["measures"]])


def load(cls: Any, path: "os.PathLike[str] | str") -> Any:
    """Read a checkpoint into a new ``cls`` (see :meth:`dropsph.Simulation.load`).

    Parameters
    ----------
    cls : type
        :class:`dropsph.Simulation` or a subclass.
    path : str or os.PathLike
        The checkpoint file.

    Returns
    -------
    Simulation
    """

    path = os.fspath(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint file") from None
    except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
        raise CheckpointError(f"{path}: not a readable dropsph checkpoint (corrupt or truncated: {exc})") from None
    try:
        header = json.loads(bytes(data["header"]).decode())
    except Exception:
        raise CheckpointError(f"{path}: checkpoint header missing or corrupt") from None
    if header.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path}: not a dropsph checkpoint")
    if header.get("version") != CHECKPOINT_VERSION:
        raise CheckpointError(
            f"{path}: checkpoint format version {header.get('version')} but this dropsph reads version {CHECKPOINT_VERSION}"
        )
    needed = ("fluid_positions", "fluid_velocities", "fluid_densities", "fluid_masses", "wall_positions",
              "positions", "velocities", "densities", "pressures", "energies")
    missing = [k for k in needed if k not in data]
    if missing:
        raise CheckpointError(f"{path}: checkpoint lacks {', '.join(missing)}")
    dom = header["domain"]
    scene = Scene(
        header["dim"], header["dx"], data["fluid_positions"], data["fluid_velocities"], data["fluid_densities"],
        data["fluid_masses"], data["wall_positions"], header["smoothing_ratio"], header["kernel"],
        header["rest_density"], Physics(**header["physics"]), None if dom is None else (dom[0], dom[1]),
        header["periodic"], header["name"], header["meta"],
    )
    sim = cls(scene)
    try:
        sim._engine.restore_state(
            np.ascontiguousarray(data["positions"], dtype=np.float64),
            np.ascontiguousarray(data["velocities"], dtype=np.float64),
            np.ascontiguousarray(data["densities"], dtype=np.float64),
            np.ascontiguousarray(data["pressures"], dtype=np.float64),
            np.ascontiguousarray(data["energies"], dtype=np.float64),
            float(header["time"]), int(header["steps"]), float(header["dt"]), float(header["dt0_acoustic"]),
            [int(c) for c in header["counters"]],
        )
        # absent from checkpoints written before steps were retried:
        # the defaults and no cap, as those runs had
        if "guard_limits" in header:
            sim._engine.set_guard_limits(**header["guard_limits"])
        if "retry_state" in header:
            dt, cap, retries, retried = header["retry_state"]
            sim._engine.restore_retry_state(float(dt), None if cap is None else float(cap), int(retries),
                                            int(retried))
        if header.get("rates_valid") and "rate_acc" in data:
            sim._engine.restore_rates(
                np.ascontiguousarray(data["rate_acc"], dtype=np.float64),
                np.ascontiguousarray(data["rate_drho"], dtype=np.float64),
                np.ascontiguousarray(data["rate_de"], dtype=np.float64),
                np.ascontiguousarray(data["rate_xsph"], dtype=np.float64),
            )
        ref = data.get("neighbour_reference")
        if ref is not None and ref.size:
            sim._engine.restore_neighbour_reference(np.ascontiguousarray(ref, dtype=np.float64))
    except _core.SceneError as exc:
        raise CheckpointError(f"{path}: {exc}") from None
    _restore_recorders(sim, header.get("recorders", []))
    return sim



def _jsonable(obj: Any) -> Any:
    """Scene meta as JSON (numpy arrays and scalars become lists and floats)."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    return obj
