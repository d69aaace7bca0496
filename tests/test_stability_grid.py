"""The documented configurations run without pairing or clumping.

Cells of ``scripts/stability_grid.py`` (docs/validation.md, "Stability of
the documented configurations"): each configuration (the builder's
defaults, one correction toggled alone, the three presets of
``Physics.preset`` with the case's physical parameters) with both kernels
(cubic spline and Wendland C2, both at h = 1.3 dx) on the small dam
break (column 0.1 x 0.2 m, tank 0.5 m, to T = 3.4) and the paper's 2D
impact (We 483, to t* = 3) must reach the end without a stability or
divergence error. The default suite runs the cheap cells at the smallest
size (dx = a/20, D/dx = 20); the larger ones are ``slow``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _grid():
    spec = importlib.util.spec_from_file_location("stability_grid", ROOT / "scripts" / "stability_grid.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


GRID = _grid()

#: Cells that fail today: (config, kernel, case, N) -> the measured error
#: (2026-12-17, ``python scripts/stability_grid.py``; docs/validation.md).
_CLASSIC_IMPACT = ("classic preset on the impact (no artificial pressure, CSF, no XSPH/Shepard/gradient "
                   "correction): StabilityError, particle clumping below 0.1 dx (at D/dx = 20 in the "
                   "lowest particle layers on the wall: tensile instability), ")
_DEFAULT_IMPACT = "default preset on the impact (CSF instead of the builder's IIF): StabilityError, "
KNOWN_FAILURES: dict = {
    ("preset:classic", "cubic", "impact", 20): _CLASSIC_IMPACT + "step 479, t* = 0.144 (measured)",
    ("preset:classic", "wendland", "impact", 20): _CLASSIC_IMPACT + "step 938, t* = 0.407 (measured)",
    ("preset:classic", "cubic", "impact", 30): _CLASSIC_IMPACT + "step 537, t* = 0.114 (measured)",
    ("preset:classic", "wendland", "impact", 30): _CLASSIC_IMPACT + "step 545, t* = 0.117 (measured)",
    ("preset:classic", "cubic", "impact", 40): _CLASSIC_IMPACT + "step 569, t* = 0.093 (measured)",
    ("preset:classic", "wendland", "impact", 40): _CLASSIC_IMPACT + "step 569, t* = 0.093 (measured)",
    ("preset:default", "cubic", "impact", 30): _DEFAULT_IMPACT + "particle clumping below 0.1 dx in the lamella, "
                                               "step 4229, t* = 1.55 (measured)",
    ("preset:default", "cubic", "impact", 40): _DEFAULT_IMPACT + "particle clumping below 0.1 dx, step 2428, "
                                               "t* = 0.63 (measured)",
    # ("preset:default", "wendland", "impact", 40) stopped by wall penetration at t* = 1.23 with the
    # midpoint integrator; with the pec default it runs to t* = 3 (2026-12-17): the lamella's pairing
    # is marginal, where and when it closes follows the step sequence (docs/validation.md §8)
}

#: The default suite's cells, N = 20: a few cheap passing ones of each case
#: and the two impacts that fail within 1000 steps (2026-12-17, 2 shared
#: cores: 26 s in all at load 2.6, 76 s at load 9.6, 12-19 s per passing
#: cell there); the rest of the grid is in the slow part.
QUICK = [
    ("builder", "cubic", "dam_break", 20),
    ("preset:classic", "cubic", "dam_break", 20),
    ("shepard", "cubic", "impact", 20),
    ("gradient_correction", "cubic", "impact", 20),
    ("preset:paper", "cubic", "impact", 20),
    ("preset:classic", "cubic", "impact", 20),
    ("preset:classic", "wendland", "impact", 20),
]

#: The slow suite's cells: everything else of the grid.
SLOW = [
    (config, kernel, case, n)
    for n in GRID.RESOLUTIONS
    for case in GRID.CASES
    for kernel in GRID.KERNELS
    for config in GRID.CONFIGS
    if (config, kernel, case, n) not in QUICK
]


def _param(cell, *marks):
    reason = KNOWN_FAILURES.get(cell)
    if reason is not None:
        marks = marks + (pytest.mark.xfail(strict=True, raises=AssertionError, reason=reason),)
    return pytest.param(*cell, marks=marks, id="-".join(str(c) for c in cell))


def _check(config, kernel, case, n):
    row = GRID.run_cell(config, kernel, case, n)
    assert row["outcome"] == "ok", (
        f"{config}/{kernel}/{case}/{n}: {row['outcome']} at {row['reached']} (of {row['t_end']})")
    assert row["reached"] >= row["t_end"] - 1e-3, row


@pytest.mark.parametrize("config,kernel,case,n", [_param(c) for c in QUICK])
def test_documented_configuration_runs_without_stability_error(config, kernel, case, n, restore_threads):
    _check(config, kernel, case, n)


@pytest.mark.slow
@pytest.mark.parametrize("config,kernel,case,n", [_param(c) for c in SLOW])
def test_documented_configuration_runs_without_stability_error_slow(config, kernel, case, n, restore_threads):
    _check(config, kernel, case, n)
