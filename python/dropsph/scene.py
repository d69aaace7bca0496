"""Scene and physics descriptions, validated at the door.

A :class:`Scene` holds the particles (fluid and wall), the kernel and a
:class:`Physics`, whose switches decide which passes the step contains. Both
reject bad input with :class:`dropsph.SceneError` naming the field, before any
step runs.
"""

from __future__ import annotations

import difflib
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from . import _options
from ._core import SceneError

#: Every option of :class:`Physics` with its default, from the core's option
#: table (src/options.rs, ``_core.physics_options()``). ``None`` for
#: ``gravity`` means standard gravity along -y (2D) or -z (3D); ``None`` for
#: ``artificial_viscosity`` means 0 for the Riemann formulation (its own
#: dissipation plays that role) and 0.1 for the classic one (as PySPH) (docs/theory.md §5.1).
PHYSICS_DEFAULTS: Dict[str, Any] = dict(_options.DEFAULTS)

STANDARD_GRAVITY: float = _options.OPTIONS["gravity"]["none_means"]["magnitude"]


class Physics:
    # the parameter list is built from the core's option table (src/options.rs),
    # so it names every option with its kind, unit and default; help(Physics)
    # shows it
    __doc__ = "The physics switches of a scene (SI units).\n\n" + _options.docstring_parameters()

    __slots__ = tuple(PHYSICS_DEFAULTS)

    def __init__(self, **options: Any) -> None:
        for name, value in PHYSICS_DEFAULTS.items():
            object.__setattr__(self, name, value)
        for name, value in options.items():
            self._set(name, value)

    def _set(self, name: str, value: Any) -> None:
        # the checks follow the option's kind in the core's table, so they
        # match what the core accepts; the messages name the option
        spec = _options.OPTIONS.get(name)
        if spec is None:
            close = difflib.get_close_matches(name, PHYSICS_DEFAULTS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise SceneError(f"{name}: unknown physics option{hint}; known: {', '.join(PHYSICS_DEFAULTS)}")
        kind = spec["kind"]
        if value is None and spec["optional"]:
            pass
        elif kind == "choice":
            if value not in spec["choices"]:
                raise SceneError(f"{name}: must be one of {spec['choices']}, got {value!r}")
        elif kind == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise TypeError(f"{name}: must be a bool, got {type(value).__name__}")
            value = bool(value)
        elif kind == "steps":
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f"{name}: must be an int number of steps, got {type(value).__name__}")
            if value < 0:
                raise SceneError(f"{name}: must be >= 0, got {value}")
            value = int(value)
        elif kind == "vector":
            unit = spec["unit"]
            try:
                g = np.asarray(value, dtype=float)
            except (TypeError, ValueError):
                raise TypeError(f"{name}: must be a sequence of 2 or 3 numbers in {unit}, got {value!r}") from None
            if g.ndim != 1 or g.size not in (2, 3) or not np.all(np.isfinite(g)):
                raise SceneError(f"{name}: must be 2 or 3 finite components in {unit}, got {value!r}")
            value = tuple(float(x) for x in g)
        else:  # float, signed_float
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise TypeError(f"{name}: must be a number, got {type(value).__name__}")
            value = float(value)
            if not np.isfinite(value):
                raise SceneError(f"{name}: must be finite, got {value}")
            if kind == "float" and value < 0:
                raise SceneError(f"{name}: must be >= 0, got {value}")
        object.__setattr__(self, name, value)

    def __setattr__(self, name: str, value: Any) -> None:
        self._set(name, value)

    @classmethod
    def preset(cls, name: str, **options: Any) -> "Physics":
        """Named physics sets (docs/theory.md §10.2, 13), with optional overrides.

        * ``"default"``: Riemann SPH with the low-dissipation limiter, Morris
          viscosity of water, XSPH 0.3, Shepard every 20 steps, guarded
          gradient correction, Monaghan artificial pressure 0.2 (against
          pairing of surface particles; not in the paper) and, when CSF
          surface tension is on (``surface_tension`` > 0 with the default
          ``surface_tension_model="csf"``), particle shifting A = 2 (Lind et
          al. 2012; not in the paper). The artificial pressure scales with
          the magnitude of p and vanishes where p ~ 0, and the CSF has no
          short-range pair repulsion (the IIF has): without shifting the thin
          lamella of a CSF drop impact pairs its particles below 0.1 dx (We
          483, cubic spline, D/dx = 30 and 40), which the clumping guard
          stops (docs/validation.md §8.1). Without surface tension the
          preset has no shifting, though the same lamella pairs then too:
          pass ``shifting=2`` for a free-surface flow (as the dam break's
          builder asks).
        * ``"paper"``: the paper-faithful variant: full acoustic Riemann
          solver (phi = 1) with Monaghan alpha = 0.02 (an assumption: the
          paper gives no alpha) and the paper's IIF surface tension
          (``surface_tension_model="iif_paper"``), otherwise as ``"default"``
          but without shifting (the paper has none; the IIF's pair force
          keeps its impact lamella apart).
        * ``"classic"``: classical WCSPH with Monaghan alpha = 0.1 (as PySPH),
          Monaghan's artificial pressure 0.2 (Monaghan 2000) and particle
          shifting A = 2, no other corrections. Classical WCSPH has no density
          diffusion, so a wall impact rings at the water-hammer pressure
          (+-200 kPa on the We 483 impact at c0 = 75 m/s) and, without the
          artificial pressure, pairs particles in the tension (tensile
          instability) within t* = 0.41; the artificial pressure alone still
          clumps there with the cubic spline at D/dx = 30, and shifting holds
          the pairs at p ~ 0 (docs/validation.md §8.1).

        The shifting moves particles by at most 0.05 dx per step in
        proportion to their speed, so it does not act on a fluid at rest;
        ``shifting=0`` switches it off. The choice is made here, from the
        options given: ``Physics.preset("default").replace(surface_tension=s)``
        has no shifting.

        Parameters
        ----------
        name : {"default", "paper", "classic"}
            The preset.
        **options
            Options of :class:`Physics` that replace the preset's values.

        Returns
        -------
        Physics

        Raises
        ------
        SceneError
            Unknown preset or option.
        """
        presets: Dict[str, Dict[str, Any]] = {
            "default": dict(formulation="riemann", riemann_limiter=True, viscosity=1e-3, xsph=0.3,
                            shepard_every=20, gradient_correction=True, tensile_correction=0.2),
            "paper": dict(formulation="riemann", riemann_limiter=False, artificial_viscosity=0.02, viscosity=1e-3,
                          xsph=0.3, shepard_every=20, gradient_correction=True, tensile_correction=0.2,
                          surface_tension_model="iif_paper"),
            "classic": dict(formulation="classic", artificial_viscosity=0.1, tensile_correction=0.2, shifting=2.0),
        }
        if name not in presets:
            raise SceneError(f"preset: unknown preset {name!r}; known: {', '.join(presets)}")
        chosen = {**presets[name], **options}
        if (name == "default" and "shifting" not in options and chosen.get("surface_tension")
                and chosen.get("surface_tension_model", PHYSICS_DEFAULTS["surface_tension_model"]) == "csf"):
            chosen["shifting"] = 2.0
        return cls(**chosen)

    def replace(self, **options: Any) -> "Physics":
        """A copy with some options changed.

        Parameters
        ----------
        **options
            Options of :class:`Physics` (validated as in the constructor).

        Returns
        -------
        Physics
            The copy; ``self`` is unchanged.
        """
        new = Physics(**self.to_dict())
        for k, v in options.items():
            new._set(k, v)
        return new

    def to_dict(self) -> Dict[str, Any]:
        """All options as a plain dict ``{name: value}`` (JSON-ready; the
        inverse of ``Physics(**d)``).
        """
        return {k: getattr(self, k) for k in PHYSICS_DEFAULTS}

    def resolved(self, dim: int) -> Dict[str, Any]:
        """The options as the core receives them (defaults filled in).

        Parameters
        ----------
        dim : int
            2 or 3: standard gravity (9.81 m/s^2 along -y or -z) is filled in
            when ``gravity`` is None, and the artificial viscosity from the
            formulation.

        Returns
        -------
        dict
        """
        d = self.to_dict()
        # the None defaults that stand for a value the core needs given
        # (the option table's none_means)
        for name, spec in _options.OPTIONS.items():
            rule = spec["none_means"]
            if d[name] is None and rule["rule"] == "standard_gravity":
                g = rule["magnitude"]
                d[name] = (0.0, -g) if dim == 2 else (0.0, 0.0, -g)
            elif d[name] is None and rule["rule"] == "by_choice":
                d[name] = rule["values"][d[rule["option"]]]
            if spec["kind"] == "vector" and d[name] is not None:
                if len(d[name]) != dim:
                    raise SceneError(f"{name}: needs {dim} components for a {dim}D scene, got {d[name]}")
                d[name] = list(d[name])
        return d

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Physics) and self.to_dict() == other.to_dict()

    def __repr__(self) -> str:
        changed = {k: v for k, v in self.to_dict().items() if v != PHYSICS_DEFAULTS[k]}
        return "Physics(" + ", ".join(f"{k}={v!r}" for k, v in changed.items()) + ")"


def _array(name: str, value: Any, dim: Optional[int], allow_empty: bool = False) -> np.ndarray:
    """Float64 C-contiguous copy, with shape (N, dim) or (N,) checked."""
    try:
        a = np.asarray(value)
    except Exception as exc:  # pragma: no cover - exotic objects
        raise SceneError(f"{name}: cannot be read as an array ({exc})") from exc
    if a.dtype.kind not in "fiu":
        raise SceneError(f"{name}: must be a real numeric array, got dtype {a.dtype}")
    a = np.ascontiguousarray(a, dtype=np.float64)
    if dim is None:
        if a.ndim != 1:
            raise SceneError(f"{name}: must have shape (N,), got {a.shape}")
    else:
        if a.size == 0 and allow_empty:
            return np.zeros((0, dim))
        if a.ndim != 2 or a.shape[1] != dim:
            raise SceneError(f"{name}: must have shape (N, {dim}), got {a.shape}")
    bad = np.flatnonzero(~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1)) if a.size else []
    if len(bad):
        raise SceneError(f"{name}: row {int(bad[0])} is not finite: {a[int(bad[0])]}")
    return a


class Scene:
    """A complete scene: particles, kernel and physics.

    Parameters
    ----------
    dim : int
        2 (planar, per unit depth) or 3.
    dx : float
        Initial particle spacing in m.
    fluid_positions : array (N, dim)
        Fluid particle positions in m.
    fluid_velocities : array (N, dim), optional
        Initial velocities in m/s (default zero).
    fluid_densities : array (N,), optional
        Initial densities in kg/m^3 (default the rest density).
    fluid_masses : array (N,), optional
        Masses in kg (kg/m in 2D); default rest_density * dx^dim.
    wall_positions : array (M, dim), optional
        Fixed wall (dummy) particles, on the dx lattice, at least
        ceil(2h/dx) layers thick.
    smoothing_ratio : float
        h/dx (default 1.3).
    kernel : {"cubic", "wendland"}
        Smoothing kernel.
    rest_density : float
        rho0 in kg/m^3.
    physics : Physics
        The switches.
    domain : (lo, hi), optional
        Bounding box; particles outside it are rejected. Required for
        periodic axes.
    periodic : sequence of bool, optional
        Periodic axes (x and y may be periodic).
    name : str
        A label for reports.
    meta : dict
        Scene-builder information (reference values, geometry) for analysis.
    """

    def __init__(
        self,
        dim: int,
        dx: float,
        fluid_positions: Any,
        fluid_velocities: Any = None,
        fluid_densities: Any = None,
        fluid_masses: Any = None,
        wall_positions: Any = None,
        smoothing_ratio: float = 1.3,
        kernel: str = "cubic",
        rest_density: float = 1000.0,
        physics: Optional[Physics] = None,
        domain: Optional[Tuple[Sequence[float], Sequence[float]]] = None,
        periodic: Optional[Sequence[bool]] = None,
        name: str = "scene",
        meta: Optional[Dict[str, Any]] = None,
    ) -> None:
        if isinstance(dim, bool) or dim not in (2, 3):
            raise SceneError(f"dim: must be 2 or 3, got {dim!r}")
        for fname, v in (("dx", dx), ("smoothing_ratio", smoothing_ratio), ("rest_density", rest_density)):
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
                raise TypeError(f"{fname}: must be a number, got {type(v).__name__}")
            if not np.isfinite(v) or v <= 0:
                raise SceneError(f"{fname}: must be positive and finite, got {v}")
        if kernel not in ("cubic", "wendland"):
            raise SceneError(f"kernel: unknown kernel {kernel!r}; use 'cubic' or 'wendland'")
        if physics is None:
            physics = Physics()
        if not isinstance(physics, Physics):
            raise TypeError(f"physics: must be a dropsph.Physics, got {type(physics).__name__}")
        self.dim = int(dim)
        self.dx = float(dx)
        self.smoothing_ratio = float(smoothing_ratio)
        self.kernel = kernel
        self.rest_density = float(rest_density)
        self.physics = physics
        self.name = name
        self.meta: Dict[str, Any] = dict(meta or {})
        self.fluid_positions = _array("fluid_positions", fluid_positions, dim)
        n = len(self.fluid_positions)
        if n == 0:
            raise SceneError("fluid_positions: the scene has no fluid particles")
        self.fluid_velocities = (
            np.zeros((n, dim)) if fluid_velocities is None else _array("fluid_velocities", fluid_velocities, dim)
        )
        self.fluid_densities = (
            np.full(n, self.rest_density) if fluid_densities is None else _array("fluid_densities", fluid_densities, None)
        )
        self.fluid_masses = (
            np.full(n, self.rest_density * self.dx**dim)
            if fluid_masses is None
            else _array("fluid_masses", fluid_masses, None)
        )
        for fname, arr in (
            ("fluid_velocities", self.fluid_velocities),
            ("fluid_densities", self.fluid_densities),
            ("fluid_masses", self.fluid_masses),
        ):
            if len(arr) != n:
                raise SceneError(f"{fname}: has {len(arr)} rows but there are {n} fluid particles")
        for fname, arr in (("fluid_densities", self.fluid_densities), ("fluid_masses", self.fluid_masses)):
            bad = np.flatnonzero(arr <= 0)
            if len(bad):
                raise SceneError(f"{fname}: particle {int(bad[0])} has non-positive value {arr[bad[0]]}")
        self.wall_positions = (
            np.zeros((0, dim)) if wall_positions is None else _array("wall_positions", wall_positions, dim, allow_empty=True)
        )
        self.domain = None
        if domain is not None:
            lo, hi = domain
            lo = _array("domain", np.atleast_1d(lo), None)
            hi = _array("domain", np.atleast_1d(hi), None)
            if lo.size != dim or hi.size != dim:
                raise SceneError(f"domain: lo and hi need {dim} components")
            self.domain = (lo, hi)
        self.periodic = [False] * dim if periodic is None else [bool(p) for p in periodic]
        if len(self.periodic) != dim:
            raise SceneError(f"periodic: needs {dim} flags, got {len(self.periodic)}")
        if dim == 3 and self.periodic[2]:
            raise SceneError("periodic: only the x and y axes may be periodic")

    @property
    def smoothing_length(self) -> float:
        """h in m."""
        return self.smoothing_ratio * self.dx

    @property
    def n_fluid(self) -> int:
        """Number of fluid particles."""
        return len(self.fluid_positions)

    @property
    def n_wall(self) -> int:
        """Number of wall (dummy) particles."""
        return len(self.wall_positions)

    def engine_arguments(self) -> Dict[str, Any]:
        """Keyword arguments of :class:`dropsph._core.Engine`."""
        return dict(
            dim=self.dim,
            dx=self.dx,
            smoothing_ratio=self.smoothing_ratio,
            kernel=self.kernel,
            rest_density=self.rest_density,
            fluid_positions=self.fluid_positions,
            fluid_velocities=self.fluid_velocities,
            fluid_densities=self.fluid_densities,
            fluid_masses=self.fluid_masses,
            wall_positions=self.wall_positions,
            physics=self.physics.resolved(self.dim),
            domain=None if self.domain is None else (list(self.domain[0]), list(self.domain[1])),
            periodic=self.periodic,
        )

    def __repr__(self) -> str:
        return (
            f"Scene({self.name!r}, dim={self.dim}, dx={self.dx:g}, fluid={self.n_fluid}, "
            f"wall={self.n_wall}, kernel={self.kernel!r}, {self.physics!r})"
        )
