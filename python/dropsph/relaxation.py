"""Relaxing the fluid of a scene before its run, and the disk cache of
relaxed states.

A drop cut from a lattice or built from shells is not at rest: its
particles rearrange and its pressure settles once it runs. The builders
therefore let the fluid settle first (no gravity, velocities damped every
step, no walls; docs/theory.md §10.2) and start the run from the settled
state. That run costs as much as the first part of the impact itself (most of
the build time of a 3D drop), and it gives the same state every time for the
same input, so the settled state is cached on disk and reused.

The cache key is a SHA-256 over everything that determines the result: the
engine arguments of the relaxation scene (dimension, spacing, kernel, h/dx,
every particle array, every physics option), the duration and damping, the
package version, :data:`RELAXATION_VERSION` and the bytes of the compiled
core (so a rebuilt engine never reuses a state another engine computed). The
result is the same on any number of threads, so the thread count is not part
of it. A cache entry that is missing, unreadable, corrupt or of another key
is recomputed; a cache folder that cannot be written is skipped. The cache
never changes the scene: a hit returns the very arrays a fresh relaxation
gives.

The folder is ``$DROPSPH_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/dropsph``,
else ``~/.cache/dropsph``; relaxed states go to its ``relaxed/`` subfolder
(a few hundred kB per 3D drop). Deleting it is always safe.
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np

from . import _core
from .scene import Scene

RELAXATION_VERSION = 1
"""Version of the relaxation procedure in the cache key: raise it when
:func:`relax_fluid` changes what it computes."""

_FORMAT = "dropsph-relaxed-fluid"


@dataclass(frozen=True)
class RelaxedFluid:
    """The settled fluid of a relaxation run.

    Parameters
    ----------
    positions : numpy.ndarray, shape (n_fluid, dim)
        Positions in m, shifted so that their mean is at the origin.
    densities : numpy.ndarray, shape (n_fluid,)
        Densities in kg/m^3.
    pressures : numpy.ndarray, shape (n_fluid,)
        Pressures in Pa.
    from_cache : bool
        The state was read from the disk cache (not recomputed).
    """

    positions: np.ndarray
    densities: np.ndarray
    pressures: np.ndarray
    from_cache: bool = False


def cache_dir() -> Path:
    """The folder of dropsph's disk cache.

    Returns
    -------
    pathlib.Path
        ``$DROPSPH_CACHE_DIR``, else ``$XDG_CACHE_HOME/dropsph``, else
        ``~/.cache/dropsph`` (it need not exist yet).
    """
    own = os.environ.get("DROPSPH_CACHE_DIR")
    if own:
        return Path(own).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg:
        return Path(xdg).expanduser() / "dropsph"
    return Path.home() / ".cache" / "dropsph"


@functools.lru_cache(maxsize=1)
def _core_fingerprint() -> str:
    """SHA-256 of the compiled core's file (the engine's code version)."""
    digest = hashlib.sha256()
    try:
        with open(_core.__file__, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                digest.update(block)
    except (OSError, AttributeError, TypeError):
        # no file to read (an unusual packaging): the version alone
        digest.update(str(_core.__version__).encode())
    return digest.hexdigest()


def _hash_value(digest: "hashlib._Hash", value: Any) -> None:
    """Feed ``value`` to ``digest`` unambiguously (arrays by dtype, shape
    and bytes; everything else as canonical JSON, floats exact)."""
    if isinstance(value, np.ndarray):
        a = np.ascontiguousarray(value)
        digest.update(f"array:{a.dtype.str}:{a.shape}:".encode())
        digest.update(a.tobytes())
    elif isinstance(value, dict):
        digest.update(b"dict:")
        for k in sorted(value):
            digest.update(json.dumps(str(k)).encode() + b"=")
            _hash_value(digest, value[k])
            digest.update(b";")
    elif isinstance(value, (list, tuple)):
        digest.update(b"list:")
        for v in value:
            _hash_value(digest, v)
            digest.update(b",")
    else:
        if isinstance(value, (np.integer, np.floating, np.bool_)):
            value = value.item()
        digest.update(json.dumps(value, sort_keys=True).encode())


def cache_key(scene: Scene, duration: float, damping: float) -> str:
    """The content hash that names a relaxation's cache entry.

    Parameters
    ----------
    scene : Scene
        The scene to relax (as given to :func:`relax_fluid`).
    duration : float
        Relaxation time in s.
    damping : float
        Velocity damping per step.

    Returns
    -------
    str
        64 hexadecimal digits.
    """
    digest = hashlib.sha256()
    _hash_value(digest, dict(
        format=_FORMAT, relaxation_version=RELAXATION_VERSION, package_version=str(_core.__version__),
        core=_core_fingerprint(), duration=float(duration), damping=float(damping),
        engine=scene.engine_arguments(),
    ))
    return digest.hexdigest()


def _entry(key: str) -> Path:
    return cache_dir() / "relaxed" / f"{key}.npz"


def _load(key: str, n_fluid: int, dim: int) -> Optional[RelaxedFluid]:
    """The cached state of ``key``, or None if absent or not usable."""
    try:
        with np.load(_entry(key), allow_pickle=False) as f:
            if str(f["key"]) != key:
                return None
            x, rho, p = (np.array(f[name], dtype=np.float64) for name in ("positions", "densities", "pressures"))
    except Exception:  # missing, unreadable, truncated, not a zip, wrong fields: relax afresh
        return None
    if x.shape != (n_fluid, dim) or rho.shape != (n_fluid,) or p.shape != (n_fluid,):
        return None
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(rho)) and np.all(np.isfinite(p))):
        return None
    return RelaxedFluid(x, rho, p, from_cache=True)


def _store(key: str, state: RelaxedFluid) -> None:
    """Write the entry atomically (a temporary file renamed into place, so
    a reader never sees half a file); give up silently if the folder cannot
    be written."""
    path = _entry(key)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, prefix=".relaxed-", suffix=".tmp", delete=False) as f:
            tmp = f.name
            np.savez(f, key=np.array(key), positions=state.positions, densities=state.densities,
                     pressures=state.pressures)
        os.chmod(tmp, 0o644)  # a temporary file is private; the entry is an ordinary file
        os.replace(tmp, path)
        tmp = None
    except OSError:
        pass
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


def relax_fluid(scene: Scene, duration: float, damping: float = 0.02, cache: bool = True) -> RelaxedFluid:
    """Let the fluid of ``scene`` settle: run it without gravity, its
    velocities damped by ``damping`` after every step, for ``duration``
    seconds, and return the settled state. Give a scene without walls
    (a free drop): a drop settles alone, and without the wall the run costs
    only the drop's particles.

    With ``cache`` the result is read from, or else written to, the disk
    cache (see the module documentation): a hit is bitwise the state a fresh
    relaxation gives.

    Parameters
    ----------
    scene : Scene
        The scene to relax; its physics is used with gravity off and
        ``damping`` on.
    duration : float
        Relaxation time in s.
    damping : float
        Fraction of the velocity removed after every step.
    cache : bool
        Use the disk cache.

    Returns
    -------
    RelaxedFluid
        Positions (mean at the origin), densities and pressures of the fluid.
    """
    from .simulation import Simulation

    pre = copy.copy(scene)
    pre.physics = scene.physics.replace(gravity=(0.0,) * scene.dim, damping=damping)
    key = cache_key(pre, duration, damping) if cache else ""
    if cache:
        hit = _load(key, pre.n_fluid, pre.dim)
        if hit is not None:
            return hit
    sim = Simulation(pre)
    nf = sim.n_fluid
    sim.run(duration)
    x = np.array(sim.positions[:nf])
    x -= x.mean(axis=0)
    state = RelaxedFluid(x, np.array(sim.densities[:nf]), np.array(sim.pressures[:nf]))
    if cache:
        _store(key, state)
    return state
