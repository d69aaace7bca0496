"""Sessile drops and the contact-angle fit (docs/theory.md §7.5, 11.6).

The angle is measured by ``dropsph.wetting.fit_contact_angle``: a circle
fitted to the free-surface particles more than 2h above the wall,
cos(theta) = -(y_c - y_s)/R_c. The fit itself is first checked on
synthetic lattice-filled caps of known angle.

Two kinds of runs:
- the issue's case, ``scenes.sessile_drop(contact_angle=theta)``, which
  starts as the cap of the requested angle; and
- a common start (the 90 degree cap) with the wall strength of 60, 90 and
  120 degrees, so that the measured angle is the response to s_fw/s_ff and
  not a memory of the initial shape. Theta must fall as s_fw/s_ff grows and
  reach the requested angle within 10 degrees.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import dropsph
from dropsph import scenes
from dropsph.wetting import contact_angle_details, fit_circle, fit_contact_angle, free_surface_particles

R0 = 1e-3


# ------------------------------------------------------------ the measurement
def synthetic_cap(theta_deg, n=20):
    """Lattice-filled circular cap of angle theta and area pi R0^2 on y_s = 0,
    the same construction as scenes.sessile_drop, without running anything."""
    sc = scenes.sessile_drop(2, R0, R0 / n, contact_angle=theta_deg)
    return sc.fluid_positions, sc.dx


def test_fit_circle_exact_points():
    rng = np.random.default_rng(0)
    a = rng.uniform(0.2, 2.5, 40)
    pts = np.stack([0.3 + 2.0 * np.cos(a), -0.7 + 2.0 * np.sin(a)], axis=1)
    c, R, rms = fit_circle(pts)
    assert np.allclose(c, [0.3, -0.7], atol=1e-10) and R == pytest.approx(2.0, abs=1e-10) and rms < 1e-10
    pts3 = rng.normal(size=(60, 3))
    pts3 = 1.5 * pts3 / np.linalg.norm(pts3, axis=1)[:, None] + [1, 2, 3]
    c3, R3, _ = fit_circle(pts3)
    assert np.allclose(c3, [1, 2, 3], atol=1e-10) and R3 == pytest.approx(1.5, abs=1e-10)


@pytest.mark.parametrize("theta", [45.0, 60.0, 90.0, 120.0, 135.0])
def test_fit_recovers_the_angle_of_a_synthetic_cap(theta):
    x, dx = synthetic_cap(theta)
    d = contact_angle_details(positions=x, dx=dx, smoothing_length=1.3 * dx, wall_surface=0.0)
    assert d["theta"] == pytest.approx(theta, abs=3.0), d
    assert d["theta_cap"] == pytest.approx(theta, abs=6.0), d
    assert d["n_points"] >= 8
    assert d["rms"] < 0.5 * dx


def test_surface_particles_are_the_outer_layer():
    x, dx = synthetic_cap(90.0)
    surf = free_surface_particles(x, dx)
    r = np.linalg.norm(x - [0.0, 0.0], axis=1)
    Rc = math.sqrt(len(x) * dx * dx / (math.pi / 2))  # semicircle of the same area
    upper = surf[x[surf, 1] > 2.6 * dx]
    assert len(upper) > 20
    assert np.all(r[upper] > Rc - 1.5 * dx)
    # the neighbour-count alternative agrees on the upper surface
    alt = free_surface_particles(x, dx, method="neighbours")
    assert len(np.intersect1d(upper, alt)) >= 0.8 * len(upper)


def test_fit_contact_angle_accepts_a_simulation():
    sim = dropsph.Simulation(scenes.sessile_drop(2, R0, R0 / 12, contact_angle=90.0))
    assert fit_contact_angle(sim) == pytest.approx(90.0, abs=4.0)


# ----------------------------------------------------------------- the physics
_runs: dict = {}


def relax_sessile(requested, start, n=12, t_end=5.0, t_mean=None, dim=2):
    """Angle after t_end capillary times: the mean of the fits over the last
    one, or from t_mean on."""
    t_mean = t_end - 1.0 if t_mean is None else t_mean
    key = (requested, start, n, t_end, t_mean, dim)
    if key in _runs:
        return _runs[key]
    dx = R0 / n
    sc = scenes.sessile_drop(dim, R0, dx, contact_angle=requested)
    if start != requested:
        geo = scenes.sessile_drop(dim, R0, dx, contact_angle=start)
        sc = dropsph.Scene(dim, dx, geo.fluid_positions, wall_positions=geo.wall_positions, physics=sc.physics,
                           kernel=sc.kernel, smoothing_ratio=sc.smoothing_ratio,
                           meta=dict(geo.meta, contact_angle=requested), name=f"sessile_drop_{dim}d")
    sim = dropsph.Simulation(sc)
    tc = sc.meta["capillary_time"]
    thetas, error = [], None
    try:
        for k in range(1, int(4 * t_end) + 1):
            sim.run(k * 0.25 * tc)
            if sim.time >= t_mean * tc * (1 - 1e-9):
                thetas.append(fit_contact_angle(sim))
    except (dropsph.StabilityError, dropsph.DivergenceError) as exc:
        error = f"{type(exc).__name__} at t = {sim.time / tc:.2f} tau_cap: {str(exc).splitlines()[0]}"
    nf = sim.n_fluid
    y = np.asarray(sim.positions)[:nf, -1]
    out = dict(theta=float(np.mean(thetas)) if thetas else float("nan"),
               error=error,
               below_wall=int(np.sum(y < -0.5 * dx)),
               diagnostics=dict(sim.diagnostics(), steps=sim.steps))
    _runs[key] = out
    return out


@pytest.mark.parametrize("theta", [60.0, 90.0, 120.0])
def test_sessile_drop_reaches_the_requested_angle(theta):
    r = relax_sessile(theta, theta)
    assert r["error"] is None, r
    assert r["below_wall"] == 0
    assert r["theta"] == pytest.approx(theta, abs=10.0), r


def test_angle_from_a_common_start():
    """docs/theory.md §11.6: from the same half disc (90 deg), the drop
    spreads or retracts to the wall's angle. After the release the cap
    rocks about its equilibrium (theta from 44 to 65 deg on its way to 60,
    from 99 to 180 on its way to 120, measured); the angle is the mean of
    the fits over 10-20 capillary times (measured at R/dx = 12: 54.9, 121.8
    deg). A wall that imposed no angle would leave 90 deg."""
    # While the cap rocks, CSF with shifting brings a few surface pairs below
    # the 0.4 dx warning for one episode of some hundred steps, and they
    # separate again (measured, 2026-12-17, of about 11900 steps each: 60
    # deg 116 steps at 12.75 tau_cap, closest 0.361 dx; 90 deg 220 steps at
    # 17-17.5, 0.347 dx; 120 deg 198 steps at 16.5-17, 0.378 dx; the error
    # is at 0.1 dx). Expected, so asserted and bounded here.
    with pytest.warns(dropsph.StabilityWarning, match=r"dx apart \(warning below 0\.4 dx\)"):
        theta = {t: relax_sessile(t, 90.0, t_end=20.0, t_mean=10.0) for t in (60.0, 90.0, 120.0)}
    report = {t: (round(r["theta"], 1), r["error"]) for t, r in theta.items()}
    for t, r in theta.items():
        diag = r["diagnostics"]
        assert diag["min_pair_distance_dx"] > 0.3, (t, diag)
        assert diag["pair_distance_warnings"] < 0.03 * diag["steps"], (t, diag)
        assert diag["compression_warnings"] == 0, (t, diag)
    assert all(r["error"] is None and r["below_wall"] == 0 for r in theta.values()), report
    assert theta[60.0]["theta"] < theta[90.0]["theta"] < theta[120.0]["theta"], report
    for t, r in theta.items():
        assert r["theta"] == pytest.approx(t, abs=10.0), report


@pytest.mark.slow
# Not an expected, bounded approach and not yet fixed, so its warnings stay
# printed (exempt from the pytest configuration's error) rather than hidden:
# measured (2026-12-17, 60 deg, 2 threads) pairs below 0.4 dx in episodes
# from 4.5 tau_cap to the end (10), about 700 of 3430 steps, closest 0.268
# dx at 5.25, 0.267 at 8 and 0.239 at 9.25 tau_cap (error at 0.1 dx).
@pytest.mark.filterwarnings("default::dropsph.StabilityWarning")
@pytest.mark.parametrize("theta", [
    60.0,
    pytest.param(120.0, marks=pytest.mark.xfail(strict=True, reason=(
        "measured (3D, R/dx = 8, 2026-12-16): from the hemisphere the cap retracts to 137 deg at 1.25 tau_cap, "
        "then spreads into a flat film (fitted 5-44 deg at 4-5.5 tau_cap) and the fit fails (180 deg) from "
        "5.75 tau_cap; mean 156.6 deg over 5-10 tau_cap"))),
])
def test_hemisphere_reaches_the_requested_angle(theta):
    """The 3D common start: a hemisphere on a 60 or 120 deg wall, the mean
    fitted angle over 5-10 capillary times within 10 deg (measured 52.4 deg
    for 60)."""
    assert relax_sessile(theta, 90.0, n=8, t_end=10.0, t_mean=5.0, dim=3)["theta"] == pytest.approx(theta, abs=10.0)
