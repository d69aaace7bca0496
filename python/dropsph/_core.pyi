"""Type stubs of the compiled Rust core (dropsph._core).

The core is used through :class:`dropsph.Simulation`; these stubs type it
for mypy and are checked against the compiled module by
``python -m mypy.stubtest dropsph._core`` (tests/test_typing.py). Units are SI.
"""

from typing import Any, Dict, List, Optional, Sequence, Tuple, final

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "SceneError",
    "DivergenceError",
    "StabilityError",
    "Engine",
    "set_num_threads",
    "get_num_threads",
    "iif_force_law",
    "iif_calibration",
    "__version__",
]

class SceneError(ValueError):
    """Invalid scene, physics option or argument; names the field and the first bad particle."""
class DivergenceError(RuntimeError):
    """A non-finite value appeared; names the quantity, particle, pass, step and time."""
class StabilityError(RuntimeError):
    """A stability guard stopped the run (penetration, compression, clumping, dt collapse; docs/theory.md §12)."""

def set_num_threads(n: int) -> None:
    """Set the number of worker threads used by every simulation.

    Parameters
    ----------
    n : int
        Threads (>= 1); results are bitwise identical for any count.
    """
def get_num_threads() -> int:
    """The number of worker threads currently used."""
def iif_force_law(r_over_h: float) -> float:
    """The IIF force law F(R) of paper eq. 16, dimensionless.

    Parameters
    ----------
    r_over_h : float
        Pair distance over the smoothing length, R = r/h.

    Returns
    -------
    float
        F(R): zero at R = 4/3 and 2, minimum at R = 76/45.
    """
def iif_calibration() -> List[Tuple[str, int, float, float]]:
    """The stored IIF calibration table.

    Returns
    -------
    list of (str, int, float, float)
        (kernel, dim, h/dx, kappa) rows.
    """

@final
class Engine:
    """The simulation engine of the Rust core.

    Use :class:`dropsph.Simulation`, which wraps it and validates input; the
    engine takes the validated arrays of a :class:`dropsph.Scene` (SI units).
    """
    def __new__(
        cls,
        *,
        dim: int,
        dx: float,
        smoothing_ratio: float,
        kernel: str,
        rest_density: float,
        fluid_positions: npt.NDArray[np.float64],
        fluid_velocities: npt.NDArray[np.float64],
        fluid_densities: npt.NDArray[np.float64],
        fluid_masses: npt.NDArray[np.float64],
        wall_positions: npt.NDArray[np.float64],
        physics: Dict[str, Any],
        domain: Optional[Tuple[Sequence[float], Sequence[float]]] = None,
        periodic: Optional[Sequence[bool]] = None,
    ) -> "Engine":
        """Build the engine and its step pipeline from a scene.

        Parameters
        ----------
        dim : int
            2 or 3.
        dx : float
            Particle spacing in m.
        smoothing_ratio : float
            h / dx.
        kernel : {"cubic", "wendland"}
            SPH kernel.
        rest_density : float
            rho0 in kg/m^3.
        fluid_positions, fluid_velocities : ndarray (n_fluid, dim)
            In m and m/s.
        fluid_densities : ndarray (n_fluid,)
            In kg/m^3.
        fluid_masses : ndarray (n_fluid,)
            In kg (kg/m in 2D).
        wall_positions : ndarray (n_wall, dim)
            Dummy wall particles in m.
        physics : dict
            Resolved physics options (:meth:`dropsph.Physics.resolved`).
        domain : (sequence of float, sequence of float), optional
            Lower and upper corners in m.
        periodic : sequence of bool, optional
            Periodic axes (x, y only).
        """
    def step(self, n: int = 1) -> None:
        """Advance n steps, releasing the GIL; Ctrl-C is honoured between steps.

        Parameters
        ----------
        n : int
            Number of steps.
        """
    def run_until(self, t_end: float, max_steps: int = ...) -> int:
        """Step until time >= t_end or max_steps steps.

        Parameters
        ----------
        t_end : float
            Target time in s.
        max_steps : int
            At most this many steps in this call.

        Returns
        -------
        int
            Steps taken.
        """
    @property
    def time(self) -> float:
        """Simulation time in s."""
    @property
    def dt(self) -> float:
        """The time step (s) the next step will use."""
    @property
    def dt_criterion(self) -> str:
        """Which limit set the current dt: acoustic, viscous, force or capillary (docs/theory.md §9)."""
    @property
    def steps(self) -> int:
        """Completed steps."""
    @property
    def dim(self) -> int:
        """Spatial dimension, 2 or 3."""
    @property
    def n_particles(self) -> int:
        """Fluid plus wall particles."""
    @property
    def n_fluid(self) -> int:
        """Number of fluid particles (first in the arrays)."""
    @property
    def sound_speed(self) -> float:
        """The artificial sound speed c0 in m/s."""
    @property
    def smoothing_length(self) -> float:
        """The smoothing length h in m."""
    @property
    def iif_strengths(self) -> Tuple[float, float]:
        """(s_ff, s_fw): the IIF pair strengths (N, N/m in 2D) chosen from sigma and the contact angle."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """(N, dim) positions in m: a read-only, zero-copy, live numpy view."""
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """(N, dim) velocities in m/s (read-only live view)."""
    @property
    def densities(self) -> npt.NDArray[np.float64]:
        """(N,) densities in kg/m^3 (read-only live view)."""
    @property
    def pressures(self) -> npt.NDArray[np.float64]:
        """(N,) pressures in Pa (read-only live view)."""
    @property
    def masses(self) -> npt.NDArray[np.float64]:
        """(N,) masses in kg (kg/m in 2D) (read-only live view)."""
    @property
    def kinds(self) -> npt.NDArray[np.uint8]:
        """(N,) uint8 particle kinds: 0 fluid, 1 wall (read-only live view)."""
    @property
    def ids(self) -> npt.NDArray[np.uint64]:
        """(N,) stable uint64 particle ids (read-only live view)."""
    @property
    def energies(self) -> Optional[npt.NDArray[np.float64]]:
        """(N,) specific internal energy in J/kg (read-only live view), or None when the energy equation is off."""
    def set_velocities(self, v: npt.NDArray[np.float64]) -> None:
        """Replace the fluid velocities.

        Parameters
        ----------
        v : ndarray (n_fluid, dim)
            Finite velocities in m/s.
        """
    def timings(self) -> Dict[str, Tuple[float, int]]:
        """``{pass_name: (seconds, calls)}`` accumulated since construction."""
    def reset_timings(self) -> None:
        """Zero the per-pass timers."""
    def passes(self) -> List[Tuple[str, List[str]]]:
        """``[(pass_name, [effects...]), ...]`` in execution order."""
    def diagnostics(self) -> Dict[str, Any]:
        """Hazard counters and current time-step diagnostics."""
    def kinetic_energy(self) -> float:
        """Fluid kinetic energy in J (J/m in 2D)."""
    def total_energy(self) -> float:
        """Kinetic + internal + gravitational + IIF surface potential energy, J (J/m in 2D)."""
    def surface_energy(self) -> float:
        """IIF surface potential energy in J (J/m in 2D)."""
    def take_warnings(self) -> List[Tuple[str, int, str]]:
        """Guard warnings since the last call: ``[(hazard, step, message)]``."""
    def set_guard_limits(
        self,
        penetration: Optional[float] = None,
        compression_warn: Optional[float] = None,
        compression_error: Optional[float] = None,
        pair_distance_warn: Optional[float] = None,
        pair_distance_error: Optional[float] = None,
    ) -> None:
        """Change guard thresholds; None keeps a value.

        Parameters
        ----------
        penetration : float, optional
            Depth below the wall surface, in dx.
        compression_warn, compression_error : float, optional
            |rho/rho0 - 1| (fraction).
        pair_distance_warn, pair_distance_error : float, optional
            Pair distance in dx.
        """
    def checkpoint_extras(self) -> Tuple[float, List[int]]:
        """Internal (checkpoints): ``(dt0_acoustic in s, counters)``."""
    def cached_rates(self) -> Tuple[List[List[float]], List[float], List[float], List[List[float]], bool]:
        """Internal (checkpoints): ``(acc, drho, de, xsph, valid)`` cached rates of the last evaluation."""
    def restore_rates(
        self,
        acc: npt.NDArray[np.float64],
        drho: npt.NDArray[np.float64],
        de: npt.NDArray[np.float64],
        xsph: npt.NDArray[np.float64],
    ) -> None:
        """Internal (checkpoints): restore cached rates.

        Parameters
        ----------
        acc : ndarray (N, dim)
            Accelerations in m/s^2.
        drho : ndarray (N,)
            Density rates in kg/m^3/s.
        de : ndarray (N,)
            Energy rates in J/kg/s.
        xsph : ndarray (N, dim)
            XSPH velocity corrections in m/s.
        """
    def neighbour_reference(self) -> npt.NDArray[np.float64]:
        """Internal (checkpoints): positions (m) at the last neighbour-list build."""
    def restore_neighbour_reference(self, reference: npt.NDArray[np.float64]) -> None:
        """Internal (checkpoints): rebuild the neighbour lists.

        Parameters
        ----------
        reference : ndarray (N, dim)
            Positions in m at the checkpointed build.
        """
    def restore_state(
        self,
        positions: npt.NDArray[np.float64],
        velocities: npt.NDArray[np.float64],
        densities: npt.NDArray[np.float64],
        pressures: npt.NDArray[np.float64],
        energies: npt.NDArray[np.float64],
        time: float,
        steps: int,
        dt: float,
        dt0_acoustic: float,
        counters: List[int],
    ) -> None:
        """Internal (checkpoints): overwrite the dynamic state.

        Parameters
        ----------
        positions, velocities : ndarray (N, dim)
            In m and m/s.
        densities, pressures : ndarray (N,)
            In kg/m^3 and Pa.
        energies : ndarray
            J/kg, empty when the energy equation is off.
        time : float
            Simulation time in s.
        steps : int
            Completed steps.
        dt : float
            Next time step in s.
        dt0_acoustic : float
            Initial acoustic dt in s (the collapse guard's reference).
        counters : list of int
            Hazard counters.
        """
