"""The :class:`Simulation`: a scene being stepped by the Rust core."""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core
from .scene import Scene


class Simulation:
    """A running simulation of a :class:`Scene`.

    The particle arrays (``positions``, ``velocities``, ``densities``,
    ``pressures``, ``masses``, ``kinds``, ``ids``, ``energies``) are
    zero-copy, read-only, live numpy views of the core's buffers: a view
    taken once shows later steps, and keeps the core alive. Fluid particles
    come first (``kinds == 0``), then wall particles (``kinds == 1``).

    Parameters
    ----------
    scene : Scene
        The scene to run; validated before any step.
    """

    def __init__(self, scene: Scene) -> None:
        if not isinstance(scene, Scene):
            raise TypeError(f"scene: must be a dropsph.Scene, got {type(scene).__name__}")
        self.scene = scene
        self._engine = _core.Engine(**scene.engine_arguments())
        self._probes: Dict[str, Dict[str, Any]] = {}
        self._probe_interval: Optional[float] = None
        self._next_sample = 0.0

    # ------------------------------------------------------------------ stepping
    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps (GIL released; Ctrl-C honoured between steps)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise TypeError(f"n: must be a non-negative int, got {n!r}")
        if not self._probes:
            self._engine.step(int(n))
            return
        for _ in range(int(n)):
            self._engine.step(1)
            self._maybe_sample()

    def run(self, t_end: float, progress: bool = False, max_steps: Optional[int] = None) -> int:
        """Step until ``time >= t_end`` (s); returns the number of steps.

        Parameters
        ----------
        t_end : float
            End time in s (absolute simulation time).
        progress : bool
            Show a tqdm progress bar.
        max_steps : int, optional
            Stop after this many steps even if ``t_end`` is not reached.
        """
        if isinstance(t_end, bool) or not isinstance(t_end, (int, float, np.integer, np.floating)):
            raise TypeError(f"t_end: must be a number of seconds, got {type(t_end).__name__}")
        if not math.isfinite(t_end):
            raise _core.SceneError(f"t_end: must be finite, got {t_end}")
        limit = (1 << 63) if max_steps is None else int(max_steps)
        bar = None
        if progress:
            from tqdm.auto import tqdm

            bar = tqdm(total=max(t_end - self.time, 0.0), unit="s", unit_scale=True, desc=self.scene.name)
        taken = 0
        try:
            while self.time < t_end * (1 - 1e-12) and taken < limit:
                target = t_end
                if self._probes and self._probe_interval is not None:
                    target = min(t_end, self._next_sample)
                t0 = self.time
                n = self._engine.run_until(float(target), min(limit - taken, 1 << 62))
                taken += n
                if self._probes:
                    self._maybe_sample()
                if bar is not None:
                    bar.update(self.time - t0)
                if n == 0 and self.time < target * (1 - 1e-12):
                    break
        finally:
            if bar is not None:
                bar.close()
        return taken

    # ---------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """Simulation time in s."""
        return float(self._engine.time)

    @property
    def dt(self) -> float:
        """The time step (s) the next step will use."""
        return float(self._engine.dt)

    @property
    def steps(self) -> int:
        """Completed steps."""
        return int(self._engine.steps)

    @property
    def dim(self) -> int:
        return int(self._engine.dim)

    @property
    def n_particles(self) -> int:
        """Fluid plus wall particles."""
        return int(self._engine.n_particles)

    @property
    def n_fluid(self) -> int:
        return int(self._engine.n_fluid)

    @property
    def sound_speed(self) -> float:
        """The artificial sound speed c0 in m/s."""
        return float(self._engine.sound_speed)

    @property
    def smoothing_length(self) -> float:
        """h in m."""
        return float(self._engine.smoothing_length)

    @property
    def iif_strengths(self) -> Tuple[float, float]:
        """(s_ff, s_fw): IIF pair strengths (N, or N/m in 2D) chosen from sigma."""
        return tuple(self._engine.iif_strengths)  # type: ignore[return-value]

    positions = property(lambda self: self._engine.positions, doc="(N, dim) positions in m (read-only view).")
    velocities = property(lambda self: self._engine.velocities, doc="(N, dim) velocities in m/s (read-only view).")
    densities = property(lambda self: self._engine.densities, doc="(N,) densities in kg/m^3 (read-only view).")
    pressures = property(lambda self: self._engine.pressures, doc="(N,) pressures in Pa (read-only view).")
    masses = property(lambda self: self._engine.masses, doc="(N,) masses in kg (kg/m in 2D) (read-only view).")
    kinds = property(lambda self: self._engine.kinds, doc="(N,) uint8: 0 fluid, 1 wall (read-only view).")
    ids = property(lambda self: self._engine.ids, doc="(N,) stable uint64 particle ids (read-only view).")
    energies = property(
        lambda self: self._engine.energies,
        doc="(N,) specific internal energy in J/kg, or None when Physics(energy=False).",
    )

    def set_velocities(self, velocities: Any) -> None:
        """Replace the fluid velocities, shape (n_fluid, dim), in m/s."""
        a = np.asarray(velocities)
        if a.dtype.kind not in "fiu":
            raise _core.SceneError(f"velocities: must be a real numeric array, got dtype {a.dtype}")
        self._engine.set_velocities(np.ascontiguousarray(a, dtype=np.float64))

    # ---------------------------------------------------------- introspection
    def timings(self) -> Dict[str, Tuple[float, int]]:
        """``{pass_name: (seconds, calls)}`` accumulated since construction."""
        return dict(self._engine.timings())

    def reset_timings(self) -> None:
        self._engine.reset_timings()

    def passes(self) -> List[Tuple[str, List[str]]]:
        """The passes this scene runs, in order, each with the effects it computes."""
        return [(n, list(e)) for n, e in self._engine.passes()]

    def diagnostics(self) -> Dict[str, Any]:
        """Hazard counters and time-step information."""
        return dict(self._engine.diagnostics())

    def kinetic_energy(self) -> float:
        """Fluid kinetic energy in J (J/m in 2D)."""
        return float(self._engine.kinetic_energy())

    def total_energy(self) -> float:
        """Kinetic + internal + gravitational + IIF surface potential, J (J/m in 2D)."""
        return float(self._engine.total_energy())

    def fluid(self) -> np.ndarray:
        """Boolean mask of fluid particles."""
        return np.asarray(self.kinds) == 0

    # ----------------------------------------------------------------- probes
    def add_probe(
        self,
        name: str,
        point: Sequence[float],
        quantity: str = "pressure",
        particles: str = "fluid",
        interval: Optional[float] = None,
        min_support: float = 0.25,
    ) -> None:
        """Record a Shepard-interpolated quantity at a fixed point during runs.

        Parameters
        ----------
        name : str
            Probe label.
        point : sequence of float
            Position in m.
        quantity : {"pressure", "density"}
            What to sample.
        particles : {"fluid", "wall", "all"}
            Which particles enter the interpolation (PHYSICS.md 10.3).
        interval : float, optional
            Sampling interval in s (shared by all probes; default 20 dt).
        min_support : float
            Report NaN when the fluid Shepard sum is below this.
        """
        if quantity not in ("pressure", "density"):
            raise _core.SceneError(f"quantity: must be 'pressure' or 'density', got {quantity!r}")
        if particles not in ("fluid", "wall", "all"):
            raise _core.SceneError(f"particles: must be 'fluid', 'wall' or 'all', got {particles!r}")
        p = np.asarray(point, dtype=float)
        if p.shape != (self.dim,) or not np.all(np.isfinite(p)):
            raise _core.SceneError(f"point: must be {self.dim} finite coordinates, got {point!r}")
        if interval is not None:
            if not (interval > 0 and math.isfinite(interval)):
                raise _core.SceneError(f"interval: must be a positive time in s, got {interval}")
            self._probe_interval = float(interval)
        elif self._probe_interval is None:
            self._probe_interval = 20 * self.dt
        self._probes[name] = dict(
            point=p, quantity=quantity, particles=particles, min_support=min_support, t=[], v=[]
        )
        if not self._probes or len(self._probes) == 1:
            self._next_sample = self.time
        self._maybe_sample()

    def _maybe_sample(self) -> None:
        if self._probe_interval is None:
            return
        if self.time + 1e-15 >= self._next_sample:
            from .analysis import interpolate

            for pr in self._probes.values():
                v = interpolate(self, pr["point"], pr["quantity"], pr["particles"], pr["min_support"])
                pr["t"].append(self.time)
                pr["v"].append(v)
            while self._next_sample <= self.time + 1e-15:
                self._next_sample += self._probe_interval

    def probes(self) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
        """``{name: (times in s, values)}`` recorded so far."""
        return {k: (np.asarray(p["t"]), np.asarray(p["v"])) for k, p in self._probes.items()}

    def __repr__(self) -> str:
        return f"Simulation({self.scene.name!r}, t={self.time:.4e} s, steps={self.steps}, particles={self.n_particles})"
