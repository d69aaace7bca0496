"""Scene builders for the validation cases and the paper's drop impact.

Every builder takes ``physics=`` (a :class:`~dropsph.Physics` that replaces
its defaults) and keyword overrides of its physical parameters. Geometry
follows docs/theory.md (§8, §10.2): fluid on a dx lattice, walls as
ceil(2h/dx) layers of dummy particles whose surface lies half a spacing
above their top layer.
"""

from .drops import (
    MARTIN_MOYCE,
    dam_break,
    drop_impact,
    drop_particles,
    hydrostatic_tank,
    lattice_block,
    oscillating_drop,
    sessile_drop,
    square_drop,
    static_drop,
    tait_density,
    tank_walls,
    taylor_green,
    wall_layers,
    water_hammer,
)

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
