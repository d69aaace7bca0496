"""Recording while the core steps: the recorders of a
:class:`dropsph.Simulation` (clocks the core keeps, with the measures it
samples on them, ``src/observe/``) and the point probes built on them."""

from __future__ import annotations

import math
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from . import _core


class Recording:
    """The recording methods of :class:`dropsph.Simulation`, which mixes
    them in; ``_engine``, ``_recorders``, ``time``, ``dt`` and ``dim`` are
    the simulation's."""

    _engine: Any
    _recorders: Dict[str, Dict[str, Any]]
    time: float
    dt: float
    dim: int

    def add_recorder(self, name: str, interval: float, start: Optional[float] = None,
                     until: Optional[float] = None) -> None:
        """Add a clock on which the core samples measures while it steps.

        A sample is taken at the first completed step on or after each tick
        ``start + k interval`` (k = 0, 1, ...); the step sizes are not
        changed to land on the ticks, and a run never returns to Python to
        take a sample. A step that fails leaves no sample.

        Parameters
        ----------
        name : str
            Recorder label (``"probes"`` is the one :meth:`add_probe` uses).
        interval : float
            Time between ticks in s.
        start : float, optional
            First tick in s (default: now, so that the measures added
            before the next step are sampled at its start).
        until : float, optional
            Last tick in s (default: none).
        """
        start = self.time if start is None else float(start)
        self._engine.add_recorder(str(name), start, float(interval), None if until is None else float(until))
        self._recorders[str(name)] = dict(start=start, interval=float(interval),
                                          until=None if until is None else float(until), measures=[])

    def observe(self, recorder: str, name: str, measure: str, **options: Any) -> None:
        """Add a measure to a recorder (:meth:`add_recorder`).

        Parameters
        ----------
        recorder, name : str
            The recorder, and the label of the new series.
        measure : {"point", "particle", "spread", "lowest", "finite"}
            ``"point"``: Shepard interpolation at ``point`` (options
            ``quantity``, ``particles``, ``min_support`` as in
            :meth:`add_probe`). ``"particle"``: the ``quantity`` of the
            particle with ``id`` (a Lagrangian monitor). ``"spread"``: the
            spread factor D* of :func:`dropsph.analysis.spread_factor`
            (options ``dx``, ``diameter``, ``wall_surface``, ``band``,
            ``max_gap``, ``centre``). ``"lowest"``: the lowest fluid
            height above ``wall_surface`` in units of ``dx``.
            ``"finite"``: 1 while every fluid position is finite, else 0.
        **options
            The measure's options (lengths in m).
        """
        if "point" in options:
            options["point"] = [float(c) for c in np.asarray(options["point"], dtype=float).ravel()]
        self._engine.observe(str(recorder), str(name), str(measure), **options)
        self._recorders[str(recorder)]["measures"].append(dict(name=str(name), measure=str(measure), options=options))

    def recorded(self, recorder: str) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
        """``{name: (times in s, values)}`` of one recorder's series so far.

        Parameters
        ----------
        recorder : str
            The recorder's name.
        """
        _, series = self._engine.recorded(str(recorder))
        return {k: (t, v) for k, t, v in series}

    def add_probe(
        self,
        name: str,
        point: Sequence[float],
        quantity: str = "pressure",
        particles: str = "fluid",
        interval: Optional[float] = None,
        min_support: float = 0.25,
    ) -> None:
        """Record a Shepard-interpolated quantity at a fixed point during runs.

        The probes share the recorder ``"probes"``: its clock starts when
        the first probe is added, which is sampled at once; a later probe
        joins at the next tick.

        Parameters
        ----------
        name : str
            Probe label.
        point : sequence of float
            Position in m.
        quantity : {"pressure", "density"}
            What to sample.
        particles : {"fluid", "wall", "all"}
            Which particles enter the interpolation (docs/theory.md §10.3).
        interval : float, optional
            Sampling interval in s (shared by all probes; default 20 dt).
            A later probe may repeat it but not change it.
        min_support : float
            Report NaN when the fluid Shepard sum is below this.
        """
        if quantity not in ("pressure", "density"):
            raise _core.SceneError(f"quantity: must be 'pressure' or 'density', got {quantity!r}")
        if particles not in ("fluid", "wall", "all"):
            raise _core.SceneError(f"particles: must be 'fluid', 'wall' or 'all', got {particles!r}")
        p = np.asarray(point, dtype=float)
        if p.shape != (self.dim,) or not np.all(np.isfinite(p)):
            raise _core.SceneError(f"point: must be {self.dim} finite coordinates, got {point!r}")
        if interval is not None and not (interval > 0 and math.isfinite(interval)):
            raise _core.SceneError(f"interval: must be a positive time in s, got {interval}")
        clock = self._recorders.get("probes")
        if clock is None:
            self.add_recorder("probes", 20 * self.dt if interval is None else float(interval))
        elif interval is not None and float(interval) != clock["interval"]:
            raise _core.SceneError(f"interval: the probes share one clock of {clock['interval']:g} s; "
                                   f"got {interval:g} s for probe {name!r}")
        self.observe("probes", name, "point", point=p, quantity=quantity, particles=particles,
                     min_support=float(min_support))
        if clock is None:
            self._engine.sample_due()

    def probes(self) -> Dict[str, Tuple[np.ndarray, np.ndarray]]:
        """``{name: (times in s, values)}`` recorded so far."""
        return self.recorded("probes") if "probes" in self._recorders else {}
