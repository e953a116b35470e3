//! Interpolated bounce-back for fixed curved walls (Bouzidi, Firdaouss & Lallemand 2001, "BFL"),
//! written as boundary links of this code's pull scheme.
//!
//! A *cut link* joins a fluid receiver r to a solid node s = r − e_i: the population f_i that r
//! pulls from s is the one bounced off the wall, which cuts the link at the fraction q of its
//! length measured from r (q ∈ (0, 1]; halfway bounce-back assumes q = ½). The solid nodes are
//! the staircase ones (centres inside a shape, [`super::obstacle::solid_mask`]); q is the exact
//! distance to the shape along the link. With f* the post-collision populations of the source
//! buffer, the filled value is (e_i points from the wall into the fluid):
//!
//! * linear, q < ½: f_i = 2q f*_ī(r) + (1 − 2q) f*_ī(r + e_i);
//! * linear, q ≥ ½: f_i = f*_ī(r)/(2q) + (2q − 1)/(2q) f*_i(r);
//! * quadratic, q < ½: f_i = q(1 + 2q) f*_ī(r) + (1 − 4q²) f*_ī(r + e_i) − q(1 − 2q) f*_ī(r + 2e_i);
//! * quadratic, q ≥ ½: f_i = f*_ī(r)/(q(2q + 1)) + (2q − 1)/q f*_i(r) + (1 − 2q)/(1 + 2q) f*_i(r + e_i).
//!
//! Every value read is a post-collision population of an interior fluid node, which no link
//! writes, so these links are fills like the others and can be applied in any order. Where a
//! stencil node (r + e_i or r + 2e_i) is not an interior fluid node, the rule falls back —
//! quadratic to linear, linear with q < ½ to plain halfway bounce-back — and the fallback is
//! counted (see [`CurvedLinks::fallbacks`]).

use super::boundary::{Link, LinkRule};
use super::layout::Layout;
use super::obstacle::Shape;
use crate::lattice::{E, OPP};
use crate::real::Real;

/// Which BFL interpolation fills the cut links.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Two-point (linear) interpolation, BFL eq. (5).
    Linear,
    /// Three-point (quadratic) interpolation, BFL eq. (6).
    Quadratic,
}

impl Interpolation {
    /// Short name ("linear", "quadratic").
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Quadratic => "quadratic",
        }
    }
}

/// A link from a solid node to the fluid node that pulls from it, with the wall position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CutLink {
    /// The solid node s (lattice indices).
    pub solid: [usize; 2],
    /// The fluid receiver r = s + e_i (lattice indices).
    pub receiver: [usize; 2],
    /// The direction i that r pulls from s (e_i points from the wall into the fluid).
    pub dir: u8,
    /// Fraction of the link from r to s at which the wall cuts it, in (0, 1].
    pub q: f64,
}

/// The fraction t ∈ (0, 1] along the segment a → b (lattice coordinates) at which it first
/// enters `shape`, or `None` when it does not. `a` is taken to be outside the shape.
pub fn entry_fraction(shape: &Shape, a: [f64; 2], b: [f64; 2]) -> Option<f64> {
    let d = [b[0] - a[0], b[1] - a[1]];
    match shape {
        Shape::Circle { center, radius } => {
            // |a + t d − c|² = R²: t² |d|² + 2t (a − c)·d + |a − c|² − R² = 0, smaller root.
            let m = [a[0] - center[0], a[1] - center[1]];
            let dd = d[0] * d[0] + d[1] * d[1];
            let md = m[0] * d[0] + m[1] * d[1];
            let c = m[0] * m[0] + m[1] * m[1] - radius * radius;
            let disc = md * md - dd * c;
            if dd == 0.0 || disc < 0.0 {
                return None;
            }
            // Written as c / (−md + √disc) for the smaller root, which avoids cancellation when
            // the segment starts close to the circle (c → 0).
            let denom = -md + disc.sqrt();
            if denom <= 0.0 {
                return None;
            }
            let t = c / denom;
            (t > 0.0 && t <= 1.0).then_some(t)
        }
        Shape::Rectangle { min, max } => {
            // Slab method: the entry is the largest of the per-axis entry times.
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            for k in 0..2 {
                if d[k] == 0.0 {
                    if a[k] < min[k] || a[k] > max[k] {
                        return None;
                    }
                } else {
                    let (mut lo, mut hi) = ((min[k] - a[k]) / d[k], (max[k] - a[k]) / d[k]);
                    if lo > hi {
                        std::mem::swap(&mut lo, &mut hi);
                    }
                    t0 = t0.max(lo);
                    t1 = t1.min(hi);
                }
            }
            (t0 <= t1 && t0 > 0.0).then_some(t0)
        }
    }
}

/// Every cut link of the solid nodes in `solid` (`solid[y * nx + x]`), with the exact wall
/// fraction to the nearest of `shapes`. Receivers are interior fluid nodes only (no periodic
/// wrapping: obstacles are expected to stay clear of periodic sides). A link whose segment does
/// not meet any shape (possible only if the mask and the shapes disagree) gets q = ½.
pub fn cut_links(nx: usize, ny: usize, solid: &[bool], shapes: &[Shape]) -> Vec<CutLink> {
    assert_eq!(solid.len(), nx * ny, "solid mask size");
    let is_fluid = |x: isize, y: isize| {
        x >= 0 && y >= 0 && (x as usize) < nx && (y as usize) < ny && !solid[y as usize * nx + x as usize]
    };
    let mut out = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            if !solid[y * nx + x] {
                continue;
            }
            for (i, e) in E.iter().enumerate().skip(1) {
                let (rx, ry) = (x as isize + e[0] as isize, y as isize + e[1] as isize);
                if !is_fluid(rx, ry) {
                    continue;
                }
                let a = [rx as f64 + 0.5, ry as f64 + 0.5];
                let b = [x as f64 + 0.5, y as f64 + 0.5];
                let q = shapes.iter().filter_map(|s| entry_fraction(s, a, b)).fold(f64::INFINITY, f64::min);
                let q = if q.is_finite() { q } else { 0.5 };
                out.push(CutLink { solid: [x, y], receiver: [rx as usize, ry as usize], dir: i as u8, q });
            }
        }
    }
    out
}

/// The boundary links that implement BFL on a set of cut links, and how many fell back.
#[derive(Clone, Debug)]
pub struct CurvedLinks<T> {
    pub links: Vec<Link<T>>,
    /// Links that used a lower-order rule because a stencil node was not fluid.
    pub fallbacks: usize,
}

impl<T> CurvedLinks<T> {
    /// The number of links that fell back to a lower-order rule.
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }
}

/// Builds the BFL links of `cut` for the buffer layout `layout`. `solid` is the same mask the
/// cut links came from; it decides which stencil nodes are fluid.
pub fn bouzidi_links<T: Real>(
    layout: &Layout,
    solid: &[bool],
    cut: &[CutLink],
    scheme: Interpolation,
) -> CurvedLinks<T> {
    let (nx, ny) = (layout.nx() as isize, layout.ny() as isize);
    let is_fluid = |x: isize, y: isize| x >= 0 && y >= 0 && x < nx && y < ny && !solid[(y * nx + x) as usize];
    let mut links = Vec::with_capacity(cut.len());
    let mut fallbacks = 0;
    for c in cut {
        let i = c.dir as usize;
        let ib = OPP[i];
        let (ex, ey) = (E[i][0] as isize, E[i][1] as isize);
        let (rx, ry) = (c.receiver[0] as isize, c.receiver[1] as isize);
        let at = |dir: usize, k: isize| -> Option<usize> {
            let (x, y) = (rx + k * ex, ry + k * ey);
            is_fluid(x, y).then(|| layout.at(dir, layout.node(x, y)))
        };
        let bb = layout.at(ib, layout.node(rx, ry));
        let q = c.q;
        let linear = |fallbacks: &mut usize| -> ([usize; 3], [f64; 3]) {
            if q >= 0.5 {
                let out = layout.at(i, layout.node(rx, ry));
                ([bb, out, bb], [1.0 / (2.0 * q), (2.0 * q - 1.0) / (2.0 * q), 0.0])
            } else if let Some(n1) = at(ib, 1) {
                ([bb, n1, bb], [2.0 * q, 1.0 - 2.0 * q, 0.0])
            } else {
                *fallbacks += 1;
                ([bb, bb, bb], [1.0, 0.0, 0.0])
            }
        };
        let (from, weight) = match scheme {
            Interpolation::Linear => linear(&mut fallbacks),
            Interpolation::Quadratic => {
                if q < 0.5 {
                    match (at(ib, 1), at(ib, 2)) {
                        (Some(n1), Some(n2)) => {
                            ([bb, n1, n2], [q * (1.0 + 2.0 * q), 1.0 - 4.0 * q * q, -q * (1.0 - 2.0 * q)])
                        }
                        _ => {
                            fallbacks += 1;
                            linear(&mut fallbacks)
                        }
                    }
                } else if let Some(n1) = at(i, 1) {
                    let out = layout.at(i, layout.node(rx, ry));
                    (
                        [bb, out, n1],
                        [1.0 / (q * (2.0 * q + 1.0)), (2.0 * q - 1.0) / q, (1.0 - 2.0 * q) / (1.0 + 2.0 * q)],
                    )
                } else {
                    fallbacks += 1;
                    linear(&mut fallbacks)
                }
            }
        };
        let to = layout.at(i, layout.node(c.solid[0] as isize, c.solid[1] as isize));
        let weight = [T::from_f64(weight[0]), T::from_f64(weight[1]), T::from_f64(weight[2])];
        links.push(Link { to, dir: c.dir, rule: LinkRule::Interpolated { from, weight } });
    }
    CurvedLinks { links, fallbacks }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::obstacle::solid_mask;

    #[test]
    fn circle_entry_fraction_is_exact() {
        let c = Shape::Circle { center: [0.0, 0.0], radius: 1.0 };
        // From (2, 0) towards (0, 0): enters at x = 1, half way.
        let t = entry_fraction(&c, [2.0, 0.0], [0.0, 0.0]).unwrap();
        assert!((t - 0.5).abs() < 1e-15);
        // Diagonal from (1, 1) to (0, 0): enters at distance √2 − 1 of √2.
        let t = entry_fraction(&c, [1.0, 1.0], [0.0, 0.0]).unwrap();
        assert!((t - (1.0 - 1.0 / 2f64.sqrt())).abs() < 1e-15);
        assert!(entry_fraction(&c, [2.0, 2.0], [3.0, 3.0]).is_none());
    }

    #[test]
    fn rectangle_entry_fraction_is_exact() {
        let r = Shape::Rectangle { min: [1.0, 1.0], max: [3.0, 3.0] };
        let t = entry_fraction(&r, [0.0, 2.0], [2.0, 2.0]).unwrap();
        assert!((t - 0.5).abs() < 1e-15);
        assert!(entry_fraction(&r, [0.0, 0.0], [0.5, 0.5]).is_none());
    }

    #[test]
    fn cut_links_join_solid_to_fluid_with_q_in_range() {
        let (nx, ny) = (30, 30);
        let shape = Shape::Circle { center: [15.2, 14.7], radius: 6.3 };
        let mask = solid_mask(nx, ny, std::slice::from_ref(&shape));
        let cut = cut_links(nx, ny, &mask, std::slice::from_ref(&shape));
        assert!(!cut.is_empty());
        for c in &cut {
            assert!(mask[c.solid[1] * nx + c.solid[0]]);
            assert!(!mask[c.receiver[1] * nx + c.receiver[0]]);
            let e = E[c.dir as usize];
            assert_eq!(c.receiver[0] as i32 - c.solid[0] as i32, e[0]);
            assert_eq!(c.receiver[1] as i32 - c.solid[1] as i32, e[1]);
            assert!(c.q > 0.0 && c.q <= 1.0, "q = {}", c.q);
            // The wall point lies on the circle.
            let p = [c.receiver[0] as f64 + 0.5 - c.q * e[0] as f64, c.receiver[1] as f64 + 0.5 - c.q * e[1] as f64];
            let r = ((p[0] - 15.2f64).powi(2) + (p[1] - 14.7f64).powi(2)).sqrt();
            assert!((r - 6.3).abs() < 1e-12);
        }
    }

    #[test]
    fn bfl_weights_sum_to_one() {
        let (nx, ny) = (40, 40);
        let shape = Shape::Circle { center: [20.3, 19.6], radius: 7.7 };
        let mask = solid_mask(nx, ny, std::slice::from_ref(&shape));
        let cut = cut_links(nx, ny, &mask, std::slice::from_ref(&shape));
        let layout = Layout::new(nx, ny);
        for scheme in [Interpolation::Linear, Interpolation::Quadratic] {
            let links = bouzidi_links::<f64>(&layout, &mask, &cut, scheme);
            assert_eq!(links.fallbacks(), 0);
            assert_eq!(links.links.len(), cut.len());
            for l in &links.links {
                let LinkRule::Interpolated { weight, .. } = l.rule else { panic!("not interpolated") };
                assert!((weight.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            }
        }
    }
}
