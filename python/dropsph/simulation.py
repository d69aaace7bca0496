"""The :class:`Simulation`: a scene being stepped by the Rust core."""

from __future__ import annotations

import io
import json
import math
import os
import tempfile
import time as _time
import warnings
import zipfile
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _core
from .scene import Physics, Scene

CHECKPOINT_FORMAT = "dropsph-checkpoint"
CHECKPOINT_VERSION = 1


class StabilityWarning(UserWarning):
    """A stability guard saw a hazard that is not (yet) fatal: compression
    above 5 %, particles closer than 0.4 dx (docs/theory.md §12)."""


class CalibrationWarning(UserWarning):
    """A pairwise surface-tension model has no measured calibration for the
    scene's (kernel, dimension, h/dx) and uses its mean-field strength."""


class CheckpointError(ValueError):
    """A checkpoint file is missing, corrupt, truncated or of another version."""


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


class Simulation:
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
        self._probes: Dict[str, Dict[str, Any]] = {}
        self._probe_interval: Optional[float] = None
        self._next_sample = 0.0
        self._probe_seconds = 0.0
        self._probe_calls = 0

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
            if not self._probes:
                self._engine.step(int(n))
                return
            for _ in range(int(n)):
                self._engine.step(1)
                self._maybe_sample()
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
                    bar.clock = clock()
                    bar.update((self.time - t0) / scale)
                if n == 0 and self.time < target * (1 - 1e-12):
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
        (rate passes, post-step passes, integrator stages, and ``probes``
        when probes are recorded)."""
        t = dict(self._engine.timings())
        if self._probes:
            t["probes"] = (self._probe_seconds, self._probe_calls)
        return t

    def passes(self) -> List[Tuple[str, List[str]]]:
        """The passes this scene runs, in order, each with the effects it computes."""
        p = [(n, list(e)) for n, e in self._engine.passes()]
        if self._probes:
            p.append(("probes", ["probes"]))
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
            Which particles enter the interpolation (docs/theory.md §10.3).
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
        first = not self._probes
        self._probes[name] = dict(
            point=p, quantity=quantity, particles=particles, min_support=min_support, t=[], v=[]
        )
        if first:
            # the first probe starts the shared sampling clock now; later
            # probes join it, so every probe has the same sample times
            self._next_sample = self.time
            self._maybe_sample()

    def _maybe_sample(self) -> None:
        if self._probe_interval is None:
            return
        if self.time + 1e-15 >= self._next_sample:
            from .analysis import interpolate

            t0 = _time.perf_counter()
            self._probe_calls += 1
            for pr in self._probes.values():
                v = interpolate(self, pr["point"], pr["quantity"], pr["particles"], pr["min_support"])
                pr["t"].append(self.time)
                pr["v"].append(v)
            while self._next_sample <= self.time + 1e-15:
                self._next_sample += self._probe_interval
            self._probe_seconds += _time.perf_counter() - t0

    def probes(self) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
        """``{name: (times in s, values)}`` recorded so far."""
        return {k: (np.asarray(p["t"]), np.asarray(p["v"])) for k, p in self._probes.items()}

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
        cached rates and probe histories go to exactly ``path`` (npz format, no extension
        appended). Atomic: a temporary file is renamed over ``path``, so an
        interrupted save leaves any previous file intact.

        Parameters
        ----------
        path : str or os.PathLike
            Target file; its folder must exist.
        """
        path = os.fspath(path)
        sc = self.scene
        dt0, counters = self._engine.checkpoint_extras()
        energies = self.energies
        header = dict(
            format=CHECKPOINT_FORMAT, version=CHECKPOINT_VERSION, dropsph=_core.__version__,
            dim=sc.dim, dx=sc.dx, smoothing_ratio=sc.smoothing_ratio, kernel=sc.kernel,
            rest_density=sc.rest_density, physics=sc.physics.to_dict(), name=sc.name,
            periodic=sc.periodic, domain=None if sc.domain is None else [list(map(float, sc.domain[0])), list(map(float, sc.domain[1]))],
            meta=_jsonable(sc.meta), time=self.time, steps=self.steps, dt=self.dt, dt0_acoustic=dt0,
            counters=[int(c) for c in counters],
            guard_limits=dict(self._engine.guard_limits()),
            retry_state=list(self._engine.retry_state()),
            probes={k: dict(point=list(map(float, p["point"])), quantity=p["quantity"], particles=p["particles"],
                            min_support=p["min_support"], t=list(map(float, p["t"])), v=list(map(float, p["v"])))
                    for k, p in self._probes.items()},
            probe_interval=self._probe_interval, next_sample=self._next_sample,
        )
        arrays = dict(
            header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8),
            fluid_positions=sc.fluid_positions, fluid_velocities=sc.fluid_velocities,
            fluid_densities=sc.fluid_densities, fluid_masses=sc.fluid_masses, wall_positions=sc.wall_positions,
            positions=np.array(self.positions), velocities=np.array(self.velocities),
            densities=np.array(self.densities), pressures=np.array(self.pressures),
            energies=np.zeros(0) if energies is None else np.array(energies),
            neighbour_reference=np.array(self._engine.neighbour_reference()),
        )
        acc, drho, de, xsph, valid = self._engine.cached_rates()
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
        sim._probe_interval = header["probe_interval"]
        sim._next_sample = header["next_sample"]
        for k, p in header["probes"].items():
            sim._probes[k] = dict(point=np.asarray(p["point"]), quantity=p["quantity"], particles=p["particles"],
                                  min_support=p["min_support"], t=list(p["t"]), v=list(p["v"]))
        return sim

    def __repr__(self) -> str:
        return f"Simulation({self.scene.name!r}, t={self.time:.4e} s, steps={self.steps}, particles={self.n_particles})"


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
