"""dropsph: Riemann-solver SPH with IIF surface tension for drops hitting walls.

Quick start::

    import dropsph
    sim = dropsph.Simulation(dropsph.scenes.dam_break(dx=0.05715 / 20))
    sim.run(0.1, progress=True)
    x = sim.positions          # live, read-only numpy view
"""

from ._core import DivergenceError, SceneError, StabilityError, __version__, get_num_threads, set_num_threads
from .scene import Physics, Scene
from .checkpoint import CheckpointError
from .simulation import CalibrationWarning, Simulation, StabilityWarning
from . import scenes  # noqa: E402
from . import analysis  # noqa: E402
from . import io  # noqa: E402
from .sweep import sweep  # noqa: E402

__all__ = [
    "Simulation",
    "Scene",
    "Physics",
    "SceneError",
    "DivergenceError",
    "StabilityError",
    "StabilityWarning",
    "CalibrationWarning",
    "CheckpointError",
    "set_num_threads",
    "get_num_threads",
    "scenes",
    "analysis",
    "io",
    "sweep",
    "__version__",
]
