"""The :class:`Simulation`: a scene being stepped by the Rust core."""

from __future__ import annotations

import math
import os
import warnings
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _core
from .recording import Recording
from .scene import Scene


class StabilityWarning(UserWarning):
    """A stability guard saw a hazard that is not (yet) fatal: compression
    above 5 %, particles closer than 0.4 dx (docs/theory.md §12)."""


class CalibrationWarning(UserWarning):
    """A pairwise surface-tension model has no measured calibration for the
    scene's (kernel, dimension, h/dx) and uses its mean-field strength."""


def _time_bar(total: float, desc: str, clock: str) -> Any:
    """A tqdm bar whose text is its ``clock`` attribute (the simulated time
    in the run's units) instead of tqdm's counts."""
    from tqdm.auto import tqdm

    class TimeBar(tqdm):  # type: ignore[misc, valid-type]
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            self.clock = clock  # before tqdm's first display
            super().__init__(*args, **kwargs)

        @property
        def format_dict(self) -> Dict[str, Any]:
            d = dict(super().format_dict)
            d["clock"] = self.clock
            return d

    return TimeBar(total=total, desc=desc, bar_format="{l_bar}{bar}| {clock} [{elapsed}<{remaining}]")


class Simulation(Recording):
    """A running simulation of a :class:`Scene`.

    The particle arrays (``positions``, ``velocities``, ``densities``,
    ``pressures``, ``masses``, ``kinds``, ``ids``, ``energies``) are
    zero-copy, read-only, live numpy views of the core's buffers: a view
    taken once shows later steps, and keeps the core alive. Fluid particles
    come first (``kinds == 0``), then wall particles (``kinds == 1``).

    A step that trips a stability guard or produces a non-finite value
    (docs/theory.md §12) is rolled back to its start and retried with half
    the time step, up to ``max_retries`` times (a guard limit, default 3, so
    down to dt/8; see :meth:`set_guard_limits`). Only if the last attempt
    fails too is the :class:`StabilityError` or :class:`DivergenceError`
    raised: it names the hazard or quantity, the particle and the step as
    before, says after how many retries and at which dt it failed (the
    exception's ``retries`` and ``dt`` attributes), and the arrays keep the
    state at the start of that step. After a retried step the next step
    takes at most the dt that worked, and that cap doubles with every step
    that passes until it is above the adaptive dt again (CFL, force, viscous
    and capillary limits), so a transient such as the first contact of an
    impact does not fail the very next step. The retries are counted by
    :meth:`diagnostics` (``step_retries``, ``retried_steps``); a run that
    never needs one is bitwise the same as with ``max_retries=0``, and the
    retry decisions do not depend on the thread count.

    Probes and other recorders, sampled by the core while it steps, come
    from :class:`dropsph.recording.Recording` (:meth:`add_probe`,
    :meth:`add_recorder`, :meth:`observe`, :meth:`recorded`).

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
        self._emit_warnings()
        # what each recorder measures, as given, for checkpoints
        self._recorders: Dict[str, Dict[str, Any]] = {}

    # ------------------------------------------------------------------ stepping
    def step(self, n: int = 1) -> None:
        """Advance ``n`` steps (GIL released; Ctrl-C honoured between steps).

        Parameters
        ----------
        n : int
            Number of steps (each of the adaptive size :attr:`dt`, s).

        Raises
        ------
        StabilityError, DivergenceError
            A guard stopped the step, also after its retries at smaller dt;
            the arrays keep the last good state.
        """
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise TypeError(f"n: must be a non-negative int, got {n!r}")
        try:
            self._engine.step(int(n))
        finally:
            self._emit_warnings()

    def _emit_warnings(self) -> None:
        # one Python warning per hazard per call; the counts are in diagnostics()
        seen = set()
        for hazard, step, message in self._engine.take_warnings():
            if hazard == "calibration":
                warnings.warn(message, CalibrationWarning, stacklevel=3)
            elif hazard not in seen:
                seen.add(hazard)
                warnings.warn(f"step {step}: {message}", StabilityWarning, stacklevel=3)

    def run(self, t_end: float, progress: bool = False, max_steps: Optional[int] = None) -> int:
        """Step until ``time >= t_end`` (s); returns the number of steps.

        Parameters
        ----------
        t_end : float
            End time in s (absolute simulation time).
        progress : bool
            Show a tqdm progress bar of the simulated time: in t* when the
            scene's meta has a ``time_scale`` (t* = (t - impact_time) /
            time_scale, the impact time counting as 0 when absent), else in
            ms below one second and in s above.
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
            # runs last micro- to milliseconds: in seconds with tqdm's own
            # number format the bar read 0.00/0.00 throughout
            unit, scale, origin = self._progress_units(t_end)

            def clock() -> str:
                return f"{unit} = {(self.time - origin) / scale:.4g} / {(t_end - origin) / scale:.4g}"

            bar = _time_bar(max(t_end - self.time, 0.0) / scale, self.scene.name, clock())
        taken = 0
        try:
            # without a bar the core runs to t_end in one call; with one it
            # returns every 1% of the span, on the first step past it, so
            # that the bar does not change the step sizes
            tick = (t_end - self.time) / 100
            while self.time < t_end * (1 - 1e-12) and taken < limit:
                t0 = self.time
                target = t_end if bar is None else min(t_end, t0 + tick)
                n = self._engine.run_until(float(target), min(limit - taken, 1 << 62), until=float(t_end))
                taken += n
                if bar is not None:
                    bar.clock = clock()
                    # the sum of the steps can pass the total by a rounding
                    bar.update(min((self.time - t0) / scale, max(bar.total - bar.n, 0.0)))
                if n == 0:
                    break
        finally:
            if bar is not None:
                bar.close()
            self._emit_warnings()
        return taken

    def _progress_units(self, t_end: float) -> Tuple[str, float, float]:
        """(label, seconds per unit, time shown as 0) of the progress bar."""
        meta = self.scene.meta or {}
        ts = meta.get("time_scale")
        if isinstance(ts, (int, float)) and math.isfinite(ts) and ts > 0:
            origin = meta.get("impact_time", 0.0)
            origin = float(origin) if isinstance(origin, (int, float)) and math.isfinite(origin) else 0.0
            return "t*", float(ts), origin
        return ("t [ms]", 1e-3, 0.0) if abs(t_end) < 1.0 else ("t [s]", 1.0, 0.0)

    # ---------------------------------------------------------------- state
    @property
    def time(self) -> float:
        """Simulation time in s."""
        return float(self._engine.time)

    @property
    def dt(self) -> float:
        """The time step (s) the next step will use: the adaptive dt, or less
        while the run recovers from a retried step (before any retry of its
        own)."""
        return float(self._engine.dt)

    @property
    def steps(self) -> int:
        """Completed steps."""
        return int(self._engine.steps)

    @property
    def dim(self) -> int:
        """Spatial dimension, 2 or 3."""
        return int(self._engine.dim)

    @property
    def n_particles(self) -> int:
        """Fluid plus wall particles."""
        return int(self._engine.n_particles)

    @property
    def n_fluid(self) -> int:
        """Number of fluid particles (they come first in the arrays)."""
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
    virial_pressures = property(
        lambda self: self._engine.virial_pressures,
        doc="(n_fluid,) virial pressure of the pairwise surface-tension model in Pa, "
            "sum_j x_ij . f_ij / (2 D V_i) (read-only view); None unless a pairwise model is on.")
    curvatures = property(
        lambda self: self._engine.curvatures,
        doc="(n_fluid,) CSF curvature div(n^) in 1/m, zero inside the liquid (read-only view); "
            "None unless the CSF model is on.")
    surface_normals = property(
        lambda self: self._engine.surface_normals,
        doc="(n_fluid, dim) CSF colour-gradient normals in 1/m, pointing out of the liquid "
            "(read-only view); None unless the CSF model is on.")
    masses = property(lambda self: self._engine.masses, doc="(N,) masses in kg (kg/m in 2D) (read-only view).")
    kinds = property(lambda self: self._engine.kinds, doc="(N,) uint8: 0 fluid, 1 wall (read-only view).")
    ids = property(lambda self: self._engine.ids, doc="(N,) stable uint64 particle ids (read-only view).")
    energies = property(
        lambda self: self._engine.energies,
        doc="(N,) specific internal energy in J/kg, or None when Physics(energy=False).",
    )

    def set_velocities(self, velocities: Any) -> None:
        """Replace the fluid velocities.

        Parameters
        ----------
        velocities : array_like, shape (n_fluid, dim)
            New fluid velocities in m/s (wall particles are not changed).
        """
        a = np.asarray(velocities)
        if a.dtype.kind not in "fiu":
            raise _core.SceneError(f"velocities: must be a real numeric array, got dtype {a.dtype}")
        if a.shape != (self.n_fluid, self.dim):
            raise _core.SceneError(f"velocities: must have shape ({self.n_fluid}, {self.dim}), got {a.shape}")
        self._engine.set_velocities(np.ascontiguousarray(a, dtype=np.float64))

    # ---------------------------------------------------------- introspection
    def reset_timings(self) -> None:
        """Zero the per-pass timers of :meth:`timings`."""
        self._engine.reset_timings()

    def timings(self) -> Dict[str, Tuple[float, int]]:  # noqa: F811 - documented above
        """``{pass_name: (seconds, calls)}`` accumulated since construction
        (rate passes, post-step passes, integrator stages, and
        ``observers``, the recorders' samples, when any is recorded)."""
        t = dict(self._engine.timings())
        if self._recorders:
            t["observers"] = tuple(self._engine.observer_timing())
        return t

    def passes(self) -> List[Tuple[str, List[str]]]:
        """The passes this scene runs, in order, each with the effects it computes."""
        p = [(n, list(e)) for n, e in self._engine.passes()]
        if self._recorders:
            p.append(("observers", list(self._recorders)))
        return p

    def set_guard_limits(self, **limits: float) -> None:
        """Change stability-guard thresholds (docs/theory.md §12).

        Parameters
        ----------
        **limits : float
            ``penetration`` (depth below the wall surface, in dx),
            ``compression_warn`` / ``compression_error`` (``|rho/rho0 - 1|``, a
            fraction), ``pair_distance_warn`` / ``pair_distance_error`` (in
            dx), ``max_retries`` (int, 0 to 20, default 3: how often a failed
            step is retried with half the dt before its error is raised; 0
            raises at once). Options not given keep their values. Saved in
            checkpoints.
        """
        self._engine.set_guard_limits(**limits)

    def diagnostics(self) -> Dict[str, Any]:
        """Hazard counters and time-step information (docs/theory.md §12).

        Returns
        -------
        dict
            ``coincident_pairs`` (skipped pairs, cumulative),
            ``gradient_correction_blended`` (last evaluation) and ``_total``,
            ``eos_clamps``, ``dt_criterion``, ``dt_acoustic``,
            ``fluid_fluid_pairs``, ``fluid_wall_pairs``, ``active_walls``
            (wall particles within reach of the fluid until the next
            neighbour-list build, the only ones the wall passes visit),
            ``far_field_frozen``,
            ``pressure_noise`` (Pa: std of p minus its Shepard-smoothed
            value, computed on this call), ``max_compression``,
            ``min_pair_distance_dx``, ``compression_warnings``,
            ``pair_distance_warnings``, ``step_retries`` (attempts repeated
            at half the dt after a failure, in total, those of a step that
            failed in the end included), ``retried_steps`` (steps that
            completed only after a retry), ``dt_retry_cap`` (s: the most the
            next step may take while the dt recovers from a retry, else
            None).
        """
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

    # ------------------------------------------------------------------ output
    def write_vtk(self, path: "os.PathLike[str] | str", binary: bool = True) -> str:
        """Write the current particles to a VTK unstructured grid for ParaView.

        A thin wrapper of :func:`dropsph.io.write_vtk`: positions (m) as
        points, one vertex cell per particle, and point data ``velocity``
        (m/s), ``pressure`` (Pa), ``density`` (kg/m^3), ``mass`` (kg, kg/m
        in 2D), ``kind`` (0 fluid, 1 wall), ``id`` and, with
        ``Physics(energy=True)``, ``energy`` (J/kg). For a time series use
        :class:`dropsph.io.VTKSeries`.

        Parameters
        ----------
        path : str or os.PathLike
            ``.vtu`` (XML) or ``.vtk`` (legacy) file in an existing folder;
            replaced atomically.
        binary : bool
            Binary (exact) or ASCII data.

        Returns
        -------
        str
            The absolute path written.
        """
        from .io import write_vtk

        return write_vtk(self, path, binary=binary)

    # ------------------------------------------------------------ checkpoints
    def save(self, path: "os.PathLike[str] | str") -> None:
        """Write the full state to a checkpoint file.

        Scene, physics, particles, time, steps, dt (with its recovery cap
        after a retried step), counters (retries included), guard limits,
        cached rates and the recorders with their series go to exactly
        ``path`` (npz format, no extension appended). Atomic: a temporary
        file is renamed over ``path``, so an interrupted save leaves any
        previous file intact.

        Parameters
        ----------
        path : str or os.PathLike
            Target file; its folder must exist.
        """
        from .checkpoint import save

        save(self, path)

    @classmethod
    def load(cls, path: "os.PathLike[str] | str") -> "Simulation":
        """Restore a simulation saved with :meth:`save`.

        It continues bitwise identically to the uninterrupted run.

        Parameters
        ----------
        path : str or os.PathLike
            The checkpoint file.

        Returns
        -------
        Simulation

        Raises
        ------
        CheckpointError
            Missing, corrupt, truncated or version-mismatched file.
        """
        from .checkpoint import load

        return load(cls, path)

    def __repr__(self) -> str:
        return f"Simulation({self.scene.name!r}, t={self.time:.4e} s, steps={self.steps}, particles={self.n_particles})"

