//! Surface tension: the models behind `Physics(surface_tension_model=...)`.
//!
//! - [`csf`]: continuum surface force for a free surface with wetting
//!   (the default): colour-gradient normal, reproducing-divergence
//!   curvature, force -sigma kappa n, contact angle imposed on the normal
//!   at the contact line. Strength from sigma directly.
//! - [`iif`]: the paper's pairwise inter-particle interaction force
//!   (eqs. 15-16), strength from the mean field of sigma.
//! - [`energy`]: a conservative surface energy of the smoothed colour; its
//!   force is the exact gradient, with l measured on a flat lattice of the
//!   scene's kernel.
//!
//! Both take the physical sigma (N/m) and the wall's contact angle; no
//! strength is ever set by hand. docs/theory.md derives both and
//! docs/calibration.md records what each was measured to do.

pub mod csf;
pub mod energy;
pub mod iif;

pub use csf::{CsfBandForcePass, CsfCurvatureForcePass, CsfNormalPass, CsfParams, SurfaceFields};
pub use energy::{SurfaceEnergyParams, SurfaceEnergyPass};
pub use iif::{calibration_factor, force_law, mean_field_strength, potential, wall_ratio_for_angle, IifPass};

/// Which surface-tension model a scene uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SurfaceTensionModel {
    /// Continuum surface force for a free surface (default).
    Csf,
    /// The paper's eq. 16 with range 2h, as printed.
    IifPaper,
    /// The gradient of a colour-deficit surface energy (docs/theory.md §7.7).
    SurfaceEnergy,
}

impl SurfaceTensionModel {
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "csf" => Some(Self::Csf),
            "iif_paper" => Some(Self::IifPaper),
            "surface_energy" => Some(Self::SurfaceEnergy),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Csf => "csf",
            Self::IifPaper => "iif_paper",
            Self::SurfaceEnergy => "surface_energy",
        }
    }

    /// Pairwise models carry a virial pressure and conserve momentum exactly.
    pub fn is_pairwise(self) -> bool {
        matches!(self, Self::IifPaper)
    }
}
