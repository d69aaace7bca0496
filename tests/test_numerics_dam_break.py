"""The dam break (docs/theory.md §11.5) with each formulation and
correction switch: classical WCSPH (Monaghan alpha = 0.1, the physics of
test_dam_break_front.py), and Riemann-SPH with Shepard re-initialisation
every 20 steps, with the kernel-gradient correction, and with XSPH
epsilon = 0.3 (each on its own, the rest at the builder's defaults). The
Riemann formulation with the limiter and no correction is the builder's
default (the same cached runs as test_dam_break_front.py are reused here).

Criterion (§11.5): the front Z = x_front / a is within 15 % of Martin &
Moyce for T < 1.9 and within 10 % for 1.9 <= T <= 3.4, the run reaches
T = 3.4 without a stability error, the front is slower than the Ritter
limit dZ/dT = 2, and Z at a/30 and a/40 agree within 3 % (convergence,
under ``-m slow``). The default suite runs a/20.
"""

from __future__ import annotations

import numpy as np
import pytest

from dropsph import Physics, scenes

from conftest import dam_front_report

VARIANTS = {
    "riemann": dict(),  # the builder's default: Riemann-SPH with the limiter
    "classic": dict(formulation="classic"),
    "shepard_every_20": dict(shepard_every=20),
    "gradient_correction": dict(gradient_correction=True),
    "xsph_0.3": dict(xsph=0.3),
    # measured 2026-12-24: a/20 +8.0% at T = 1.219, +3.8% at 1.997; a/40
    # +12.4%, +9.95%; a/30 and a/40 within 2.2%
    "riemann_reconstruction": dict(riemann_reconstruction=True),
}

#: §11.5: 15 % before the release phase ends (T < 1.9), 10 % after.
EARLY_T, EARLY_TOL, LATE_TOL = 1.9, 0.15, 0.10
#: §11.5: Z at a/30 and a/40 within 3 % of each other.
CONVERGENCE_TOL = 0.03

#: Configurations that do not meet the criterion at a/30 and a/40, with what
#: was measured (2026-12-16, tests/conftest.py run_dam_break, the builder's
#: particle shifting A = 2 on). Every run reaches T = 3.4 without a stability
#: error and a/30 is within the bands; at a/40 the low-dissipation Riemann
#: front leads by slightly more than 10 % at T = 1.997, the first point of
#: the 10 % band (a/30 -> a/40 agree within 1.5 %, so this is the converged
#: front, not noise).
KNOWN_A40 = {
    "riemann": "a/40 leads Martin & Moyce by +10.4% at T = 1.997 (band 10%; +11.4%, +14.7% before, +8.2%, +5.7% "
               "after); a/30 +9.6% there",
    "shepard_every_20": "a/40 leads by +10.2% at T = 1.997 (band 10%); a/30 +9.6%",
    "gradient_correction": "a/40 leads by +15.1% at T = 1.219 (band 15%) and +10.7% at T = 1.997 (band 10%); "
                           "a/30 +13.5% and +9.5%",
    "xsph_0.3": "a/40 leads by +10.5% at T = 1.997 (band 10%); a/30 +9.1%",
}


@pytest.fixture(params=list(VARIANTS), scope="module")
def variant(request):
    return request.param


def criterion_failures(r: dict) -> list:
    """What in run ``r`` breaks the §11.5 front bands (empty if it meets them)."""
    bad = []
    if r["error"] is not None:
        bad.append(r["error"])
    T = scenes.MARTIN_MOYCE[:, 0]
    rel = r["Z_mm"] / scenes.MARTIN_MOYCE[:, 1] - 1
    tol = np.where(T < EARLY_T, EARLY_TOL, LATE_TOL)
    # NaN (a Martin & Moyce time not reached) is a failure too
    for t, e, lim in zip(T, rel, tol):
        if not abs(e) <= lim:
            bad.append(f"T = {t}: {e:+.1%} (band {lim:.0%})")
    return bad


def test_dam_break_front_meets_the_criterion_with_each_switch(dam_break, variant):
    r = dam_break(20, **VARIANTS[variant])
    assert not criterion_failures(r), dam_front_report(r) + "\n" + "\n".join(criterion_failures(r))
    # no pairing: the closest pair stays above the guard's warning level
    # (docs/theory.md §12), so the run is healthy, not only unstopped
    assert r["min_pair_dx"] >= 0.4, f"closest fluid pair {r['min_pair_dx']:.3f} dx"


def test_dam_break_ritter_limit_penetration_and_mass_with_each_switch(dam_break, variant):
    r = dam_break(20, **VARIANTS[variant])
    T, Z = r["T"], r["Z"]
    # front speed over windows of 0.5 in T (see test_dam_break_front.py) below
    # the Ritter limit dZ/dT = 2
    slope = (Z[5:] - Z[:-5]) / (T[5:] - T[:-5])
    assert slope.max() < 2.0, f"max dZ/dT = {slope.max():.3f}"
    # no fluid below the floor surface y = 0 or left of the wall surface x = 0
    assert r["min_y"] > 0.0 and r["min_x"] > 0.0, (r["min_y"] / r["dx"], r["min_x"] / r["dx"])
    # Shepard, KGC and XSPH change densities, volumes and positions, never
    # masses (5.3): bitwise equality
    assert r["masses0"].tobytes() == r["masses1"].tobytes()


@pytest.mark.slow
def test_dam_break_front_meets_the_criterion_and_converges(dam_break, variant, request):
    """§11.5 in full: the bands at a/30 and a/40, and Z at a/30 and a/40
    within 3 % at every Martin & Moyce time."""
    if variant in KNOWN_A40:
        # a marker, not pytest.xfail(): the runs and the assertion still
        # happen, so a fix shows as a strict XPASS failure
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"known (docs/validation.md, open): {KNOWN_A40[variant]}"))
    r30 = dam_break(30, **VARIANTS[variant])
    r40 = dam_break(40, **VARIANTS[variant])
    bad = [f"a/30 {b}" for b in criterion_failures(r30)] + [f"a/40 {b}" for b in criterion_failures(r40)]
    diff = r30["Z_mm"] / r40["Z_mm"] - 1
    bad += [f"a/30 vs a/40 at T = {t}: {d:+.1%}" for t, d in zip(scenes.MARTIN_MOYCE[:, 0], diff)
            if not abs(d) <= CONVERGENCE_TOL]
    assert not bad, "\n".join([dam_front_report(r30), dam_front_report(r40), *bad])


#: The documented small dam break (column 0.1 x 0.2 m in a 0.5 m tank,
#: dx = 0.005 = a/20) with the configurations that used to stop with particle
#: clumping, and every preset (given as ``physics=``, which replaces the
#: builder's defaults, so shifting is passed with it). Closest pair measured
#: 2026-12-16: 0.655, 0.521, 0.560, 0.604, 0.634 dx; without shifting the
#: second stops at T = 3.09 and the classic preset at T = 1.92.
SMALL = {
    "classic_alpha_0.05": lambda: dict(formulation="classic", artificial_viscosity=0.05),
    "riemann_kgc_shepard_xsph": lambda: dict(gradient_correction=True, shepard_every=20, xsph=0.3),
    **{f"preset_{name}": (lambda name=name: dict(physics=Physics.preset(name, shifting=2.0)))
       for name in ("default", "paper", "classic")},
}


@pytest.mark.parametrize("config", list(SMALL))
def test_small_dam_break_runs_to_T_3_4_without_pairing(config):
    import dropsph

    sc = scenes.dam_break(column_width=0.1, column_height=0.2, tank_length=0.5, dx=0.005, **SMALL[config]())
    sim = dropsph.Simulation(sc)
    sim.run(3.4 * sc.meta["time_scale"])  # a StabilityError fails the test
    closest = sim.diagnostics()["min_pair_distance_dx"]
    assert closest >= 0.4, f"closest fluid pair {closest:.3f} dx"
