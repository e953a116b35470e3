//! Hydrodynamic force on a fixed obstacle by momentum exchange (Ladd 1994; for interpolated
//! walls Mei, Yu, Shyy & Luo 2002), from the links that cross its surface.
//!
//! Across a cut link (solid node s, fluid receiver r = s + e_i) the population f*_ī(r) travels
//! into the wall and comes back as the filled value f_i(s) that r pulls. The momentum handed to
//! the stationary solid in one step is −e_i (f*_ī(r) + f_i(s)); summed over the obstacle's links it
//! is the force (lattice units: momentum per time step). Both values sit in the buffer the step
//! streamed from ([`super::Fluid::last_source`]), so the sum is taken after the step. The rule
//! that produced f_i(s) — halfway or interpolated bounce-back — does not matter here.

use super::curved::CutLink;
use super::layout::Layout;
use crate::lattice::{E, OPP};
use crate::real::Real;

/// The surface links of one fixed obstacle, as buffer positions.
#[derive(Clone, Debug, Default)]
pub struct SurfaceLinks {
    /// Position of the filled value f_i(s).
    filled: Vec<usize>,
    /// Position of the population that went in, f*_ī(r).
    incoming: Vec<usize>,
    /// The direction i (out of the wall).
    dir: Vec<u8>,
}

impl SurfaceLinks {
    /// The surface links of the cut links `cut` (every link from the obstacle's solid nodes to
    /// the fluid).
    pub fn new(layout: &Layout, cut: &[CutLink]) -> Self {
        let mut s = Self::default();
        for c in cut {
            let i = c.dir as usize;
            let solid = layout.node(c.solid[0] as isize, c.solid[1] as isize);
            let receiver = layout.node(c.receiver[0] as isize, c.receiver[1] as isize);
            s.filled.push(layout.at(i, solid));
            s.incoming.push(layout.at(OPP[i], receiver));
            s.dir.push(c.dir);
        }
        s
    }

    /// Number of links.
    pub fn len(&self) -> usize {
        self.dir.len()
    }

    /// Whether there are no links.
    pub fn is_empty(&self) -> bool {
        self.dir.is_empty()
    }

    /// The force on the obstacle during the step that streamed from `source` (lattice units),
    /// summed in f64 in link order.
    pub fn force<T: Real>(&self, source: &[T]) -> [f64; 2] {
        let (mut fx, mut fy) = (0.0, 0.0);
        for k in 0..self.dir.len() {
            let e = E[self.dir[k] as usize];
            let m = source[self.incoming[k]].to_f64() + source[self.filled[k]].to_f64();
            fx -= e[0] as f64 * m;
            fy -= e[1] as f64 * m;
        }
        [fx, fy]
    }

    /// As [`SurfaceLinks::force`] (the same sum), with the torque Σ r × F of the links about
    /// a point, `arms[k]` the wall point of link k minus that point (lattice units).
    pub fn force_and_torque<T: Real>(&self, source: &[T], arms: &[[f64; 2]]) -> ([f64; 2], f64) {
        let (mut fx, mut fy, mut tz) = (0.0, 0.0, 0.0);
        for k in 0..self.dir.len() {
            let e = E[self.dir[k] as usize];
            let m = source[self.incoming[k]].to_f64() + source[self.filled[k]].to_f64();
            let (lx, ly) = (-(e[0] as f64) * m, -(e[1] as f64) * m);
            fx -= e[0] as f64 * m;
            fy -= e[1] as f64 * m;
            tz += arms[k][0] * ly - arms[k][1] * lx;
        }
        ([fx, fy], tz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_link_hands_the_solid_both_populations_momentum() {
        let layout = Layout::new(4, 4);
        // Solid node (1, 1), receiver (2, 1): the link along e_1 = (1, 0).
        let cut = [CutLink { solid: [1, 1], receiver: [2, 1], dir: 1, q: 0.5 }];
        let links = SurfaceLinks::new(&layout, &cut);
        let mut f = vec![0.0f64; layout.len()];
        f[layout.at(1, layout.node(1, 1))] = 0.3; // bounced back into the fluid along +x
        f[layout.at(3, layout.node(2, 1))] = 0.2; // went into the wall along −x
        let force = links.force(&f);
        assert_eq!(force, [-0.5, 0.0]);
        assert_eq!(links.len(), 1);
    }
}
