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

from ._core import SceneError

STANDARD_GRAVITY = 9.81

#: Every option of :class:`Physics` with its default. ``None`` for
#: ``gravity`` means standard gravity along -y (2D) or -z (3D); ``None`` for
#: ``artificial_viscosity`` means 0 for the Riemann formulation (its own
#: dissipation plays that role) and 0.1 for the classic one (as PySPH) (docs/theory.md §5.1).
PHYSICS_DEFAULTS: Dict[str, Any] = {
    "formulation": "riemann",
    "riemann_limiter": True,
    "limiter_eta": 3.0,
    "artificial_viscosity": None,
    "artificial_viscosity_beta": 0.0,
    "viscosity": None,
    "wall_slip": "no-slip",
    "shepard_every": 0,
    "gradient_correction": False,
    "energy": False,
    "xsph": 0.0,
    "gravity": None,
    "sound_speed": None,
    "cfl": 0.25,
    "surface_tension": None,
    "surface_tension_model": "csf",
    "contact_angle": 90.0,
    "reference_speed": None,
    "wall_pressure_floor": None,
    "background_pressure": 0.0,
    "integrator": "midpoint",
    "hydrostatic_balance": True,
    "xsph_energy_consistent": False,
    "far_field_radius": None,
    "tensile_correction": 0.0,
    "shifting": 0.0,
    "damping": 0.0,
}

_CHOICES = {
    "formulation": ("riemann", "classic"),
    "wall_slip": ("no-slip", "free-slip"),
    "integrator": ("midpoint", "kdk", "pec"),
    "surface_tension_model": ("csf", "iif_paper"),
}
_BOOLS = ("riemann_limiter", "gradient_correction", "energy", "hydrostatic_balance", "xsph_energy_consistent")
_OPTIONAL_FLOATS = ("viscosity", "sound_speed", "surface_tension", "reference_speed", "artificial_viscosity",
                    "wall_pressure_floor", "far_field_radius")
#: Pressures, which may be negative.
_SIGNED = ("background_pressure", "wall_pressure_floor")
_FLOATS = ("damping", "shifting", "tensile_correction", "limiter_eta", "artificial_viscosity_beta", "xsph", "cfl", "contact_angle", "background_pressure")


class Physics:
    """The physics switches of a scene (SI units).

    Parameters
    ----------
    formulation : {"riemann", "classic"}
        Riemann-solver SPH (paper eqs. 3-4) or classical WCSPH.
    riemann_limiter : bool
        Low-dissipation limiter of Zhang, Hu & Adams 2017 (True) or the
        paper's full acoustic solver (False).
    limiter_eta : float
        Limiter coefficient eta (default 3).
    artificial_viscosity : float or None
        Monaghan alpha; None = 0 (Riemann) or 0.1 (classic).
    artificial_viscosity_beta : float
        Monaghan beta.
    viscosity : float or None
        Dynamic viscosity mu in Pa s (Morris laminar term); None = off.
    wall_slip : {"no-slip", "free-slip"}
        Viscous wall condition.
    shepard_every : int
        Shepard density re-initialisation every N steps; 0 = off.
    gradient_correction : bool
        Kernel-gradient correction (paper eqs. 13-14).
    energy : bool
        Integrate the internal energy equation (diagnostic only).
    xsph : float
        XSPH epsilon; 0 = off.
    gravity : sequence of float or None
        Gravity vector in m/s^2; None = standard gravity along -y (2D) or
        -z (3D); a zero vector switches the gravity pass off.
    sound_speed : float or None
        Artificial sound speed c0 in m/s; None = chosen from the scene.
    cfl : float
        Courant number of the acoustic time-step limit.
    surface_tension : float or None
        Physical surface tension sigma in N/m; None = off (no surface pass,
        no surface fields).
    surface_tension_model : {"csf", "iif_paper"}
        How sigma acts. ``"csf"`` (default): continuum surface force for a
        free surface (colour-gradient normal, reproducing-divergence
        curvature, force -sigma kappa n, contact angle imposed on the normal
        at the wall); it obeys Laplace's law and oscillates at Rayleigh's
        period. ``"iif_paper"``: the paper's pairwise force (eq. 16) at
        range 2h with its mean-field strength, kept to reproduce the paper;
        its drops behave as a crystal (negative Laplace slope, no
        oscillation; docs/calibration.md).
    contact_angle : float
        Equilibrium contact angle in degrees.
    reference_speed : float or None
        Expected peak flow speed in m/s, used by the automatic sound speed.
    background_pressure : float
        Pressure in Pa added to the EOS (Taylor-Green only).
    wall_pressure_floor : float or None
        Lower bound in Pa of the extrapolated wall pressure (docs/theory.md §8).
        None: the rest-state pressure p(rho0) without surface tension, so a
        wall never pulls on the fluid (unbounded, the wall beside a free
        surface sucks the fluid in); no bound with surface tension, whose
        rest state is under tension. ``scenes.drop_impact`` sets the relaxed
        drop's interior pressure.
    integrator : {"midpoint", "kdk", "pec"}
        Time integrator: explicit midpoint predictor-corrector (two rate
        evaluations per step, docs/theory.md §9), kick-drift-kick velocity
        Verlet (one evaluation per step; unstable with the classic
        formulation at cfl 0.25, measured) or PySPH-style
        predict-evaluate-correct (the midpoint scheme whose predictor reuses
        the previous mid-point rates: one evaluation per step).
    tensile_correction : float
        Monaghan 2000 artificial-pressure coefficient against clumping at
        negative pressure (0 = off, 0.2 typical).
    shifting : float
        Particle-shifting coefficient A (Lind 2012 / Skillen 2013; 0 = off,
        2 typical): keeps the particle distribution uniform; not in the paper.
    damping : float
        Fraction of every fluid velocity removed after each step, in [0, 1)
        (0 = off; 0.02 relaxes a drop before impact, docs/theory.md §10.2).
    hydrostatic_balance : bool
        Keep the Riemann density diffusion from acting on the hydrostatic
        pressure gradient (well-balanced; default True, only with gravity).
    xsph_energy_consistent : bool
        With XSPH and surface tension both on, also smooth the IIF and
        gravity forces with the transpose of the XSPH map (an extra pass,
        ``xsph_force``), so XSPH no longer creates energy from the IIF pair
        potential. Default False: it holds the energy of most fast impacts
        to 0.2%, but a spinning detached droplet still gains energy and the
        smoothed force weakens the IIF core's pair repulsion (measurements
        in docs/validation.md, section 5). Not in the paper.
    far_field_radius : float or None
        Fluid particles farther than this from the origin (m) are held at
        rest and counted in ``diagnostics()["far_field_frozen"]``
        (docs/theory.md §10.2: 20 D for the drop impact, whose builder sets it);
        None = off.
    """

    __slots__ = tuple(PHYSICS_DEFAULTS)

    def __init__(self, **options: Any) -> None:
        for name, value in PHYSICS_DEFAULTS.items():
            object.__setattr__(self, name, value)
        for name, value in options.items():
            self._set(name, value)

    def _set(self, name: str, value: Any) -> None:
        if name not in PHYSICS_DEFAULTS:
            close = difflib.get_close_matches(name, PHYSICS_DEFAULTS, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise SceneError(f"{name}: unknown physics option{hint}; known: {', '.join(PHYSICS_DEFAULTS)}")
        if name in _CHOICES:
            if value not in _CHOICES[name]:
                raise SceneError(f"{name}: must be one of {_CHOICES[name]}, got {value!r}")
        elif name in _BOOLS:
            if not isinstance(value, (bool, np.bool_)):
                raise TypeError(f"{name}: must be a bool, got {type(value).__name__}")
            value = bool(value)
        elif name == "shepard_every":
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f"shepard_every: must be an int number of steps, got {type(value).__name__}")
            if value < 0:
                raise SceneError(f"shepard_every: must be >= 0, got {value}")
            value = int(value)
        elif name == "gravity":
            if value is not None:
                try:
                    g = np.asarray(value, dtype=float)
                except (TypeError, ValueError):
                    raise TypeError(f"gravity: must be a sequence of 2 or 3 numbers in m/s^2, got {value!r}") from None
                if g.ndim != 1 or g.size not in (2, 3) or not np.all(np.isfinite(g)):
                    raise SceneError(f"gravity: must be 2 or 3 finite components in m/s^2, got {value!r}")
                value = tuple(float(x) for x in g)
        elif name in _OPTIONAL_FLOATS or name in _FLOATS:
            if value is None and name in _OPTIONAL_FLOATS:
                pass
            else:
                if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                    raise TypeError(f"{name}: must be a number, got {type(value).__name__}")
                value = float(value)
                if not np.isfinite(value):
                    raise SceneError(f"{name}: must be finite, got {value}")
                if name not in _SIGNED and value < 0:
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
          pairing of surface particles; not in the paper).
        * ``"paper"``: the paper-faithful variant: full acoustic Riemann
          solver (phi = 1) with Monaghan alpha = 0.02 (an assumption: the
          paper gives no alpha), otherwise as ``"default"``.
        * ``"classic"``: classical WCSPH with Monaghan alpha = 0.1 (as PySPH), no
          corrections.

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
                          xsph=0.3, shepard_every=20, gradient_correction=True, tensile_correction=0.2),
            "classic": dict(formulation="classic", artificial_viscosity=0.1),
        }
        if name not in presets:
            raise SceneError(f"preset: unknown preset {name!r}; known: {', '.join(presets)}")
        return cls(**{**presets[name], **options})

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
        if d["gravity"] is None:
            d["gravity"] = (0.0, -STANDARD_GRAVITY) if dim == 2 else (0.0, 0.0, -STANDARD_GRAVITY)
        if len(d["gravity"]) != dim:
            raise SceneError(f"gravity: needs {dim} components for a {dim}D scene, got {d['gravity']}")
        d["gravity"] = list(d["gravity"])
        if d["artificial_viscosity"] is None:
            d["artificial_viscosity"] = 0.1 if d["formulation"] == "classic" else 0.0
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
