"""The paper's drop-impact study (docs/theory.md §10): one run per Weber
number, with the three pressure monitors, the spread factor and snapshots.

:func:`run_impact` builds :func:`dropsph.scenes.drop_impact`, adds the
monitor probes P1-P3 of docs/theory.md §10.3 through :meth:`Simulation.add_probe`,
steps to ``t_end_star`` and returns an :class:`ImpactResult` with the time
series and a JSON-ready :meth:`ImpactResult.summary`. The command line
(``python -m dropsph impact``) and the notebook are built on it.

Times: ``t`` is simulation time in s (0 at the start of the impact run),
``t_imp`` the moment the falling drop touches the wall, and
t* = (t - t_imp) U / D.
"""

from __future__ import annotations

import math
import re
import time
import warnings
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from . import scenes
from .scene import Physics
from ._core import DivergenceError, StabilityError
from .impact_result import ImpactResult
from .simulation import CalibrationWarning, Simulation, StabilityWarning

#: Default particle spacings across the diameter of the main job: the two
#: default cases (We 483 and 760, 2D, to t* = 5) take about 1.5 min on 2
#: cores. docs/theory.md §10.2 recommends 80 for converged results (about 10 min
#: per case); at 40 the current core stops at t* ~ 4.8 on a wall-penetration
#: guard (see docs/validation.md).
DEFAULT_RESOLUTION = 30

#: Default Weber numbers of the main job (the paper's two cases).
DEFAULT_WEBER = (483.0, 760.0)

#: t* of the default snapshots (those <= t_end_star are taken).
DEFAULT_SNAPSHOTS = (0.02, 0.1, 0.3, 1.0, 2.5, 5.0)

#: Spread-factor contact bands in dx: the definition (1.5) and the
#: sensitivity pair of docs/theory.md §10.3.
BANDS = (1.0, 1.5, 2.0)

PROBES = ("p1", "p2", "p3")

__all__ = ["BANDS", "DEFAULT_RESOLUTION", "DEFAULT_SNAPSHOTS", "DEFAULT_WEBER", "IMPACT_OVERRIDES", "ImpactResult",
           "PROBES", "run_impact"]

#: Physics options the main job sets on top of the scene builder's defaults
#: while the builder leaves them off: Monaghan's tensile correction
#: (artificial pressure), without which the lamella tip clumps at t* ~ 0.14
#: (pair distance < 0.1 dx at negative pressure, docs/theory.md §12). Applied only
#: when ``physics`` is not given, the keyword is not given, and the builder's
#: own default is off; the applied set is recorded in the summary.
IMPACT_OVERRIDES: Dict[str, Any] = dict(tensile_correction=0.2)


def _hazard_value(message: str) -> Optional[float]:
    """How severe a guard warning is, larger is worse: minus the pair
    distance in dx, or the compression in %; None for other warnings."""
    m = re.search(r"are ([0-9.]+) dx apart", message)
    if m:
        return -float(m.group(1))
    m = re.search(r"deviates ([0-9.]+)%", message)
    return float(m.group(1)) if m else None


def _point(dim: int, height: float) -> np.ndarray:
    p = np.zeros(dim)
    p[-1] = height
    return p


class _Recorder:
    """The samples of one running impact, taken by the core on two clocks:
    the monitors (P1-P3, the Lagrangian P1L, D*, the lowest fluid height and
    a finiteness check) every ``probe_dt`` from the start, and the spread
    factor in three contact bands every ``sample_dt_star`` from contact to
    the end. Snapshots are taken here, at the few t* the caller stops at.
    It also folds the core's per-step stability warnings into one count per
    kind."""

    def __init__(self, sim: Simulation, probe_dt: float, sample_dt_star: float, t_end_star: float,
                 snapshots: Sequence[float]) -> None:
        self.sim = sim
        meta = sim.scene.meta
        self.dx = sim.scene.dx
        self.ys = meta.get("wall_surface", 0.0)
        self.t_imp = meta["impact_time"]
        self.T = meta["time_scale"]
        self.snap_wanted = list(snapshots)
        fluid = sim.fluid()
        x0 = np.asarray(sim.positions)[fluid]
        centre = np.asarray(meta.get("centre", x0.mean(axis=0)), dtype=float)
        lagrangian_id = int(np.asarray(sim.ids)[fluid][np.argmin(np.linalg.norm(x0 - centre, axis=1))])
        self.wall_positions = np.array(np.asarray(sim.positions)[~fluid])
        dim, radius, diameter = sim.dim, meta["radius"], meta["diameter"]
        spread = dict(dx=self.dx, diameter=diameter, wall_surface=self.ys)
        # the monitors of docs/theory.md §10.3
        sim.add_recorder("monitor", probe_dt)
        sim.observe("monitor", "p1", "point", point=_point(dim, self.ys + radius), particles="fluid")
        sim.observe("monitor", "p2", "point", point=_point(dim, self.ys + 0.5 * self.dx), particles="all")
        sim.observe("monitor", "p3", "point", point=_point(dim, self.ys - 0.5 * self.dx), particles="wall")
        sim.observe("monitor", "p1L", "particle", id=lagrangian_id, quantity="pressure")
        sim.observe("monitor", "d_star", "spread", **spread)
        sim.observe("monitor", "lowest", "lowest", wall_surface=self.ys, dx=self.dx)
        sim.observe("monitor", "finite", "finite")
        sim.add_recorder("spread", sample_dt_star * self.T, start=self.t_imp, until=self.t_imp + t_end_star * self.T)
        for b in BANDS:
            sim.observe("spread", f"band_{b:g}", "spread", band=b, **spread)
        self.snapshots: List[Dict[str, Any]] = []
        self.stability: Dict[str, Dict[str, Any]] = {}

    def t_star_now(self) -> float:
        return (self.sim.time - self.t_imp) / self.T

    def take_snapshots(self) -> None:
        ts = self.t_star_now()
        while self.snap_wanted and ts >= self.snap_wanted[0] - 1e-12:
            self.snap_wanted.pop(0)
            fl = self.sim.fluid()
            self.snapshots.append(dict(t_star=ts, positions=np.array(np.asarray(self.sim.positions)[fl]),
                                       pressures=np.array(np.asarray(self.sim.pressures)[fl])))

    def take_warnings(self, raw: Sequence[Any]) -> None:
        """Fold the core's warnings, one per step and hazard, by kind."""
        for hazard, step, message in raw:
            if hazard == "calibration":
                warnings.warn(message, CalibrationWarning, stacklevel=4)
                continue
            msg = f"step {step}: {message}"
            kind = re.sub(r"\d+(\.\d+)?", "#", message)
            entry = self.stability.setdefault(kind, dict(count=0, first=msg, worst=msg, worst_value=None))
            entry["count"] += 1
            # the first warning says when the hazard began, the worst
            # how far it went (the closest pair, the largest compression)
            value = _hazard_value(msg)
            if value is not None and (entry["worst_value"] is None or value > entry["worst_value"]):
                entry["worst"], entry["worst_value"] = msg, value

    def emit_warnings(self, we: float) -> None:
        for entry in self.stability.values():
            worst = f"; worst: {entry['worst']}" if entry["worst"] != entry["first"] else ""
            warnings.warn(f"We {we:g}: {entry['count']} step(s) with: {entry['first']}{worst}", StabilityWarning,
                          stacklevel=3)

    def spread_series(self) -> Any:
        """(t*, {band: D*}) from contact to the end."""
        rec = self.sim.recorded("spread")
        t = rec[f"band_{BANDS[0]:g}"][0]
        return (t - self.t_imp) / self.T, {b: rec[f"band_{b:g}"][1] for b in BANDS}

    def monitor_series(self) -> Any:
        """(times, {p1, p2, p3, p1L}, D*, lowest height in dx, finite flags) on the monitor clock."""
        rec = self.sim.recorded("monitor")
        return (rec["p1"][0], {k: rec[k][1] for k in (*PROBES, "p1L")}, rec["d_star"][1], rec["lowest"][1],
                rec["finite"][1])


def run_impact(
    we: float,
    dim: int = 2,
    resolution: int = DEFAULT_RESOLUTION,
    t_end_star: float = 5.0,
    out: Optional[str] = None,
    progress: bool = True,
    physics: Optional[Physics] = None,
    sample_dt_star: float = 0.01,
    probe_dt: float = 1e-6,
    snapshot_t_star: Optional[Sequence[float]] = None,
    on_error: str = "raise",
    vtk: Optional[str] = None,
    vtk_dt_star: float = 0.1,
    **scene_kwargs: Any,
) -> ImpactResult:
    """Run one drop impact (docs/theory.md §10) and record its outputs.

    Parameters
    ----------
    we : float
        Weber number rho U^2 D / sigma.
    dim : int
        2 (the paper's planar drop) or 3.
    resolution : int
        Particle spacings across the diameter, D/dx.
    t_end_star : float
        End of the run in t* = (t - t_imp) U / D.
    out : str, optional
        If given, a folder: the run's ``results.csv``, ``results.json`` and
        figures are written there (as for one case of the main job).
    progress : bool
        Show a tqdm progress bar over t*.
    physics : Physics, optional
        Replaces the scene's default physics (docs/theory.md §10.2). Without it,
        the scene's defaults plus :data:`IMPACT_OVERRIDES` are used.
    sample_dt_star : float
        Sampling interval of the spread factor, in t*.
    probe_dt : float
        Sampling interval of the pressure monitors, in s (default 1 us).
        Samples are taken at the first step on or after each multiple.
    snapshot_t_star : sequence of float, optional
        t* of the particle snapshots (default :data:`DEFAULT_SNAPSHOTS`
        that fall within the run).
    on_error : {"raise", "stop"}
        What a stability guard or divergence error during the run does:
        propagate, or stop the run there and return the result so far with
        :attr:`ImpactResult.error` set (the main job's choice).
    vtk : str, optional
        If given, a folder: ParaView frames of all particles are written
        there (:class:`dropsph.io.VTKSeries`, ``particles.pvd`` plus one
        ``.vtu`` per frame), at the start and every ``vtk_dt_star`` from
        contact (t* = 0) to the end.
    vtk_dt_star : float
        Interval of the ParaView frames, in t*.
    **scene_kwargs
        Passed to :func:`dropsph.scenes.drop_impact` (diameter,
        surface_tension, contact_angle, relax, sound_speed, ...).

    Returns
    -------
    ImpactResult
    """
    if not (t_end_star > 0 and math.isfinite(t_end_star)):
        raise ValueError(f"t_end_star: must be a positive number, got {t_end_star}")
    if not (sample_dt_star > 0):
        raise ValueError(f"sample_dt_star: must be positive, got {sample_dt_star}")
    if not (probe_dt > 0):
        raise ValueError(f"probe_dt: must be positive, got {probe_dt}")
    if on_error not in ("raise", "stop"):
        raise ValueError(f"on_error: must be 'raise' or 'stop', got {on_error!r}")
    if vtk is not None and not (vtk_dt_star > 0 and math.isfinite(vtk_dt_star)):
        raise ValueError(f"vtk_dt_star: must be a positive number, got {vtk_dt_star}")
    applied: Dict[str, Any] = {}
    if physics is None:
        base = scenes.drop_impact(dim=dim, resolution=8, relax=False).physics
        for k, v in IMPACT_OVERRIDES.items():
            if k not in scene_kwargs and not getattr(base, k):
                applied[k] = v
    scene_kwargs = {**scene_kwargs, **applied}
    t_setup = time.perf_counter()
    scene = scenes.drop_impact(dim=dim, we=float(we), resolution=int(resolution), physics=physics, **scene_kwargs)
    sim = Simulation(scene)
    setup_time = time.perf_counter() - t_setup
    meta = scene.meta
    dx = scene.dx
    t_end = meta["impact_time"] + t_end_star * meta["time_scale"]

    snaps = sorted(t for t in (DEFAULT_SNAPSHOTS if snapshot_t_star is None else snapshot_t_star)
                   if 0 <= t <= t_end_star + 1e-9)
    if snapshot_t_star is None and len(snaps) < 3:
        snaps = list(np.linspace(0.0, t_end_star, 4))
    rec = _Recorder(sim, probe_dt, sample_dt_star, t_end_star, snaps)
    series = None
    next_frame = 0.0
    if vtk is not None:
        from .io import VTKSeries

        series = VTKSeries(vtk)
        series.write(sim)  # the start (relaxed drop above the wall)

    def frame() -> None:
        nonlocal next_frame
        if series is None:
            return
        ts = rec.t_star_now()
        if ts >= next_frame - 1e-12 and next_frame <= t_end_star + 1e-9:
            series.write(sim)
            while next_frame <= ts + 1e-12:
                next_frame += vtk_dt_star

    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=round(t_end_star, 6), unit="t*", desc=f"We {we:g} ({dim}D, D/dx={resolution})",
                   bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} t* [{elapsed}<{remaining}]")
    shown = 0.0
    error: Optional[str] = None
    steps0 = sim.steps
    t_run = time.perf_counter()

    def next_stop() -> float:
        # the core samples on its own clocks; it returns only for what
        # Python writes: a snapshot, a ParaView frame, the progress bar
        stops = [t_end_star]
        if rec.snap_wanted:
            stops.append(rec.snap_wanted[0])
        if series is not None and next_frame <= t_end_star + 1e-9:
            stops.append(next_frame)
        if bar is not None:
            stops.append(shown + 0.05)
        return rec.t_imp + min(stops) * rec.T

    try:
        rec.take_snapshots()
        while sim.time < t_end:
            try:
                # the first step on or after each stop: the step sizes are
                # those of an uninterrupted run
                if sim._engine.run_until(min(next_stop(), t_end), land=False) == 0:
                    sim._engine.step(1)  # a stop within rounding of now
            except (StabilityError, DivergenceError) as exc:
                if on_error == "raise":
                    raise
                error = f"{type(exc).__name__} at t* = {rec.t_star_now():.3f}: {exc}"
                break
            finally:
                rec.take_warnings(sim._engine.take_warnings())
            rec.take_snapshots()
            frame()
            if bar is not None:
                ts = min(max(rec.t_star_now(), 0.0), t_end_star)
                if ts - shown >= 0.01:
                    bar.update(ts - shown)
                    shown = ts
    finally:
        if bar is not None:
            bar.update(max(0.0, t_end_star - shown))
            bar.close()
        rec.emit_warnings(we)
    run_time = time.perf_counter() - t_run

    pt, pressures, probe_spread, lowest, finite = rec.monitor_series()
    t_star, spread = rec.spread_series()
    result = ImpactResult(
        we=float(we), dim=dim, resolution=int(resolution), dx=dx, diameter=meta["diameter"], speed=meta["speed"],
        time_scale=meta["time_scale"], impact_time=meta["impact_time"], sound_speed=sim.sound_speed,
        rest_density=scene.rest_density, p_ref=float(meta.get("p_ref", 0.0)), n_fluid=sim.n_fluid,
        n_wall=sim.n_particles - sim.n_fluid, t_end_star=float(t_end_star),
        reynolds=float(meta.get("reynolds", math.nan)),
        t_star=t_star, spread=spread,
        probe_time=pt, pressures=pressures, probe_spread=probe_spread,
        snapshots=rec.snapshots, wall_positions=rec.wall_positions,
        steps=sim.steps - steps0, run_time=run_time, setup_time=setup_time,
        min_height_dx=float(np.min(lowest, initial=math.inf, where=np.isfinite(lowest))),
        # docs/theory.md §12: penetration is fluid below y_s - 0.5 dx
        penetration_samples=int(np.sum(lowest < -0.5)), nonfinite_samples=int(np.sum(finite == 0)),
        diagnostics=sim.diagnostics(), warnings=rec.stability, timings=sim.timings(),
        physics=scene.physics.to_dict(), physics_overrides=applied, error=error,
    )
    if out is not None:
        from .impact_report import write_outputs

        write_outputs([result], out)
    return result
