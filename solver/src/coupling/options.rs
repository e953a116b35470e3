//! The coupling's options as a scene states them (`coupling` section): the method and the
//! partially saturated method's or the momentum exchange's parameters.

use serde::{Deserialize, Serialize};

/// Noble–Torczynski weighting B(ε, τ).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// B = ε(τ − ½)/((1 − ε) + (τ − ½)).
    #[default]
    TauDependent,
    /// B = ε.
    Fraction,
}

/// Solid collision operator of the partially saturated method.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SolidCollision {
    /// The paper's Eq. 9 (bounce-back of the non-equilibrium part).
    #[default]
    Sc1,
    /// Superposition, Strack & Cook's choice.
    Sc2,
    /// Bounce-back of the non-equilibrium part relative to the solid velocity. Fixed discs
    /// only: in a covered cell it sends the fluid momentum relative to the solid, j − ρu_s, to
    /// −(j − ρu_s) each step (SC1 sends it to 0), so the force on a moving disc alternates and
    /// grows by 1 + 2ρ_f/ρ_s per step; the explicit coupling diverges for every density ratio
    /// (measured: step 21 at ρ_s/ρ_f = 2, 74 at 10, 698 at 100, in the paper's settling scene).
    Sc3,
}

/// How moving discs and the fluid act on each other.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CouplingMethod {
    /// Noble–Torczynski partially saturated cells (the implemented paper's method).
    #[default]
    Psm,
    /// Interpolated bounce-back on the disc surfaces with a moving-wall term and the
    /// Galilean-invariant momentum-exchange force (Wen et al. 2014).
    MomentumExchange,
}

/// The Bouzidi–Firdaouss–Lallemand interpolation of the momentum-exchange coupling.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum BounceBackInterpolation {
    /// Two-point (linear) BFL.
    #[default]
    Linear,
    /// Three-point (quadratic) BFL.
    Quadratic,
}

/// The lubrication correction of gaps the lattice cannot resolve (see
/// [`particles::lubrication`](crate::particles::lubrication)); gaps in lattice spacings.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LubricationSpec {
    /// Cut-off gap h_c (lattice spacings, in (0, 4]) below which the correction acts: 1 by
    /// default, where the lattice's own film force stops growing.
    #[serde(default = "default_cutoff")]
    pub cutoff: f64,
    /// Smallest gap h_min (lattice spacings, in (0, cutoff)) the law is evaluated at: 0.01 by
    /// default (the contact spring takes over at zero gap).
    #[serde(default = "default_min_gap")]
    pub min_gap: f64,
}

fn default_cutoff() -> f64 {
    1.0
}

fn default_min_gap() -> f64 {
    0.01
}

impl Default for LubricationSpec {
    fn default() -> Self {
        LubricationSpec { cutoff: default_cutoff(), min_gap: default_min_gap() }
    }
}

/// Coupling options. `weighting` and `solid_collision` are PSM's; `interpolation` is the
/// momentum exchange's (refused with PSM). `lubrication` (either method) is off when absent;
/// `"lubrication": {}` switches it on with the defaults.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CouplingSpec {
    #[serde(default)]
    pub method: CouplingMethod,
    #[serde(default)]
    pub weighting: Weighting,
    #[serde(default)]
    pub solid_collision: SolidCollision,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interpolation: Option<BounceBackInterpolation>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lubrication: Option<LubricationSpec>,
}

impl CouplingSpec {
    /// The momentum-exchange coupling with `interpolation`.
    pub fn momentum_exchange(interpolation: BounceBackInterpolation) -> Self {
        Self { method: CouplingMethod::MomentumExchange, interpolation: Some(interpolation), ..Self::default() }
    }
}
