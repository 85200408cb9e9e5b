//! The radial distribution function at contact `g0(nu)` of a hard-sphere
//! fluid at solids fraction `nu`.

/// Which `g0(nu)` closes the kinetic theory.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum RadialDistribution {
    /// Carnahan & Starling (1969): `g0 = (2 - nu) / (2 (1 - nu)^3)`.
    CarnahanStarling,
    /// Lun & Savage (1986): `g0 = (1 - nu/nu_max)^(-5/2 nu_max)`, `nu_max = 0.64356`
    /// (diverges at random close packing).
    LunSavage,
}

/// Random close packing of Lun & Savage's `g0`.
pub const LUN_SAVAGE_NU_MAX: f64 = 0.64356;

impl RadialDistribution {
    /// `g0(nu)`, for `0 <= nu < 1` (Lun–Savage: `nu < nu_max`; NaN beyond).
    pub fn at_contact(self, nu: f64) -> f64 {
        match self {
            Self::CarnahanStarling => (2.0 - nu) / (2.0 * (1.0 - nu).powi(3)),
            Self::LunSavage => {
                let x = 1.0 - nu / LUN_SAVAGE_NU_MAX;
                if x > 0.0 {
                    x.powf(-2.5 * LUN_SAVAGE_NU_MAX)
                } else {
                    f64::NAN
                }
            }
        }
    }

    /// The name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Self::CarnahanStarling => "Carnahan-Starling",
            Self::LunSavage => "Lun-Savage",
        }
    }
}
