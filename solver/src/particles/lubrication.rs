//! The lubrication correction: the squeeze-film force of gaps the lattice cannot resolve.
//!
//! Two cylinders of radii a₁, a₂ (a wall: a₂ → ∞) at surface gap h ≪ a approaching each other
//! at the relative normal speed v feel, per unit depth, the film's force (Reynolds' lubrication
//! equation on the gap profile H = h + x²/(2a*), a* = a₁a₂/(a₁ + a₂); the leading term of
//! Jeffrey & Onishi's (1981) exact resistance of a cylinder next to a plane wall,
//! 4πμ/(α − tanh α) with cosh α = 1 + h/a):
//!
//! F = 3√2 π μ (a*/h)^{3/2} v.
//!
//! The fluid solver resolves this film only while it spans a few lattice spacings; below that
//! the lattice's force stops growing. As Ladd & Verberg (2001) and Nguyen & Ladd (2002) do for
//! spheres, the correction adds the difference between the film's force at the gap and at the
//! cut-off h_c (about one lattice spacing, where the lattice still carries the film),
//!
//! F_lub = 3√2 π μ a*^{3/2} (h^{-3/2} − h_c^{-3/2}) v  for h < h_c, 0 beyond,
//!
//! evaluated at max(h, h_min) so that it stays finite at contact (the contact spring takes over
//! at h ≤ 0). It acts along the line of centres on both bodies, repulsive while they approach and
//! attractive while they separate (the film resists both). Applied explicitly in every DEM
//! sub-step, its dashpot coefficient is capped at m_eff/Δt_DEM: beyond it one sub-step would
//! reverse the relative normal velocity instead of slowing it (the film then stops the approach
//! within a sub-step, which is what the law's stiffness means at that gap).

use super::contact::effective_mass;
use super::error::{positive, DemError};
use super::{Disc, Periodicity, Vector, Wall};

/// Parameters of the lubrication correction (SI units; per disc thickness as the DEM's forces).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lubrication {
    /// Dynamic viscosity μ = ρ_f ν (Pa·s).
    pub viscosity: f64,
    /// Cut-off gap h_c (m) below which the correction acts.
    pub cutoff: f64,
    /// Smallest gap h_min (m) the law is evaluated at, 0 < h_min < h_c.
    pub min_gap: f64,
}

impl Lubrication {
    /// Validated parameters: μ > 0, 0 < h_min < h_c.
    pub fn new(viscosity: f64, cutoff: f64, min_gap: f64) -> Result<Self, DemError> {
        positive("lubrication.viscosity", viscosity)?;
        positive("lubrication.cutoff", cutoff)?;
        positive("lubrication.min_gap", min_gap)?;
        if min_gap >= cutoff {
            return Err(DemError::InvalidParameter {
                name: "lubrication.min_gap",
                value: min_gap,
                requirement: "below lubrication.cutoff",
            });
        }
        Ok(Lubrication { viscosity, cutoff, min_gap })
    }

    /// The film's full resistance 3√2 π μ (a*/h)^{3/2} (N·s/m per metre of depth) at gap `gap`
    /// (m) for reduced radius `reduced_radius` (m).
    pub fn full_resistance(&self, reduced_radius: f64, gap: f64) -> f64 {
        3.0 * std::f64::consts::SQRT_2 * std::f64::consts::PI * self.viscosity * (reduced_radius / gap).powf(1.5)
    }

    /// The correction's dashpot coefficient (N·s/m per metre of depth) at surface gap `gap` (m)
    /// for reduced radius `reduced_radius` (m): 0 at and beyond the cut-off or in contact.
    pub fn resistance(&self, reduced_radius: f64, gap: f64) -> f64 {
        if gap >= self.cutoff || gap <= 0.0 {
            return 0.0;
        }
        let h = gap.max(self.min_gap);
        self.full_resistance(reduced_radius, h) - self.full_resistance(reduced_radius, self.cutoff)
    }

    /// The normal force (N) on body B along the unit normal from A to B, for relative normal
    /// velocity `normal_speed` = (v_B − v_A)·n (m/s, > 0 when separating), gap `gap` (m), reduced
    /// radius `reduced_radius` (m), disc `thickness` (m), effective mass `effective_mass` (kg)
    /// and DEM step `dt` (s); the coefficient is capped at m_eff/Δt (module documentation).
    pub fn force(
        &self,
        reduced_radius: f64,
        gap: f64,
        normal_speed: f64,
        thickness: f64,
        effective_mass: f64,
        dt: f64,
    ) -> f64 {
        let c = self.resistance(reduced_radius, gap) * thickness;
        let c = if dt > 0.0 { c.min(effective_mass / dt) } else { c };
        -c * normal_speed
    }
}

/// Reduced radius a₁a₂/(a₁ + a₂) (m) of two discs; a disc against a wall: its radius.
pub fn reduced_radius(a: f64, b: f64) -> f64 {
    a * b / (a + b)
}

/// Adds the correction's forces to `forces` for the near pairs `near` (i, j, gap) and every
/// disc–wall gap below the cut-off, with the current velocities and DEM step `dt` (s); what
/// wall k exerts through its films is added to `on_walls[k]` (the film's pressure is part of
/// the wall's reaction).
#[allow(clippy::too_many_arguments)]
pub(super) fn apply(
    l: &Lubrication,
    discs: &[Disc],
    walls: &[Wall],
    near: &[(usize, usize, f64)],
    periodicity: &Periodicity,
    forces: &mut [Vector],
    on_walls: &mut [Vector],
    dt: f64,
) {
    let mass = |d: &Disc| if d.is_fixed() { f64::INFINITY } else { d.mass() };
    for &(i, j, gap) in near {
        let (a, b) = (&discs[i], &discs[j]);
        let d = periodicity.min_image(b.position - a.position);
        let n = d / d.norm();
        let vn = (b.velocity - a.velocity).dot(&n);
        let f = l.force(
            reduced_radius(a.radius(), b.radius()),
            gap,
            vn,
            b.thickness(),
            effective_mass(mass(a), mass(b)),
            dt,
        );
        forces[j] += f * n;
        forces[i] -= f * n;
    }
    for (i, d) in discs.iter().enumerate().filter(|(_, d)| d.is_moving()) {
        for (k, w) in walls.iter().enumerate() {
            let gap = w.signed_distance(d.position) - d.radius();
            if gap > 0.0 && gap < l.cutoff {
                let n = w.normal();
                let vn = (d.velocity - w.velocity()).dot(&n);
                let f = l.force(d.radius(), gap, vn, d.thickness(), d.mass(), dt) * n;
                forces[i] += f;
                on_walls[k] += f;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correction_vanishes_at_the_cutoff_and_follows_the_law_below() {
        let l = Lubrication::new(1e-3, 1e-4, 1e-6).unwrap();
        assert_eq!(l.resistance(5e-3, 1e-4), 0.0);
        assert_eq!(l.resistance(5e-3, -1e-6), 0.0);
        // h^{-3/2} scaling of the full film: a quarter of the gap, eight times the resistance.
        let r = l.full_resistance(5e-3, 2.5e-5) / l.full_resistance(5e-3, 1e-4);
        assert!((r - 8.0).abs() < 1e-12);
        // Held below h_min.
        assert_eq!(l.resistance(5e-3, 1e-7), l.resistance(5e-3, 1e-6));
        assert!(Lubrication::new(1e-3, 1e-4, 2e-4).is_err());
    }
}
