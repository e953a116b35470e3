//! Which storage a scene's populations get: zero-centred (f_i − w_i) or plain f_i.

use super::{BoundarySpec, CheckedScene, Precision};

impl CheckedScene {
    /// Whether the run stores its populations zero-centred, f_i − w_i
    /// ([`crate::fluid::Fluid::zero_centre`]): f32 scenes whose sides are periodic or resting
    /// walls (bounce-back, shift-invariant since w_i = w_ī), without obstacles, particles or a
    /// steady-state filter (these read and write the populations as f_i). The others store f_i.
    /// A checkpoint holds the populations in the stored form, so a centred run resumes bitwise.
    pub fn zero_centred_storage(&self) -> bool {
        let s = &self.scene;
        let b = &s.boundaries;
        let plain_side = |x: &BoundarySpec| matches!(x, BoundarySpec::Periodic | BoundarySpec::Wall);
        s.precision == Precision::F32
            && s.particles.is_empty()
            && s.obstacles.is_empty()
            && s.steady.is_none()
            && [&b.west, &b.east, &b.south, &b.north].into_iter().all(plain_side)
    }
}
