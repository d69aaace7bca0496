"""Liquids for drop-impact studies: density, viscosity and surface tension
at 20 degC, so that a study can span the Ohnesorge number.

For the paper's 4.2 mm drop, Oh = mu / sqrt(sigma rho D) is 0.0018 for
water, 0.0044 for ethanol, 0.010 for 50 wt% glycerol and 0.10 for 80 wt%
glycerol.

Sources (20 degC, atmospheric pressure):

- water: rho and mu from the IAPWS formulations as tabulated in the CRC
  Handbook of Chemistry and Physics (998.2 kg/m^3, 1.002 mPa s); sigma from
  the IAPWS release on the surface tension of ordinary water (72.74 mN/m);
- ethanol: CRC Handbook (789.3 kg/m^3, 1.19 mPa s, 22.3 mN/m);
- glycerol-water: density from Bosart & Snoddy 1928 as tabulated by the
  Glycerine Producers' Association (1963), viscosity from Segur & Oberstar
  1951 (Ind. Eng. Chem. 43, 2117), surface tension from the Glycerine
  Producers' Association tables. The tabulated surface tensions of the
  mixtures differ by about 1 mN/m between sources.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict


@dataclass(frozen=True)
class Liquid:
    """A Newtonian liquid's properties.

    Parameters
    ----------
    name : str
        Short name, the key in :data:`LIQUIDS`.
    density : float
        rho in kg/m^3.
    viscosity : float
        Dynamic viscosity mu in Pa s.
    surface_tension : float
        sigma against air in N/m.
    """

    name: str
    density: float
    viscosity: float
    surface_tension: float

    def ohnesorge(self, diameter: float) -> float:
        """Oh = mu / sqrt(sigma rho D).

        Parameters
        ----------
        diameter : float
            Drop diameter D in m.
        """
        return self.viscosity / math.sqrt(self.surface_tension * self.density * diameter)

    def impact_speed(self, we: float, diameter: float) -> float:
        """U = sqrt(We sigma / (rho D)) in m/s.

        Parameters
        ----------
        we, diameter : float
            Weber number and drop diameter D in m.
        """
        return math.sqrt(we * self.surface_tension / (self.density * diameter))

    def reynolds(self, we: float, diameter: float) -> float:
        """Re = rho U D / mu at the Weber number ``we``.

        Parameters
        ----------
        we, diameter : float
            Weber number and drop diameter D in m.
        """
        return self.density * self.impact_speed(we, diameter) * diameter / self.viscosity


#: The presets, by name.
LIQUIDS: Dict[str, Liquid] = {
    liquid.name: liquid
    for liquid in (
        Liquid("water", 998.2, 1.002e-3, 0.0727),
        Liquid("ethanol", 789.3, 1.19e-3, 0.0223),
        Liquid("glycerol50", 1126.3, 6.00e-3, 0.0690),
        Liquid("glycerol80", 1208.5, 60.1e-3, 0.0657),
    )
}


def liquid(name: str) -> Liquid:
    """The preset called ``name`` (see :data:`LIQUIDS`).

    Parameters
    ----------
    name : str
        ``water``, ``ethanol``, ``glycerol50`` or ``glycerol80``.

    Raises
    ------
    ValueError
        For an unknown name, listing the known ones.
    """
    try:
        return LIQUIDS[name]
    except KeyError:
        raise ValueError(f"liquid: unknown {name!r}; the presets are {sorted(LIQUIDS)}") from None
