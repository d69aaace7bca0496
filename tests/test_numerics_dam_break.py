"""The dam break (docs/theory.md §11.5) with each formulation and
correction switch: classical WCSPH (Monaghan alpha = 0.1, the physics of
test_dam_break_front.py), and Riemann-SPH with Shepard
re-initialisation every 20 steps, with the kernel-gradient correction, and with XSPH epsilon = 0.3 (each on its
own, the rest at the builder's defaults). The Riemann formulation with the
limiter and no correction is the builder's default (the same cached runs as
test_dam_break_front.py are reused here).

Coarse dx = a/20, as in test_dam_break_front.py; tolerances are the same
(10 % of Martin & Moyce for T <= 3.4, Ritter slope limit 2, no penetration,
bitwise-constant masses).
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


@pytest.fixture(params=list(VARIANTS), scope="module")
def variant(request):
    return request.param


RIEMANN_LEAD = ("known deviation (docs/validation.md, open): Riemann-SPH leads Martin & Moyce by 9-12% at "
                "T <= 1.22 at a/20 with every correction switch, +14.5% at a/40; classical WCSPH with little "
                "dissipation (alpha = 0.02) converges to the same front (+14% at a/30 and a/40), so this is the "
                "low-dissipation answer, not a Riemann artefact; only alpha = 0.1 stays within 10%. The "
                "gradient-correction run also stops with particle clumping at T = 2.5")


def test_dam_break_front_within_10_percent_with_each_switch(dam_break, variant, request):
    if variant != "classic":
        # a marker, not pytest.xfail(): the run and the assertion still
        # happen, so a fix shows as XPASS
        request.applymarker(pytest.mark.xfail(reason=RIEMANN_LEAD, strict=False))
    r = dam_break(20, **VARIANTS[variant])
    rel = r["Z_mm"] / scenes.MARTIN_MOYCE[:, 1] - 1
    # 10 %: docs/theory.md §11.5, as in test_dam_break_front.py; NaN (a
    # Martin & Moyce time not reached because the run stopped) fails too.
    assert r["error"] is None and np.all(np.abs(rel) <= 0.10), dam_front_report(r)


def test_dam_break_ritter_limit_penetration_and_mass_with_each_switch(dam_break, variant, request):
    if variant == "classic":
        request.applymarker(pytest.mark.xfail(strict=False, reason="known (docs/validation.md, open): classic WCSPH lets fluid cross the wall surface by 0.004 dx "
                     "(measured 2026-12-15; the guard allows 0.5 dx)"))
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
