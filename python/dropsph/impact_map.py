"""The impact map: deposition, recoil, rebound and splash over We, Oh (the
liquid) and the wall's contact angle, in 2D or 3D.

:func:`impact_case` runs one drop impact and measures it with the
detectors of :mod:`dropsph.regimes`; :func:`impact_map` runs a grid of
cases, locally or on a Dask cluster (:func:`dropsph.sweep.map_cases`), and
returns a DataFrame with units in its column names. A case that stops with
an error keeps its row, with the error and what was measured up to it.

The cases use the continuum surface force (``surface_tension_model="csf"``)
with particle shifting: the paper's IIF holds a low-We drop as a solid, so
it can neither recoil nor rebound (docs/calibration.md).
"""

from __future__ import annotations

import math
import os
import time
import warnings
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from . import regimes
from .liquids import liquid as _liquid
from .scene import STANDARD_GRAVITY

#: The paper's drop diameter in m.
PAPER_DIAMETER = 4.2e-3

#: Physics the map's cases set on top of the drop-impact defaults.
MAP_PHYSICS: Dict[str, Any] = dict(surface_tension_model="csf", shifting=2.0)


def map_sound_speed(speed: float) -> float:
    """c0 of a map case: 20 U, and at least 10 m/s, so the Mach number stays
    at or below 0.05 and the capillary waves of a slow drop stay well below
    c0.

    Parameters
    ----------
    speed : float
        Impact speed U in m/s.
    """
    return max(10.0, 20.0 * speed)


def impact_case(
    we: float,
    liquid: str = "water",
    contact_angle: float = 90.0,
    dim: int = 2,
    resolution: int = 20,
    diameter: float = PAPER_DIAMETER,
    t_end_star: float = 10.0,
    sample_dt_star: float = 0.1,
    sound_speed: Optional[float] = None,
    **physics: Any,
) -> Dict[str, Any]:
    """Run one impact and measure its regime. Never raises for a failed
    run: the row then carries ``error`` and what was measured before it.

    Parameters
    ----------
    we : float
        Weber number rho U^2 D / sigma.
    liquid : str
        A preset of :mod:`dropsph.liquids`.
    contact_angle : float
        Equilibrium contact angle of the wall in degrees.
    dim, resolution : int
        2 or 3, and D/dx.
    diameter : float
        D in m (default the paper's 4.2 mm).
    t_end_star : float
        End of the run in t* = (t - t_imp) U / D.
    sample_dt_star : float
        Sampling interval in t*.
    sound_speed : float, optional
        c0 in m/s (default :func:`map_sound_speed`).
    **physics
        Physics options replacing :data:`MAP_PHYSICS` and the builder's.

    Returns
    -------
    dict
        One row: the case, ``oh``, ``re``, ``speed_m_s``, ``beta_max``,
        ``t_star_beta_max`` (of the first contact, for a drop that lands
        again), ``recoil_ratio`` (D* at t* = 10 over beta_max),
        ``recoils``, ``rebounds``, ``contact_time_star`` and
        ``contact_time_s``, ``splash_fragments``, the energy shares at
        beta_max (``energy_kinetic``, ``energy_surface``, ``energy_gravity``,
        ``energy_dissipated``), ``regime``, ``steps``, ``n_fluid``,
        ``run_time_s``, ``particle_steps_per_s``, ``warnings`` and ``error``
        (empty when the run reached ``t_end_star``). The series are under
        the private key ``_series`` (written apart by :func:`impact_map`).
    """
    from . import analysis, scenes
    from .simulation import Simulation

    liq = _liquid(liquid)
    speed = liq.impact_speed(we, diameter)
    c0 = map_sound_speed(speed) if sound_speed is None else float(sound_speed)
    row: Dict[str, Any] = dict(
        we=float(we), liquid=liq.name, contact_angle_deg=float(contact_angle), dim=int(dim),
        resolution=int(resolution), diameter_m=float(diameter), oh=liq.ohnesorge(diameter),
        re=liq.reynolds(we, diameter), speed_m_s=speed, sound_speed_m_s=c0, t_end_star=float(t_end_star),
    )
    t0 = time.perf_counter()
    series: Dict[str, List[float]] = dict(t_star=[], spread=[], lowest_m=[], kinetic=[], largest_share=[])
    fragments: List[np.ndarray] = []
    states: List[np.ndarray] = []
    caught: List[warnings.WarningMessage] = []
    error = ""
    sim = None
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            sc = scenes.drop_impact(
                dim=dim, diameter=diameter, we=we, rest_density=liq.density, viscosity=liq.viscosity,
                surface_tension=liq.surface_tension, contact_angle=contact_angle, resolution=resolution,
                sound_speed=c0, **{**MAP_PHYSICS, **physics})
            sim = Simulation(sc)
            ti, ts, dx, h = sc.meta["impact_time"], sc.meta["time_scale"], sc.dx, sim.smoothing_length
            nf = sim.n_fluid
            n_samples = int(round(t_end_star / sample_dt_star))
            for k in range(n_samples + 1):
                t_star = k * sample_dt_star
                sim.run(ti + t_star * ts)
                x = np.array(sim.positions[:nf])
                labels = analysis.fluid_clusters(x, 2 * h)
                main = regimes.main_liquid(labels)
                series["t_star"].append(t_star)
                series["spread"].append(analysis.spread_factor(positions=x[main], dx=dx, diameter=diameter))
                series["lowest_m"].append(float(x[main, -1].min()))
                series["kinetic"].append(sim.kinetic_energy())
                series["largest_share"].append(float(np.mean(labels == 0)))
                fragments.append(regimes.fragment_distances(x, labels, min_particles=regimes.SPLASH_MIN_PARTICLES))
                states.append(x)
    except Exception as exc:  # kept in the row, so that a map survives it
        error = f"{type(exc).__name__}: {exc}"
    run_time = time.perf_counter() - t0
    row.update(_measure(series, fragments, states, sim, liq, contact_angle, diameter, speed))
    steps = sim.steps if sim is not None else 0
    n_fluid = sim.n_fluid if sim is not None else 0
    row.update(
        steps=steps, n_fluid=n_fluid, n_particles=sim.n_particles if sim is not None else 0, run_time_s=run_time,
        particle_steps_per_s=(sim.n_particles * steps / run_time) if sim is not None and run_time > 0 else math.nan,
        warnings=len(caught), first_warning=str(caught[0].message) if caught else "", error=error,
    )
    row["_series"] = {k: np.asarray(v) for k, v in series.items()}
    return row


def _measure(series: Dict[str, List[float]], fragments: List[np.ndarray], states: List[np.ndarray], sim: Any,
             liq: Any, contact_angle: float, diameter: float, speed: float) -> Dict[str, Any]:
    """The row's measured columns from the samples of :func:`impact_case`
    (NaN where the run ended before a quantity was defined)."""
    nan = math.nan
    out: Dict[str, Any] = dict(beta_max=nan, t_star_beta_max=nan, recoil_ratio=nan, recoils=False, rebounds=False,
                               contact_time_star=nan, contact_time_s=nan, splash_fragments=0,
                               energy_kinetic=nan, energy_surface=nan, energy_gravity=nan, energy_dissipated=nan,
                               regime="")
    t, d = np.asarray(series["t_star"]), np.asarray(series["spread"])
    if sim is None or t.size < 2:
        return out
    dx, h = sim.scene.dx, sim.smoothing_length
    lift = 2 * h - 0.5 * dx
    contact = regimes.contact_time(t, series["lowest_m"], lift)
    beta, t_beta = regimes.max_spread(t, d, before=contact if math.isfinite(contact) else math.inf)
    radius = regimes.SPLASH_RADIUS * beta * diameter / 2
    splash = max((regimes.splash_fragments(r, radius) for tk, r in zip(t, fragments) if tk <= regimes.SPLASH_T_STAR),
                 default=0)
    recoiled = regimes.recoils(t, d)
    out.update(beta_max=beta, t_star_beta_max=t_beta, recoil_ratio=regimes.recoil_ratio(t, d), recoils=recoiled,
               rebounds=math.isfinite(contact), contact_time_star=contact, contact_time_s=contact * diameter / speed,
               splash_fragments=splash, regime=regimes.regime(splash, contact, recoiled))
    k = int(np.argmin(np.abs(t - t_beta)))
    wall = np.asarray(sim.positions)[sim.n_fluid:]
    wall = wall[wall[:, -1] > -2 * h]
    masses = np.asarray(sim.masses[: sim.n_fluid])
    gravity = sim.scene.physics.gravity
    g = STANDARD_GRAVITY if gravity is None else -float(gravity[-1])

    def surface(x: np.ndarray) -> float:
        a_lv, a_sl = regimes.interface_areas(x, wall, dx, h)
        return regimes.surface_energy(a_lv, a_sl, liq.surface_tension, contact_angle)

    shares = regimes.energy_budget(series["kinetic"][0], series["kinetic"][k], surface(states[0]), surface(states[k]),
                                   float(g * masses @ states[0][:, -1]), float(g * masses @ states[k][:, -1]))
    out.update({f"energy_{key}": val for key, val in shares.items()})
    return out


def impact_map(
    we: Sequence[float] = (10, 30, 100, 300),
    liquids: Sequence[str] = ("water",),
    contact_angles: Sequence[float] = (90.0, 160.0),
    dims: Sequence[int] = (2,),
    resolutions: Sequence[int] = (20,),
    t_end_star: float = 10.0,
    client: Any = None,
    max_workers: Optional[int] = None,
    out: Optional[str] = None,
    progress: bool = True,
    **case_options: Any,
):
    """Run the grid of impact cases and return one row per case.

    Parameters
    ----------
    we, liquids, contact_angles, dims, resolutions : sequences
        The grid is their product (liquids by preset name).
    t_end_star : float
        End of each run in t*.
    client : dask.distributed.Client, optional
        Run the cases as Dask tasks; None uses a local process pool.
    max_workers : int, optional
        Processes of the local pool.
    out : str, optional
        Folder for ``impact_map.csv`` and ``impact_map.parquet``, and the
        sampled series (t*, D*, lowest height in m, kinetic energy, share of
        the largest cluster; ``case`` is the row number) in
        ``impact_map_series.csv``.
    progress : bool
        Show a progress bar over the cases.
    **case_options
        Passed to every :func:`impact_case` (``diameter``, ``sample_dt_star``,
        ``sound_speed``, physics options).

    Returns
    -------
    pandas.DataFrame
        The :func:`impact_case` rows, in grid order.
    """
    import pandas as pd

    from .sweep import map_cases

    if out is not None:
        from .io import ensure_writable_dir

        ensure_writable_dir(out)
    cases = [dict(we=w, liquid=lq, contact_angle=a, dim=d, resolution=r, t_end_star=t_end_star, **case_options)
             for d in dims for r in resolutions for lq in liquids for a in contact_angles for w in we]
    rows = map_cases(_map_row, [dict(c, _index=i) for i, c in enumerate(cases)], client=client,
                     max_workers=max_workers, progress=progress, label="impact map")
    rows = sorted(rows, key=lambda r: r["_index"])
    series = [pd.DataFrame(dict(case=i, **r.pop("_series"))) for i, r in enumerate(rows) if "_series" in r]
    frame = pd.DataFrame(rows).drop(columns="_index")
    if out is not None:
        frame.to_csv(os.path.join(out, "impact_map.csv"), index=False)
        frame.to_parquet(os.path.join(out, "impact_map.parquet"), index=False)
        if series:
            pd.concat(series, ignore_index=True).to_csv(os.path.join(out, "impact_map_series.csv"), index=False)
    return frame


def _map_row(case: Dict[str, Any]) -> Dict[str, Any]:
    options = dict(case)
    index = options.pop("_index")
    row = impact_case(**options)
    row["_index"] = index
    return row


def correlations(frame: Any) -> Any:
    """The references beside each row: beta_max of Laan et al. 2014, Clanet
    et al. 2004 and Pasandideh-Fard et al. 1996 (3D correlations), Richard
    et al. 2002's contact time in t*, and Mundo et al. 1995's K.

    Parameters
    ----------
    frame : pandas.DataFrame
        Rows of :func:`impact_map`.

    Returns
    -------
    pandas.DataFrame
        A copy with ``beta_laan``, ``beta_clanet``, ``beta_pasandideh_fard``,
        ``contact_time_richard_star`` and ``mundo_k``.
    """
    from .analysis import beta_max_correlations

    out = frame.copy()
    refs = [beta_max_correlations(w, re, a) for w, re, a in zip(out.we, out.re, out.contact_angle_deg)]
    for key in ("laan", "clanet", "pasandideh_fard"):
        out[f"beta_{key}"] = [r[key] for r in refs]
    out["contact_time_richard_star"] = [
        regimes.richard_contact_time(_liquid(lq).density, d / 2, _liquid(lq).surface_tension) * u / d
        for lq, d, u in zip(out.liquid, out.diameter_m, out.speed_m_s)
    ]
    out["mundo_k"] = [regimes.mundo_k(w, re) for w, re in zip(out.we, out.re)]
    return out

