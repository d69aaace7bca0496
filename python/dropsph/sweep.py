"""Parameter sweeps: a grid of cases, run locally or on a Dask cluster.

Drop-impact studies are families of cases (We, Oh, contact angle,
resolution). :func:`sweep` runs each case of the grid as an independent
task, so the same call runs on a laptop (a local process pool) or on a
cluster (a ``dask.distributed.Client``), collecting rows as cases finish.
"""

from __future__ import annotations

import itertools
import time
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from functools import partial
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import numpy as np


def default_summary(sim: Any) -> Dict[str, Any]:
    """The default per-case summary of :func:`sweep`.

    Parameters
    ----------
    sim : Simulation
        The finished case.

    Returns
    -------
    dict
        ``steps``, ``particles``, ``time_s`` (simulated time in s), for a
        drop impact ``spread_factor`` (D* at the end of the run; its maximum
        over the run needs a time series, e.g.
        :func:`dropsph.impact.run_impact`), and ``peak_<probe>`` (largest
        finite value of each probe).
    """
    from . import analysis

    out: Dict[str, Any] = dict(steps=sim.steps, particles=sim.n_particles, time_s=sim.time)
    if "diameter" in sim.scene.meta:
        out["spread_factor"] = analysis.spread_factor(sim)
    for name, (t, v) in sim.probes().items():
        finite = v[np.isfinite(v)]
        out[f"peak_{name}"] = float(finite.max()) if finite.size else float("nan")
    return out


def _run_case(scene_factory: Callable[..., Any], case: Dict[str, Any], t_end: Any,
              summarize: Optional[Callable[[Any], Dict[str, Any]]]) -> Dict[str, Any]:
    """One case; never raises: a failure is returned in the ``error`` column."""
    import warnings

    from .simulation import Simulation

    row: Dict[str, Any] = dict(case)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sim = Simulation(scene_factory(**case))
            t = t_end(sim) if callable(t_end) else t_end
            sim.run(t)
        row.update((summarize or default_summary)(sim))
        row["error"] = ""
    except Exception as exc:  # recorded, so the other cases survive
        row["error"] = f"{type(exc).__name__}: {exc}"
        row["traceback"] = traceback.format_exc(limit=3)
    row["run_time_s"] = time.perf_counter() - t0
    return row


def sweep(
    scene_factory: Callable[..., Any],
    parameters: Mapping[str, Sequence[Any]],
    t_end: Any,
    client: Any = None,
    summarize: Optional[Callable[[Any], Dict[str, Any]]] = None,
    max_workers: Optional[int] = None,
    progress: bool = True,
):
    """Run ``Simulation(scene_factory(**case))`` to ``t_end`` for every case
    of the grid ``product(parameters)`` and return a pandas DataFrame with
    one row per case: its parameters, its summary (``summarize(sim)``, or
    :func:`default_summary`), ``run_time_s`` and ``error`` (empty when it
    ran).

    Parameters
    ----------
    scene_factory : callable
        Builds a :class:`dropsph.Scene` from keyword arguments; must be
        importable by the workers (a module-level function).
    parameters : mapping of str to sequence
        Keyword names and their values; the grid is their product.
    t_end : float or callable
        End time in s, or ``t_end(sim)`` returning it (e.g. from the scene's
        meta data).
    client : dask.distributed.Client, optional
        Submit each case as a Dask task; None runs in a local process pool.
    summarize : callable, optional
        ``summarize(sim) -> dict`` replacing the default summary.
    """
    import pandas as pd

    names = list(parameters)
    for k, v in parameters.items():
        if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
            raise TypeError(f"parameters[{k!r}]: must be a sequence of values")
    cases: List[Dict[str, Any]] = [dict(zip(names, combo)) for combo in itertools.product(*parameters.values())]
    rows = map_cases(partial(_run_case, scene_factory, t_end=t_end, summarize=summarize), cases, client=client,
                     max_workers=max_workers, progress=progress)
    order = {tuple(c[k] for k in names): i for i, c in enumerate(cases)}
    rows.sort(key=lambda r: order.get(tuple(r.get(k) for k in names), 0))
    return pd.DataFrame(rows)


def map_cases(func: Callable[[Dict[str, Any]], Dict[str, Any]], cases: Sequence[Dict[str, Any]], client: Any = None,
              max_workers: Optional[int] = None, progress: bool = True, label: str = "sweep") -> List[Dict[str, Any]]:
    """Run ``func(case)`` for every case, as Dask tasks or in a local
    process pool, and return the rows in completion order. A worker that
    dies leaves the case's row with its ``error``.

    Parameters
    ----------
    func : callable
        ``func(case) -> dict``; must be importable by the workers (a
        module-level function or a partial of one) and should not raise.
    cases : sequence of dict
        The cases.
    client : dask.distributed.Client, optional
        Submit each case as a Dask task; None runs in a local process pool.
    max_workers : int, optional
        Processes of the local pool.
    progress : bool
        Show a progress bar over the cases, labelled ``label``.
    """
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(cases), desc=label, unit="case")
    rows: List[Dict[str, Any]] = []
    try:
        if client is not None:
            from dask.distributed import as_completed as dask_completed

            futures = [client.submit(func, c, pure=False) for c in cases]
            for fut in dask_completed(futures):
                try:
                    rows.append(fut.result())
                except Exception as exc:  # the worker itself died
                    rows.append(dict(cases[futures.index(fut)], error=f"{type(exc).__name__}: {exc}"))
                if bar is not None:
                    bar.update(1)
        else:
            # spawn, not fork: the parent holds the core's worker threads, and
            # a forked child inheriting their locks can deadlock
            import multiprocessing as mp

            with ProcessPoolExecutor(max_workers=max_workers, mp_context=mp.get_context("spawn")) as ex:
                futs = {ex.submit(func, c): c for c in cases}
                for fut in as_completed(futs):
                    try:
                        rows.append(fut.result())
                    except Exception as exc:
                        rows.append(dict(futs[fut], error=f"{type(exc).__name__}: {exc}"))
                    if bar is not None:
                        bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return rows
