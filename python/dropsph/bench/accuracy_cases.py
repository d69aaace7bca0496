"""What the accuracy study runs: the configurations and the reference cases.

A configuration is a set of ``Physics`` overrides (and a kernel) applied on
top of a case's own defaults; a case builds its scene at one of three
resolutions and measures its error against the case's reference answer
(docs/theory.md §11). ``CASE_CONFIGS`` says which configurations each case
runs, so the flux options and the surface-tension models are never crossed.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, List, Tuple

import numpy as np

#: Configurations: Physics overrides (and a kernel) applied on top of each
#: case's own defaults. "riemann" is the baseline the others modify; the
#: configurations that name no integrator run the default one, and
#: "/kdk" and "/pec" name one of the other two, side by side.
CONFIGS: Dict[str, Dict[str, Any]] = {
    "riemann": dict(formulation="riemann", riemann_limiter=True),
    "riemann-full": dict(formulation="riemann", riemann_limiter=False),
    "classic": dict(formulation="classic"),
    "riemann+shepard": dict(formulation="riemann", shepard_every=20),
    "riemann+kgc": dict(formulation="riemann", gradient_correction=True),
    "riemann+xsph": dict(formulation="riemann", xsph=0.3),
    "riemann/wendland": dict(formulation="riemann", kernel="wendland"),
    "riemann/normal-wall": dict(formulation="riemann", wall_mirror="normal"),
    "riemann/reconstructed": dict(formulation="riemann", riemann_reconstruction=True),
    "riemann/kdk": dict(formulation="riemann", integrator="kdk"),
    "riemann/pec": dict(formulation="riemann", integrator="pec"),
    "classic/kdk": dict(formulation="classic", integrator="kdk"),
    "classic/pec": dict(formulation="classic", integrator="pec"),
}

#: Surface-tension models, each with its kernel, on top of the drop builders'
#: own physics. "csf" keeps the builders' default Wendland C2 at h = 1.6 dx
#: (the support CSF needs, docs/calibration.md §7); "iif_paper" runs at the
#: paper's setting, cubic spline at h = 1.3 dx;
#: "csf/cubic" isolates the kernel from the model; "csf+monaghan_cleary"
#: changes only the viscous form, which matters for the oscillation's decay;
#: "csf/kdk" and "csf/pec" change only the integrator.
SURFACE_TENSION_CONFIGS: Dict[str, Dict[str, Any]] = {
    "csf": dict(surface_tension_model="csf"),
    "iif_paper": dict(surface_tension_model="iif_paper", kernel="cubic", smoothing_ratio=1.3),
    "csf/cubic": dict(surface_tension_model="csf", kernel="cubic", smoothing_ratio=1.3),
    "csf/no-band": dict(surface_tension_model="csf", csf_band=False),
    "csf/cubic/no-band": dict(surface_tension_model="csf", kernel="cubic", smoothing_ratio=1.3, csf_band=False),
    "csf+morris": dict(surface_tension_model="csf", viscosity_model="morris"),
    "csf/kdk": dict(surface_tension_model="csf", integrator="kdk"),
    "csf/pec": dict(surface_tension_model="csf", integrator="pec"),
}

ALL_CONFIGS: Dict[str, Dict[str, Any]] = {**CONFIGS, **SURFACE_TENSION_CONFIGS}


def _hydrostatic(level: int, cfg: Dict[str, Any]) -> Tuple[Any, Callable, str]:
    from .. import Simulation, analysis, scenes

    H = 0.1
    kernel = cfg.pop("kernel", "cubic")
    sim = Simulation(scenes.hydrostatic_tank(depth=H, width=2 * H, dx=H / (10, 15, 20)[level], kernel=kernel, **cfg))
    return sim, lambda s: s.run(5 * math.sqrt(H / 9.81)), "l2 pressure error"


def _hydrostatic_metric(sim) -> float:
    from .. import analysis

    return analysis.hydrostatic_error(sim)["l2"]


def _dam_break(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    a = 0.05715
    kernel = cfg.pop("kernel", "cubic")
    sim = Simulation(scenes.dam_break(dx=a / (10, 15, 20)[level], kernel=kernel, **cfg))
    return sim


def _dam_break_run(sim) -> float:
    from .. import analysis, scenes

    a = 0.05715
    ts = math.sqrt(a / (2 * 9.81))
    err = 0.0
    for T, Z in scenes.MARTIN_MOYCE:
        sim.run(T * ts)
        err = max(err, abs(analysis.front_position(sim) / a / Z - 1))
    return err


def _taylor_green(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    kernel = cfg.pop("kernel", "cubic")
    return Simulation(scenes.taylor_green(dx=1.0 / (20, 30, 40)[level], kernel=kernel, **cfg))


def _taylor_green_run(sim) -> float:
    t, vmax = [], []
    fl = sim.fluid()
    for k in range(1, 11):
        sim.run(0.05 * k)
        t.append(sim.time)
        vmax.append(np.abs(np.asarray(sim.velocities)[fl]).max())
    rate = -np.polyfit(np.array(t), np.log(np.array(vmax)), 1)[0]
    exact = sim.scene.meta["decay_rate"]
    return abs(rate / exact - 1)


def _laplace(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    kernel = cfg.pop("kernel", "cubic")
    R = 1e-3
    return Simulation(scenes.static_drop(radius=R, dx=R / (8, 12, 16)[level], kernel=kernel, **cfg))


def _laplace_run(sim) -> float:
    from .. import analysis

    meta = sim.scene.meta
    sim.run(3 * meta["capillary_time"])
    return abs(analysis.mean_interior_pressure(sim) / meta["laplace"] - 1)


def _impact(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    kernel = cfg.pop("kernel", "cubic")
    return Simulation(scenes.drop_impact(resolution=(20, 30, 40)[level], kernel=kernel, **cfg))


def _impact_run(sim) -> float:
    from .. import analysis

    m = sim.scene.meta
    errs = []
    for ts in np.linspace(0.05, 0.3, 6):
        sim.run(m["impact_time"] + ts * m["time_scale"])
        errs.append(abs(analysis.spread_factor(sim) / analysis.rioboo(ts) - 1))
    return float(np.mean(errs))


#: Static drop of the surface-tension study: dx = 50 um, R/dx per level (the
#: radii of tests/test_surface_tension_csf.py::test_laplace_pressure).
ST_LAPLACE_DX = 5e-5
ST_LAPLACE_RADII = (8, 11, 15)
#: Mode-2 drop of the surface-tension study: R = 1 mm, R/dx per level.
ST_MODE2_RADII = (8, 12, 16)


def _st_laplace(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    n = ST_LAPLACE_RADII[level]
    return Simulation(scenes.static_drop(2, n * ST_LAPLACE_DX, ST_LAPLACE_DX, **cfg))


def _st_laplace_run(sim, t_end: float = 3.0) -> Tuple[float, str]:
    """Relax for ``t_end`` capillary times; p_in averaged over the last one
    (five samples a quarter capillary time apart), because the drop still
    breathes acoustically and one sample would measure the phase of that."""
    from .. import analysis

    meta = sim.scene.meta
    tc = meta["capillary_time"]
    ps = []
    for k in range(1, int(4 * t_end) + 1):
        sim.run(k * 0.25 * tc)
        if sim.time >= (t_end - 1.0) * tc - 1e-12:
            ps.append(analysis.mean_interior_pressure(sim))
    p_in = float(np.mean(ps))
    return abs(p_in / meta["laplace"] - 1), f"p_in {p_in:.0f} Pa vs sigma/R {meta['laplace']:.0f} Pa"


def _st_mode2(level: int, cfg: Dict[str, Any]):
    from .. import Simulation, scenes

    R = 1e-3
    return Simulation(scenes.oscillating_drop(2, R, R / ST_MODE2_RADII[level], **cfg))


def _st_mode2_run(sim, periods: float = 3.0, samples_per_period: int = 40) -> Tuple[float, str]:
    """Period error of the damped-cosine fit over ``periods`` theory periods.
    The note carries the fitted decay rate and the fit's rms residual over its
    amplitude, because the period alone can look plausible when the drop does
    not oscillate: an rms near 1 A (no oscillation in the signal) or a decay
    many times the theory's (an overdamped drop, whose fit is a decaying
    exponential) means the fitted "period" is not one."""
    from .. import analysis

    meta = sim.scene.meta
    T = meta["period"]
    ts, qs = analysis.mode2_series(sim, periods, samples_per_period)
    w, g, A, _, _, rms = analysis.fit_damped_cosine(ts, qs, meta["omega"], meta["decay_rate"])
    T_fit = 2 * math.pi / w
    return abs(T_fit / T - 1), (f"T_fit/T {T_fit / T:.3f}, decay {g:.0f} vs {meta['decay_rate']:.0f} 1/s, "
                                f"fit rms {rms / max(abs(A), 1e-300):.2f} A")


def _st_decay_run(sim, periods: float = 4.0, samples_per_period: int = 40) -> Tuple[float, str]:
    """Amplitude decay error of the damped-cosine fit over 1 to ``periods``
    theory periods (the first holds the forming surface layer of the viscous
    mode), against the drop's linear viscous mode
    (:func:`dropsph.analysis.viscous_drop_mode`)."""
    from .. import analysis

    meta = sim.scene.meta
    T = meta["period"]
    ts, qs = analysis.mode2_series(sim, periods, samples_per_period)
    late = ts >= T - 1e-12
    w, g, A, _, _, rms = analysis.fit_damped_cosine(ts[late], qs[late], meta["omega"], meta["decay_rate"])
    ref = meta["viscous_decay_rate"]
    return abs(g / ref - 1), (f"decay {g:.1f} vs {ref:.1f} 1/s (Lamb {meta['decay_rate']:.0f}), "
                              f"T_fit/T {2 * math.pi / w / T:.3f}, fit rms {rms / max(abs(A), 1e-300):.3f} A")


#: case -> (builder(level, physics overrides) -> Simulation, run+metric, metric description)
CASES: Dict[str, Tuple[Callable, Callable, str]] = {
    "hydrostatic": (lambda lv, c: _hydrostatic(lv, c)[0], lambda s: (s.run(5 * math.sqrt(0.1 / 9.81)), _hydrostatic_metric(s))[1],
                    "L2 pressure error at t = 5 sqrt(H/g), dx = H/10, H/15, H/20"),
    "dam_break": (_dam_break, _dam_break_run, "max |Z/Z_MM - 1| for T <= 3.4, dx = a/10, a/15, a/20"),
    "taylor_green": (_taylor_green, _taylor_green_run, "|decay rate / 8 pi^2 nu - 1| over t <= 0.5, L/dx = 20, 30, 40"),
    "laplace": (_laplace, _laplace_run, "|p_in / (sigma/R) - 1| after 3 capillary times, R/dx = 8, 12, 16"),
    "drop_impact": (_impact, _impact_run, "mean |D*/(2.8 t*^0.5) - 1| for t* in [0.05, 0.3], D/dx = 20, 30, 40"),
    "st_laplace": (_st_laplace, _st_laplace_run,
                   "2D static drop, |p_in / (sigma/R) - 1|, p_in averaged over the 3rd capillary time, "
                   "dx = 50 um, R/dx = 8, 11, 15"),
    "st_mode2": (_st_mode2, _st_mode2_run,
                 "2D mode-2 drop (R = 1 mm, V0 = 0.05 R omega), |T_fit / T - 1| of a damped-cosine fit "
                 "over 3 periods, R/dx = 8, 12, 16"),
    "st_decay": (_st_mode2, _st_decay_run,
                 "2D mode-2 drop (R = 1 mm), |decay / viscous mode's - 1| of a damped-cosine fit over 1-4 periods "
                 "(the linear viscous mode: 36.2 1/s), R/dx = 8, 12, 16"),
}

#: case -> the configurations it runs (keys of ``ALL_CONFIGS``).
CASE_CONFIGS: Dict[str, List[str]] = {c: list(CONFIGS) for c in CASES}
CASE_CONFIGS["st_laplace"] = ["csf", "iif_paper", "csf/cubic", "csf/no-band", "csf/kdk", "csf/pec"]
CASE_CONFIGS["st_mode2"] = list(SURFACE_TENSION_CONFIGS)
CASE_CONFIGS["st_decay"] = list(SURFACE_TENSION_CONFIGS)
#: The surface-tension part of the study.
SURFACE_TENSION_CASES = ["st_laplace", "st_mode2", "st_decay"]
