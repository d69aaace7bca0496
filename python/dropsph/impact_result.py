"""The record of one drop-impact run (:class:`ImpactResult`): its time
series, snapshots, cost and diagnostics, with the derived numbers of the
main job's ``results.json`` (:meth:`ImpactResult.summary`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

from . import analysis

#: The window of t* on which D* is compared with Rioboo's law.
RIOBOO_WINDOW = analysis.RIOBOO_WINDOW


@dataclass
class ImpactResult:
    """Everything one impact run produced (SI units unless the name says
    otherwise). Arrays are numpy; :meth:`summary` is JSON-ready. Built by
    :func:`run_impact`.

    Parameters
    ----------
    we, dim, resolution : float, int, int
        Weber number, dimension and D/dx.
    dx, diameter : float
        Particle spacing and drop diameter D in m.
    speed : float
        Impact speed U in m/s.
    time_scale, impact_time : float
        D/U and the contact time t_imp, in s.
    sound_speed, rest_density, p_ref : float
        c0 (m/s), rho0 (kg/m^3) and the relaxed drop's interior pressure (Pa).
    n_fluid, n_wall : int
        Particle counts.
    t_end_star, reynolds : float
        Requested end of the run in t*, and Re.
    t_star, spread : ndarray, dict of ndarray
        Spread-factor samples: t* and D* per contact band (1.0, 1.5, 2.0 dx).
    probe_time, pressures, probe_spread : ndarray, dict, ndarray
        Monitor samples: absolute time (s), P1/P2/P3/P1L (Pa), D* at each.
    snapshots : list of dict
        ``t_star``, fluid ``positions`` (m) and ``pressures`` (Pa).
    wall_positions : ndarray
        Wall particles in m.
    steps, run_time, setup_time : int, float, float
        Steps taken, stepping and setup wall time in s.
    min_height_dx : float
        Lowest fluid height above the wall surface, in dx.
    penetration_samples, nonfinite_samples : int
        Monitor samples with fluid > dx/2 below the wall, or non-finite values.
    diagnostics, physics, physics_overrides, warnings, timings : dict
        Core diagnostics, the physics options, those :func:`run_impact` set,
        stability warnings by kind, per-pass timings.
    error : str or None
        None if the run reached ``t_end_star``, else the error that stopped it.
    """

    we: float
    dim: int
    resolution: int
    dx: float
    diameter: float
    speed: float
    time_scale: float
    impact_time: float
    sound_speed: float
    rest_density: float
    p_ref: float
    n_fluid: int
    n_wall: int
    t_end_star: float
    reynolds: float
    #: spread factor series, sampled every ``sample_dt_star`` from contact
    t_star: np.ndarray = field(repr=False)
    spread: Dict[float, np.ndarray] = field(repr=False)
    #: probe series: absolute time (s), and p1, p2, p3, p1L in Pa
    probe_time: np.ndarray = field(repr=False)
    pressures: Dict[str, np.ndarray] = field(repr=False)
    #: D* (band 1.5 dx) at each probe sample
    probe_spread: np.ndarray = field(repr=False)
    snapshots: List[Dict[str, Any]] = field(repr=False)
    wall_positions: np.ndarray = field(repr=False)
    steps: int = 0
    run_time: float = 0.0
    setup_time: float = 0.0
    min_height_dx: float = math.inf
    penetration_samples: int = 0
    nonfinite_samples: int = 0
    diagnostics: Dict[str, Any] = field(default_factory=dict, repr=False)
    #: the scene's physics options, and those run_impact set (IMPACT_OVERRIDES)
    physics: Dict[str, Any] = field(default_factory=dict, repr=False)
    physics_overrides: Dict[str, Any] = field(default_factory=dict, repr=False)
    #: stability warnings of the run: {kind: {"count": n, "first": message}}
    warnings: Dict[str, Dict[str, Any]] = field(default_factory=dict, repr=False)
    timings: Dict[str, Any] = field(default_factory=dict, repr=False)
    #: None if the run reached t_end_star, else the error that stopped it
    error: Optional[str] = None

    # ---------------------------------------------------------------- derived
    @property
    def n_particles(self) -> int:
        """Fluid plus wall particles."""
        return self.n_fluid + self.n_wall

    @property
    def d_star(self) -> np.ndarray:
        """D*(t*) with the defining contact band 1.5 dx."""
        return self.spread[1.5]

    @property
    def t_ms(self) -> np.ndarray:
        """Probe times in ms from the moment of contact."""
        return (self.probe_time - self.impact_time) * 1e3

    @property
    def probe_t_star(self) -> np.ndarray:
        """Probe times in t* = (t - t_imp) U / D."""
        return (self.probe_time - self.impact_time) / self.time_scale

    def spread_at(self, t_star: float) -> float:
        """D* (band 1.5 dx) linearly interpolated at ``t_star``.

        Parameters
        ----------
        t_star : float
            Dimensionless time from contact, (t - t_imp) U / D.

        Returns
        -------
        float
            NaN outside the recorded run.
        """
        t, d = self.t_star, self.d_star
        if len(t) == 0 or t_star < t[0] - 1e-12 or t_star > t[-1] + 1e-12:
            return math.nan
        return float(np.interp(t_star, t, d))

    def beta_max(self) -> float:
        """Maximum spread factor beta_max = max D* over the run (NaN if empty)."""
        d = self.d_star
        return float(np.max(d)) if len(d) else math.nan

    def peak(self, name: str) -> Dict[str, float]:
        """Largest value of a probe and when it occurred.

        Parameters
        ----------
        name : {"p1", "p2", "p3", "p1L"}
            The monitor.

        Returns
        -------
        dict
            ``value`` in Pa and ``t_ms``, ms from contact (NaN when the probe has
            no finite sample).
        """
        v = self.pressures[name]
        ok = np.isfinite(v)
        if not np.any(ok):
            return dict(value=math.nan, t_ms=math.nan)
        i = int(np.flatnonzero(ok)[np.argmax(v[ok])])
        return dict(value=float(v[i]), t_ms=float(self.t_ms[i]))

    def summary(self) -> Dict[str, Any]:
        """The numbers of ``results.json``: run size and cost, spread factor
        against Rioboo, peak pressures, and reference values."""
        U, rho = self.speed, self.rest_density
        bmax = self.beta_max()
        i_max = int(np.argmax(self.d_star)) if len(self.d_star) else 0
        peaks = {k: self.peak(k) for k in self.pressures}
        rioboo = {f"band_{b:g}dx": analysis.rioboo_deviation(self.t_star, self.spread[b], RIOBOO_WINDOW)
                  for b in self.spread}
        spread_samples = {f"{t:g}": self.spread_at(t) for t in (0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0)
                          if t <= self.t_end_star + 1e-9}
        re = self.reynolds if math.isfinite(self.reynolds) and self.reynolds > 0 else None
        return dict(
            we=self.we,
            dim=self.dim,
            resolution=self.resolution,
            dx_m=self.dx,
            n_fluid=self.n_fluid,
            n_wall=self.n_wall,
            n_particles=self.n_particles,
            steps=self.steps,
            run_time_s=self.run_time,
            setup_time_s=self.setup_time,
            steps_per_s=self.steps / self.run_time if self.run_time > 0 else math.nan,
            particle_steps_per_s=self.steps * self.n_particles / self.run_time if self.run_time > 0 else math.nan,
            speed_m_s=U,
            reynolds=self.reynolds,
            time_scale_ms=self.time_scale * 1e3,
            impact_time_ms=self.impact_time * 1e3,
            sound_speed_m_s=self.sound_speed,
            t_end_star=self.t_end_star,
            beta_max=bmax,
            t_star_at_beta_max=float(self.t_star[i_max]) if len(self.t_star) else math.nan,
            spread_factor_at=spread_samples,
            rioboo_window=list(RIOBOO_WINDOW),
            rioboo_deviation=rioboo["band_1.5dx"],
            rioboo_deviation_band_sensitivity=rioboo,
            p_ref_pa=self.p_ref,
            peak_pressure_pa={k: v["value"] for k, v in peaks.items()},
            peak_pressure_time_ms={k: v["t_ms"] for k, v in peaks.items()},
            peak_pressure_minus_p_ref_pa={k: v["value"] - self.p_ref for k, v in peaks.items()},
            acoustic_pressure_rho_c0_u_pa=rho * self.sound_speed * U,
            dynamic_pressure_rho_u2_pa=rho * U * U,
            min_fluid_height_dx=self.min_height_dx,
            wall_penetration=bool(self.penetration_samples > 0),
            nonfinite=bool(self.nonfinite_samples > 0),
            beta_max_3d_correlations=analysis.beta_max_correlations(self.we, re=re),
            diagnostics={k: v for k, v in self.diagnostics.items() if isinstance(v, (int, float, str, bool))},
            stability_warnings=self.warnings,
            physics=self.physics,
            physics_overrides=self.physics_overrides,
            completed=self.error is None,
            t_star_reached=float(self.t_star[-1]) if len(self.t_star) else math.nan,
            error=self.error,
        )
