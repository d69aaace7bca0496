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

from dropsph import scenes

from conftest import dam_front_report

VARIANTS = {
    "riemann": dict(),  # the builder's default: Riemann-SPH with the limiter
    "classic": dict(formulation="classic"),
    "shepard_every_20": dict(shepard_every=20),
    "gradient_correction": dict(gradient_correction=True),
    "xsph_0.3": dict(xsph=0.3),
}

#: §11.5: 15 % before the release phase ends (T < 1.9), 10 % after.
EARLY_T, EARLY_TOL, LATE_TOL = 1.9, 0.15, 0.10
#: §11.5: Z at a/30 and a/40 within 3 % of each other.
CONVERGENCE_TOL = 0.03

#: Configurations that do not meet the criterion, with what was measured
#: (2026-12-16, tests/conftest.py run_dam_break). Keyed by (variant, dx = a/n).
KNOWN = {
    ("shepard_every_20", 20): "stops with particle clumping at T = 3.347 (step 4357, 0.100 dx) just before the "
                              "last Martin & Moyce point; the front is within +12.5% before and +7.1% after T = 1.9",
    ("gradient_correction", 20): "stops with particle clumping in the surge toe at T = 2.516 (step 3258, 0.100 dx); "
                                 "+9.8% before and +6.2% after T = 1.9 until then",
    ("gradient_correction", 30): "stops with particle clumping at T = 2.117 (step 4093, 0.099 dx)",
}
#: At a/40 every Riemann configuration stops with particle clumping, so the
#: convergence check cannot be made (measured 2026-12-16).
KNOWN_A40 = {
    "riemann": "a/40 stops with particle clumping at T = 1.887 (step 4849, ids 70 and 71, the free-surface corner "
               "at the left wall, x = 2 dx, y = 58 dx, p = -80 Pa); a/30 is within +14.1% before and +9.6% after "
               "T = 1.9",
    "shepard_every_20": "a/40 stops with particle clumping at T = 1.900 (step 4883, ids 70 and 71, as the default); "
                        "a/30 is within +13.6% / +8.5%",
    "gradient_correction": "a/30 stops with particle clumping at T = 2.117 (step 4093) and a/40 at T = 1.205 "
                           "(step 3065)",
    "xsph_0.3": "a/40 stops with particle clumping at T = 2.069 (step 5327); a/30 is within +14.3% / +8.3%",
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


def _known(request, variant, resolution):
    reason = KNOWN.get((variant, resolution))
    if reason:
        # a marker, not pytest.xfail(): the run and the assertion still
        # happen, so a fix shows as a strict XPASS failure
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"known (docs/validation.md, open): {reason}"))


def test_dam_break_front_meets_the_criterion_with_each_switch(dam_break, variant, request):
    _known(request, variant, 20)
    r = dam_break(20, **VARIANTS[variant])
    assert not criterion_failures(r), dam_front_report(r) + "\n" + "\n".join(criterion_failures(r))


def test_dam_break_ritter_limit_penetration_and_mass_with_each_switch(dam_break, variant, request):
    if variant == "classic":
        request.applymarker(pytest.mark.xfail(strict=True, reason=(
            "known (docs/validation.md, open): classic WCSPH lets fluid cross the floor surface by 0.0043 dx at "
            "a/20 (measured 2026-12-16; the penetration guard allows 0.5 dx)")))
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
        request.applymarker(pytest.mark.xfail(strict=True, reason=f"known (docs/validation.md, open): {KNOWN_A40[variant]}"))
    r30 = dam_break(30, **VARIANTS[variant])
    r40 = dam_break(40, **VARIANTS[variant])
    bad = [f"a/30 {b}" for b in criterion_failures(r30)] + [f"a/40 {b}" for b in criterion_failures(r40)]
    diff = r30["Z_mm"] / r40["Z_mm"] - 1
    bad += [f"a/30 vs a/40 at T = {t}: {d:+.1%}" for t, d in zip(scenes.MARTIN_MOYCE[:, 0], diff)
            if not abs(d) <= CONVERGENCE_TOL]
    assert not bad, "\n".join([dam_front_report(r30), dam_front_report(r40), *bad])
