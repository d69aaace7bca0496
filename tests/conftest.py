"""Shared fixtures of the simulation tests.

Every simulation test in this directory runs at deliberately coarse
resolution so that the default (non-slow) suite stays within a few minutes
on two shared cores; full-resolution or full-length versions carry
``@pytest.mark.slow`` and are excluded by default (see pyproject.toml; run
them with ``pytest -m slow``).
"""

from __future__ import annotations

import numpy as np
import pytest

import dropsph


@pytest.fixture(scope="session", autouse=True)
def private_cache_dir(tmp_path_factory):
    """Point dropsph's disk cache (relaxed drops) at a folder of this test
    session, never the user's home cache; subprocesses inherit it. Tests that
    build the same relaxed drop share the entry, as a user's runs would."""
    import os

    before = os.environ.get("DROPSPH_CACHE_DIR")
    path = tmp_path_factory.mktemp("dropsph-cache")
    os.environ["DROPSPH_CACHE_DIR"] = str(path)
    yield path
    if before is None:
        os.environ.pop("DROPSPH_CACHE_DIR", None)
    else:
        os.environ["DROPSPH_CACHE_DIR"] = before


@pytest.fixture
def restore_threads():
    """Restore the engine's worker-thread count after a test changes it with
    ``dropsph.set_num_threads`` (the pool is process-global)."""
    before = dropsph.get_num_threads()
    yield
    dropsph.set_num_threads(before)


# ---------------------------------------------------------------- dam break
#: Column width a of Martin & Moyce (1952), 2.25 in.
DAM_A = 0.05715

_dam_cache: dict = {}


def run_dam_break(resolution: int = 20, **physics) -> dict:
    """Run the 2D dam break of docs/theory.md §11.5 (``scenes.dam_break``, column
    a x 2a, tank 6a) at dx = a/resolution to T = t sqrt(2g/a) = 3.4 with the
    given physics overrides, and record the surge front.

    Returns a dict with ``T`` (sample times), ``Z`` (front/a with
    ``analysis.front_position``, i.e. max x + dx/2), ``Z_max`` (max x / a),
    ``Z_mm``/``Z_max_mm`` at the Martin & Moyce times, ``min_y``/``min_x``
    (lowest and leftmost fluid position over the run, m), ``dx`` and the
    masses before and after, ``min_pair_dx`` (the closest fluid pair over the
    run, in dx) and ``error`` (None, or the message of a
    StabilityError/DivergenceError that stopped the run; the series then end
    there and unreached Martin & Moyce points are NaN). Results are cached per argument set, so several
    tests can assert on one run."""
    from dropsph import analysis, scenes

    key = (resolution, tuple(sorted(physics.items())))
    if key in _dam_cache:
        return _dam_cache[key]
    a = DAM_A
    dx = a / resolution
    sim = dropsph.Simulation(scenes.dam_break(dx=dx, **physics))
    ts = sim.scene.meta["time_scale"]
    mm_T = scenes.MARTIN_MOYCE[:, 0]
    grid = np.unique(np.round(np.concatenate([np.arange(0.1, 3.41, 0.1), mm_T]), 6))
    masses0 = np.array(sim.masses)
    fl = np.asarray(sim.kinds) == 0
    T, Z, Zmax = [], [], []
    min_y, min_x = np.inf, np.inf
    error = None
    for t_nd in grid:
        try:
            sim.run(float(t_nd) * ts)
        except (dropsph.StabilityError, dropsph.DivergenceError) as exc:
            error = f"{type(exc).__name__} at T = {sim.time / ts:.3f}: {exc}"
            break
        x = np.asarray(sim.positions)[fl]
        T.append(t_nd)
        Z.append(analysis.front_position(sim) / a)
        Zmax.append(x[:, 0].max() / a)
        min_y = min(min_y, float(x[:, 1].min()))
        min_x = min(min_x, float(x[:, 0].min()))
    T, Z, Zmax = np.array(T), np.array(Z), np.array(Zmax)
    reached = [np.flatnonzero(np.isclose(T, t)) for t in mm_T]
    z_mm = np.array([Z[i[0]] if len(i) else np.nan for i in reached])
    zmax_mm = np.array([Zmax[i[0]] if len(i) else np.nan for i in reached])
    out = dict(T=T, Z=Z, Z_max=Zmax, Z_mm=z_mm, Z_max_mm=zmax_mm, min_y=min_y, min_x=min_x, dx=dx,
               masses0=masses0, masses1=np.array(sim.masses), steps=sim.steps, physics=physics, error=error,
               min_pair_dx=sim.diagnostics()["min_pair_distance_dx"])
    _dam_cache[key] = out
    return out


def dam_front_report(r: dict) -> str:
    """A table of the front against Martin & Moyce for assertion messages."""
    from dropsph import scenes

    rows = [f"dam break {r['physics']} at dx = a/{round(DAM_A / r['dx'])}, {r['steps']} steps:"]
    for (t, zmm), z, zm in zip(scenes.MARTIN_MOYCE, r["Z_mm"], r["Z_max_mm"]):
        rows.append(f"  T={t:.3f} Z_MM={zmm:.3f} Z(max x+dx/2)={z:.3f} ({z / zmm - 1:+.1%})"
                    f" Z(max x)={zm:.3f} ({zm / zmm - 1:+.1%})")
    if r["error"]:
        rows.append(f"  run aborted: {r['error']}")
    return "\n".join(rows)


@pytest.fixture
def dam_break():
    """``dam_break(resolution=20, **physics)``: cached dam-break run (see run_dam_break)."""
    return run_dam_break
