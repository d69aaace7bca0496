"""The main job's outputs from its :class:`dropsph.impact_result.ImpactResult` runs:
the figures, the time series ``results.csv``, the summary ``results.json``
and a plain-text table. The CLI and :func:`dropsph.impact.run_impact` both
write through here.
"""

from __future__ import annotations

import csv
import json
import math
import os
from typing import Any, Dict, List, Optional, Sequence

#: Columns of ``results.csv``.
CSV_COLUMNS = ("we", "t_s", "t_ms", "t_star", "p1_pa", "p2_pa", "p3_pa", "p1L_pa",
               "p1_minus_pref_pa", "p2_minus_pref_pa", "p3_minus_pref_pa", "p1L_minus_pref_pa", "spread_factor")


def _finite(x: Any) -> Any:
    """JSON-safe: NaN and inf become None, numpy scalars Python numbers."""
    if isinstance(x, dict):
        return {str(k): _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if hasattr(x, "item") and not isinstance(x, (str, bytes)):
        try:
            x = x.item()
        except (ValueError, AttributeError):
            pass
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def write_csv(results: Sequence[Any], path: str) -> None:
    """Time series of every run (one row per monitor sample, about every
    ``probe_dt``): pressures P1, P2, P3, P1L in Pa, with and without p_ref,
    and the spread factor at the same instant. Empty cells are NaN
    (no fluid support at the monitor).

    Parameters
    ----------
    results : sequence of ImpactResult
        The runs.
    path : str
        Output CSV file.
    """
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_COLUMNS)
        for r in results:
            t = r.probe_time
            tms = r.t_ms
            tst = r.probe_t_star
            P = r.pressures
            for i in range(len(t)):
                row: List[Any] = [f"{r.we:g}", f"{t[i]:.9e}", f"{tms[i]:.6f}", f"{tst[i]:.6f}"]
                vals = [P[k][i] for k in ("p1", "p2", "p3", "p1L")]
                row += ["" if not math.isfinite(v) else f"{v:.6g}" for v in vals]
                row += ["" if not math.isfinite(v) else f"{v - r.p_ref:.6g}" for v in vals]
                row.append(f"{r.probe_spread[i]:.6g}")
                w.writerow(row)


def write_json(results: Sequence[Any], path: str, failures: Optional[Dict[str, str]] = None) -> Dict[str, Any]:
    """Write the main job's summary ``results.json``.

    Parameters
    ----------
    results : sequence of ImpactResult
        The runs; each becomes ``cases[<We>]`` (:meth:`ImpactResult.summary`).
    path : str
        Output file.
    failures : dict, optional
        ``{We: error message}`` of runs that failed or stopped.

    Returns
    -------
    dict
        The document written (NaN as null).
    """
    from . import __version__

    doc = dict(
        dropsph_version=__version__,
        description="Drop impact on a wall (docs/theory.md section 10); pressures in Pa, times in ms from contact, "
                    "beta_max = max D*; beta_max_3d_correlations are 3D laws for reference only",
        cases={f"{r.we:g}": r.summary() for r in results},
        failures=failures or {},
    )
    doc = _finite(doc)
    with open(path, "w") as f:
        json.dump(doc, f, indent=2)
    return doc


def write_outputs(results: Sequence[Any], out: str, failures: Optional[Dict[str, str]] = None) -> List[str]:
    """Write the main job's files into ``out``.

    ``spread_factor.png``, ``pressure_probes.png``, ``snapshots.png``,
    ``results.csv`` and ``results.json``.

    Parameters
    ----------
    results : sequence of ImpactResult
        The runs.
    out : str
        Output folder (created).
    failures : dict, optional
        ``{We: error message}``, recorded in ``results.json``.

    Returns
    -------
    list of str
        The paths written.
    """
    from . import plotting

    os.makedirs(out, exist_ok=True)
    paths = [os.path.join(out, n) for n in ("spread_factor.png", "pressure_probes.png", "snapshots.png",
                                             "results.csv", "results.json")]
    plotting.plot_spread_factor(results, paths[0])
    plotting.plot_pressure_probes(results, paths[1])
    plotting.plot_snapshots(results, paths[2])
    write_csv(results, paths[3])
    write_json(results, paths[4], failures)
    return paths


def summary_table(results: Sequence[Any]) -> str:
    """A short plain-text table of the runs (We, size, cost, beta_max,
    Rioboo deviation, peak pressures in kPa).

    Parameters
    ----------
    results : sequence of ImpactResult
        The runs.

    Returns
    -------
    str
    """
    head = ("We", "dim", "D/dx", "particles", "t* reached", "steps", "wall s", "beta_max", "Rioboo dev",
            "P1 kPa", "P2 kPa", "P3 kPa", "rho c0 U kPa")
    rows = [head]
    for r in results:
        s = r.summary()
        dev = s["rioboo_deviation"]["max_abs"]
        pk = s["peak_pressure_pa"]

        def kpa(v: Optional[float]) -> str:
            return "nan" if v is None or not math.isfinite(v) else f"{v / 1e3:.1f}"

        reached = f"{s['t_star_reached']:.2f}" + ("" if r.error is None else " (stopped)")
        rows.append((f"{r.we:g}", str(r.dim), str(r.resolution), str(r.n_particles), reached, str(r.steps),
                     f"{r.run_time:.1f}", f"{s['beta_max']:.2f}",
                     "nan" if not math.isfinite(dev) else f"{100 * dev:.1f}%",
                     kpa(pk["p1"]), kpa(pk["p2"]), kpa(pk["p3"]), kpa(s["acoustic_pressure_rho_c0_u_pa"])))
    widths = [max(len(row[i]) for row in rows) for i in range(len(head))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(row, widths)) for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
