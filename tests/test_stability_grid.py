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
#: (``python scripts/stability_grid.py``; docs/validation.md §8). None since
#: the ``"classic"`` preset has the artificial pressure and particle shifting
#: and the ``"default"`` preset shifting with CSF (re-measured 2026-12-17).
KNOWN_FAILURES: dict = {}

#: The default suite's cells, N = 20, cubic spline (whose pairing is the
#: closer one): every preset on both cases, the builder on the dam break and
#: two corrections switched off on the impact (2026-12-17, 2 shared cores:
#: 3-16 s per impact cell, 7-25 s per dam break); the rest of the grid is in
#: the slow part.
QUICK = [
    ("builder", "cubic", "dam_break", 20),
    ("preset:default", "cubic", "dam_break", 20),
    ("preset:paper", "cubic", "dam_break", 20),
    ("preset:classic", "cubic", "dam_break", 20),
    ("shepard", "cubic", "impact", 20),
    ("gradient_correction", "cubic", "impact", 20),
    ("preset:default", "cubic", "impact", 20),
    ("preset:paper", "cubic", "impact", 20),
    ("preset:classic", "cubic", "impact", 20),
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


def test_presets_carry_the_stabilisers_the_grid_needs():
    """The presets' stabilisers that the impact cells need (docs/validation.md
    §8): ``"classic"`` has the artificial pressure and shifting whatever the
    scene; ``"default"`` has shifting only with CSF surface tension (its
    measured failure), ``"paper"`` none (the paper has none)."""
    from dropsph import Physics

    classic = Physics.preset("classic")
    assert (classic.tensile_correction, classic.shifting) == (0.2, 2.0)
    assert Physics.preset("default").shifting == 0.0
    assert Physics.preset("default", surface_tension=0.0728).shifting == 2.0
    assert Physics.preset("default", surface_tension=0.0728, shifting=0.0).shifting == 0.0
    assert Physics.preset("default", surface_tension=0.0728, surface_tension_model="iif_paper").shifting == 0.0
    assert Physics.preset("paper", surface_tension=0.0728).shifting == 0.0
