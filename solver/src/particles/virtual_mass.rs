//! The virtual-mass stabilisation of light discs (Schwarz, Kempe & Fröhlich 2015, J. Comput.
//! Phys. 281, 591–613): a disc advanced explicitly with a hydrodynamic load that includes the
//! lagged inertia of its own fluid, −ρ_f V (U^n − U^{n−1})/Δt, has the amplification factor
//! −ρ_f/ρ_s and diverges for ρ_s < ρ_f. Adding m_v dU/dt to both sides, the left implicitly and
//! the right from the last step's velocities, gives (m + m_v) dU/dt = F + m_v a_lagged: the
//! factor becomes (m_v − ρ_f V)/(m + m_v), zero for m_v = ρ_f V, and the term vanishes in steady
//! motion.

use super::{Disc, ExternalLoad, Vector};

/// Virtual mass coefficient C_V (m_v = C_V ρ_f V) a coupled run gives light discs: 1 cancels
/// the lagged inertia of the disc's own fluid exactly (factor 0), leaving that of the fluid it
/// displaces outside (added-mass coefficient 1 for a cylinder), factor −ρ_f/(ρ_s + ρ_f), |·| < 1.
pub const COEFFICIENT: f64 = 1.0;

/// Density ratio ρ_s/ρ_f below which a coupled run gives a moving disc the virtual mass. The
/// bare explicit coupling was measured stable down to the threshold in `lbdem study
/// light-discs` (below 1 for SC1 and SC2), so heavier discs keep the paper's scheme unchanged.
pub const BELOW_RATIO: f64 = 1.0;

/// Fills `loads` with `external` (empty: none) plus each disc's m_v a_lagged and I_v α_lagged,
/// the lagged accelerations taken between `start` (the velocities at the start of the previous
/// call, empty on the first call: no lagged acceleration) and now over `dt` (s); `start` is
/// updated to the current velocities.
pub(super) fn held_loads(
    discs: &[Disc],
    external: &[ExternalLoad],
    dt: f64,
    start: &mut Vec<(Vector, f64)>,
    loads: &mut Vec<ExternalLoad>,
) {
    let first = start.len() != discs.len();
    start.resize_with(discs.len(), || (Vector::zeros(), 0.0));
    loads.clear();
    for (d, s) in discs.iter().zip(start.iter_mut()) {
        let l = external.get(loads.len()).copied().unwrap_or(ExternalLoad::ZERO);
        let (u0, w0) = if first { (d.velocity, d.angular_velocity) } else { *s };
        let a = (d.velocity - u0) / dt;
        let alpha = (d.angular_velocity - w0) / dt;
        loads.push(ExternalLoad::new(l.force + d.virtual_mass() * a, l.torque + d.virtual_inertia() * alpha));
        *s = (d.velocity, d.angular_velocity);
    }
}
