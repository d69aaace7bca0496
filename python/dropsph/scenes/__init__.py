"""Scene builders for the validation cases and the paper's drop impact.

Every builder takes ``physics=`` (a :class:`~dropsph.Physics` that replaces
its defaults) and keyword overrides of its physical parameters. Geometry
follows docs/theory.md (§8, §10.2): fluid on a dx lattice, walls as
ceil(2h/dx) layers of dummy particles whose surface lies half a spacing
above their top layer.

One module per family: :mod:`~dropsph.scenes.tanks` (hydrostatic tank, dam
break, water hammer), :mod:`~dropsph.scenes.flows` (Taylor-Green),
:mod:`~dropsph.scenes.drops` (static, square and oscillating drops),
:mod:`~dropsph.scenes.impact` (drop impact) and
:mod:`~dropsph.scenes.sessile` (sessile drop); the lattice, wall and EOS
helpers are re-exported here from a private module.
"""

from ._geometry import lattice_block, tait_density, tank_walls, wall_layers
from .drops import drop_particles, oscillating_drop, square_drop, static_drop
from .flows import taylor_green
from .impact import drop_impact
from .sessile import sessile_drop
from .tanks import MARTIN_MOYCE, dam_break, hydrostatic_tank, water_hammer

# explicit, so that mypy --strict sees the names as re-exported
__all__ = [
    "MARTIN_MOYCE",
    "dam_break",
    "drop_impact",
    "drop_particles",
    "hydrostatic_tank",
    "lattice_block",
    "oscillating_drop",
    "sessile_drop",
    "square_drop",
    "static_drop",
    "tait_density",
    "tank_walls",
    "taylor_green",
    "wall_layers",
    "water_hammer",
]
