"""Water hammer (docs/theory.md §11.7): a slab of height L_c = 0.1 m, periodic in
x, moving at U = 1 m/s onto a fixed wall (``scenes.water_hammer``).

Theory: for 0 < t < 2 L_c / c0 the wall pressure is rho0 c0 U (1 + O(Ma)).
The O(Ma) term is not small for the Tait EOS: its nonlinearity
(1 + rho c'/c = (gamma + 1)/2 = 4) makes the shock faster than c0 by about
2U, so the exact (Rankine-Hugoniot) wall pressure is rho0 c0 U (1 + 2 Ma)
to first order: +10 % at the builder's default Ma = U/c0 = 0.05. The 5 %
acceptance against rho0 c0 U is therefore checked at Ma = 0.01 (c0 = 100 m/s,
correction +2 %), for both the limited and the full (paper) solver, and the
default Ma = 0.05 is checked against the exact Tait shock pressure.

Measurement: the mean pressure of the wall particles' top layer (Adami
extrapolation from the fluid, docs/theory.md §8) over t in [0.3, 0.8] x 2 L_c/c0:
after the contact transient, before the rarefaction from the free surface
(smeared over a few h by SPH) reaches the wall. No penetration: no fluid
particle ever below the wall surface y_s = 0.
"""

from __future__ import annotations

import numpy as np
import pytest

import dropsph
from dropsph import scenes

RHO0 = 1000.0


def tait_shock_pressure(c0, u, rho0=RHO0, gamma=7.0):
    """Exact wall pressure of a Tait fluid (no background pressure) brought
    to rest from speed u: mass rho0 (W + u) = rho1 W and momentum
    p1 = rho0 (W + u) u across the reflected shock of speed W, with
    p1 = B((rho1/rho0)^gamma - 1), B = rho0 c0^2 / gamma. Bisection on
    x = rho1/rho0 (p1 = rho0 u^2 x / (x - 1) from the jump conditions)."""
    b = rho0 * c0 * c0 / gamma
    f = lambda x: rho0 * u * u * x / (x - 1) - b * (x**gamma - 1)  # noqa: E731
    lo, hi = 1 + 1e-9, 2.0  # f > 0 near 1, f < 0 at 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) > 0 else (lo, mid)
    x = 0.5 * (lo + hi)
    return b * (x**gamma - 1)


def hammer(dx, sound_speed, limiter):
    """Run one 2 L_c / c0 period; returns (t / period, wall-layer mean
    pressure, fluid first-layer mean pressure, lowest fluid y) series."""
    sc = scenes.water_hammer(dx=dx, sound_speed=sound_speed, riemann_limiter=limiter)
    sim = dropsph.Simulation(sc)
    period = sc.meta["duration"]
    kinds = np.asarray(sim.kinds)
    x = sim.positions
    wall = kinds == 1
    top = wall & np.isclose(x[:, 1], x[wall, 1].max())
    fluid = kinds == 0
    t, p_wall, p_fluid, y_min = [], [], [], []
    while sim.time < period:
        sim.step(1)
        y = x[:, 1]
        t.append(sim.time / period)
        p_wall.append(np.asarray(sim.pressures)[top].mean())
        p_fluid.append(np.asarray(sim.pressures)[fluid & (y < 1.5 * dx)].mean())
        y_min.append(y[fluid].min())
    return np.array(t), np.array(p_wall), np.array(p_fluid), float(np.min(y_min)), sc.meta


WINDOW = (0.3, 0.8)


@pytest.fixture(scope="module")
def low_mach():
    """Ma = 0.01 (c0 = 100 m/s), dx = L_c/40, both solvers (about 250 steps each)."""
    return {lim: hammer(0.0025, 100.0, lim) for lim in (True, False)}


@pytest.mark.parametrize("limiter", [True, False], ids=["limited", "full"])
def test_water_hammer_wall_plateau_within_5_percent_of_rho_c_u(low_mach, limiter):
    t, p_wall, p_fluid, y_min, meta = low_mach[limiter]
    sel = (t > WINDOW[0]) & (t < WINDOW[1])
    plateau = p_wall[sel].mean() / meta["plateau"]
    fluid_side = p_fluid[sel].mean() / meta["plateau"]
    # 5 %: docs/theory.md §11.7, with the Tait correction of +2 % at Ma = 0.01
    assert abs(plateau - 1) <= 0.05, f"wall plateau {plateau:.4f} rho0 c0 U (fluid side {fluid_side:.4f})"
    # the first fluid layer carries the same pressure (wall state = fluid state)
    assert abs(fluid_side - plateau) <= 0.02, (plateau, fluid_side)
    # it is a plateau, not a mean over a ramp: every sample in the window
    # within 15 % (the edges of the window see the smeared contact and
    # rarefaction fronts)
    assert np.all(np.abs(p_wall[sel] / meta["plateau"] - 1) <= 0.15), p_wall[sel] / meta["plateau"]


@pytest.mark.parametrize("limiter", [True, False], ids=["limited", "full"])
def test_water_hammer_no_penetration(low_mach, limiter):
    t, p_wall, p_fluid, y_min, meta = low_mach[limiter]
    # the first fluid layer starts at dx/2 and is compressed by U/c0 = 1 %:
    # nothing may reach the wall surface y_s = 0
    assert y_min > 0.0, f"lowest fluid y = {y_min / 0.0025:.3f} dx"


def test_water_hammer_limited_and_full_solver_agree(low_mach):
    means = {}
    for lim, (t, p_wall, _, _, meta) in low_mach.items():
        sel = (t > WINDOW[0]) & (t < WINDOW[1])
        means[lim] = p_wall[sel].mean()
    # 5 %: docs/theory.md §11.7 (the limiter acts in compression only and the
    # hammer is a pure compression, so both should give the acoustic jump)
    assert abs(means[True] / means[False] - 1) <= 0.05, means


@pytest.mark.filterwarnings("ignore:step .* density:UserWarning")  # 5 % compression is expected at Ma = 0.05
@pytest.mark.parametrize("limiter", [True, False], ids=["limited", "full"])
def test_water_hammer_default_mach_matches_tait_shock_pressure(limiter):
    """The builder's default c0 = 20 m/s (Ma = 0.05), dx = L_c/20: the wall
    pressure is the exact Tait shock pressure 1.100 rho0 c0 U, not rho0 c0 U."""
    t, p_wall, _, y_min, meta = hammer(0.005, 20.0, limiter)
    exact = tait_shock_pressure(20.0, 1.0)
    assert exact / meta["plateau"] == pytest.approx(1.100, abs=1e-3)  # = 1 + 2 Ma to first order
    # window [0.2, 0.6]: at Ma = 0.05 the reflected shock runs at c0 + 2U
    # and the rarefaction returns about 10 % earlier than 2 L_c / c0
    sel = (t > 0.2) & (t < 0.6)
    plateau = p_wall[sel].mean() / exact
    # 3 %: the nonlinear theory is exact; what remains is the smeared shock
    # of a 20-layer slab (measured within 0.5 %)
    assert abs(plateau - 1) <= 0.03, f"wall plateau {plateau:.4f} of the Tait shock pressure"
    assert y_min > 0.0
