//! The solid area fraction ε of a lattice cell: the exact area of a disc inside an
//! axis-aligned square, in closed form.
//!
//! The area of the disc x² + y² ≤ r² inside [x₀, x₁] × [y₀, y₁] (coordinates relative to the
//! centre) is ∫ len(x) dx with len(x) = min(y₁, h(x)) − max(y₀, −h(x)), h = √(r² − x²). The
//! integrand changes form only where h(x) = ±y₀ or ±y₁, i.e. at x = ±√(r² − y²); between those
//! breakpoints each bound is either a constant or ±h, whose primitive is
//! P(x) = ½ [x √(r² − x²) + r² asin(x/r)]. So the area is a short sum of exact terms, checked
//! in the tests against adaptive sub-sampling.
//!
//! Lattice units: node (i, j) owns the unit cell [i, i + 1] × [j, j + 1] centred on its node
//! (i + ½, j + ½).

/// Primitive of √(r² − x²), with x clamped to [−r, r].
#[inline]
fn primitive(x: f64, r: f64) -> f64 {
    let x = x.clamp(-r, r);
    0.5 * (x * (r * r - x * x).max(0.0).sqrt() + r * r * (x / r).clamp(-1.0, 1.0).asin())
}

/// Exact area of the disc of radius `r` centred at `center` inside the rectangle
/// [`min`, `max`] (any consistent length unit).
pub fn disc_rectangle_area(center: [f64; 2], r: f64, min: [f64; 2], max: [f64; 2]) -> f64 {
    if r.is_nan() || r <= 0.0 {
        return 0.0;
    }
    let Some(([x0, x1], [y0, y1])) = overlap(center, r, min, max) else {
        return 0.0;
    };
    // P only at crossings inside (x0, x1): `breakpoints` drops the others.
    let p_inside = |q: f64| if q > x0 && q < x1 { primitive(q, r) } else { f64::NAN };
    let crossing = |y: f64| {
        (y.abs() < r).then(|| {
            let s = (r * r - y * y).sqrt();
            [s, p_inside(-s), p_inside(s)]
        })
    };
    let ends = [(x0, primitive(x0, r)), (x1, primitive(x1, r))];
    area_between(ends, [y0, y1], [crossing(y0), crossing(y1)], r)
}

/// The rectangle [`min`, `max`] relative to the centre, x clamped to [−r, r]: ([x0, x1],
/// [y0, y1]), or `None` where it does not overlap the disc's extent.
#[inline(always)]
fn overlap(center: [f64; 2], r: f64, min: [f64; 2], max: [f64; 2]) -> Option<([f64; 2], [f64; 2])> {
    let x0 = (min[0] - center[0]).max(-r);
    let x1 = (max[0] - center[0]).min(r);
    let y0 = min[1] - center[1];
    let y1 = max[1] - center[1];
    (!(x0 >= x1 || y0 >= y1 || y0 >= r || y1 <= -r)).then_some(([x0, x1], [y0, y1]))
}

/// A crossing of a cell edge with the circle: s = √(r² − y²), P(−s), P(s).
type Crossing = [f64; 3];

/// The area of the disc inside [x0, x1] × [y0, y1] (relative to its centre, x clamped to
/// [−r, r], a non-empty overlap) from x0 and x1 with their primitives P and the crossings of
/// the two edges (`None` where |y| ≥ r).
#[inline(always)]
fn area_between(
    [(x0, p0), (x1, p1)]: [(f64, f64); 2],
    [y0, y1]: [f64; 2],
    crossings: [Option<Crossing>; 2],
    r: f64,
) -> f64 {
    let (pts, ps, n) = breakpoints([(x0, p0), (x1, p1)], crossings);
    let mut area = 0.0;
    for k in 0..n - 1 {
        let (a, b) = (pts[k], pts[k + 1]);
        if b <= a {
            continue;
        }
        let m = 0.5 * (a + b);
        let h = (r * r - m * m).max(0.0).sqrt();
        let upper_is_circle = h < y1;
        let lower_is_circle = -h > y0;
        let upper = if upper_is_circle { h } else { y1 };
        let lower = if lower_is_circle { -h } else { y0 };
        if upper <= lower {
            continue;
        }
        let circle = ps[k + 1] - ps[k];
        let top = if upper_is_circle { circle } else { y1 * (b - a) };
        let bottom = if lower_is_circle { -circle } else { y0 * (b - a) };
        area += top - bottom;
    }
    area.max(0.0)
}

/// Solid fraction ε ∈ [0, 1] of the unit cell [x, x + 1] × [y, y + 1] covered by the disc of
/// radius `r` centred at `center` (lattice units). Cells wholly inside or outside skip the
/// integral.
#[inline]
pub fn cell_fraction(center: [f64; 2], r: f64, x: f64, y: f64) -> f64 {
    whole_or_empty(center, r, x, y)
        .unwrap_or_else(|| disc_rectangle_area(center, r, [x, y], [x + 1.0, y + 1.0]).clamp(0.0, 1.0))
}

/// x0, the crossings ±s of the two edges that lie strictly inside (x0, x1), and x1, in the order
/// of `f64::total_cmp` (−s before s for each s ≥ 0, the larger s outermost), without a sort;
/// with their primitives P, and how many there are.
#[inline(always)]
fn breakpoints([(x0, p0), (x1, p1)]: [(f64, f64); 2], crossings: [Option<Crossing>; 2]) -> ([f64; 6], [f64; 6], usize) {
    let (small, large) = match crossings {
        [Some(a), Some(b)] => {
            if a[0] <= b[0] {
                (Some(a), Some(b))
            } else {
                (Some(b), Some(a))
            }
        }
        [a, b] => (None, a.or(b)),
    };
    let (mut pts, mut ps) = ([0.0f64; 6], [0.0f64; 6]);
    (pts[0], ps[0]) = (x0, p0);
    let mut n = 1;
    let inner = [
        large.map(|c| (-c[0], c[1])),
        small.map(|c| (-c[0], c[1])),
        small.map(|c| (c[0], c[2])),
        large.map(|c| (c[0], c[2])),
    ];
    for (q, pq) in inner.into_iter().flatten() {
        if q > x0 && q < x1 {
            (pts[n], ps[n]) = (q, pq);
            n += 1;
        }
    }
    (pts[n], ps[n]) = (x1, p1);
    (pts, ps, n + 1)
}

/// 1 for a cell wholly inside the disc, 0 for one wholly outside, `None` for a rim cell.
#[inline(always)]
fn whole_or_empty(center: [f64; 2], r: f64, x: f64, y: f64) -> Option<f64> {
    let (dx0, dx1) = (x - center[0], x + 1.0 - center[0]);
    let (dy0, dy1) = (y - center[1], y + 1.0 - center[1]);
    // Farthest corner inside: full cell.
    let fx = dx0.abs().max(dx1.abs());
    let fy = dy0.abs().max(dy1.abs());
    if fx * fx + fy * fy <= r * r {
        return Some(1.0);
    }
    // Nearest point outside: empty cell.
    let nx = if dx0 > 0.0 {
        dx0
    } else if dx1 < 0.0 {
        -dx1
    } else {
        0.0
    };
    let ny = if dy0 > 0.0 {
        dy0
    } else if dy1 < 0.0 {
        -dy1
    } else {
        0.0
    };
    (nx * nx + ny * ny >= r * r).then_some(0.0)
}

/// Edges [`CellEdges`] holds per direction: boxes of up to 47 cells a side (discs of radius up
/// to about 23 lattice units); larger discs compute each rim cell alone, with the same bits.
const EDGES: usize = 48;

/// What the rim cells of one disc's bounding box share: P at each column edge (clamped to
/// [−r, r] from either side) and, for each row edge y, the crossings ±√(r² − y²) with the
/// circle and their P. Computed once per disc rather than once per cell meeting them (a rim
/// cell needs three or four values of P, a disc has about as many edges as rim cells), from the
/// same arguments as [`disc_rectangle_area`], so [`fraction`](Self::fraction) has the bits of
/// [`cell_fraction`].
pub(crate) struct CellEdges {
    center: [f64; 2],
    r: f64,
    /// The box's first column and row.
    i0: i64,
    j0: i64,
    /// P((i − c_x) max −r) and P((i − c_x) min r) at column edges i0, i0 + 1, …
    cols: [[f64; 2]; EDGES],
    /// (s, P(−s), P(s)) at row edges j0, j0 + 1, … that cross the circle.
    rows: [Option<Crossing>; EDGES],
}

impl CellEdges {
    /// The edges of the cells [i0, i1] × [j0, j1] (inclusive) for a disc of radius `r` > 0;
    /// `None` for a larger box or a radius that is not positive.
    pub(crate) fn new(center: [f64; 2], r: f64, [i0, i1]: [i64; 2], [j0, j1]: [i64; 2]) -> Option<Self> {
        let fits = |a: i64, b: i64| b >= a && b - a + 2 <= EDGES as i64;
        if r.is_nan() || r <= 0.0 || !fits(i0, i1) || !fits(j0, j1) {
            return None;
        }
        let mut e = CellEdges { center, r, i0, j0, cols: [[0.0; 2]; EDGES], rows: [None; EDGES] };
        for (k, col) in e.cols.iter_mut().take((i1 - i0 + 2) as usize).enumerate() {
            let b = (i0 + k as i64) as f64 - center[0];
            let (lo, hi) = (b.max(-r), b.min(r));
            let p = primitive(lo, r);
            *col = [p, if hi.to_bits() == lo.to_bits() { p } else { primitive(hi, r) }];
        }
        for (k, row) in e.rows.iter_mut().take((j1 - j0 + 2) as usize).enumerate() {
            let y = (j0 + k as i64) as f64 - center[1];
            if y.abs() < r {
                let s = (r * r - y * y).sqrt();
                *row = Some([s, primitive(-s, r), primitive(s, r)]);
            }
        }
        Some(e)
    }

    /// [`cell_fraction`] of cell (i, j) of the box, bitwise.
    #[inline]
    pub(crate) fn fraction(&self, i: i64, j: i64) -> f64 {
        let r = self.r;
        let (x, y) = (i as f64, j as f64);
        if let Some(v) = whole_or_empty(self.center, r, x, y) {
            return v;
        }
        // As `disc_rectangle_area(center, r, [x, y], [x + 1, y + 1])`.
        let Some(([x0, x1], ys)) = overlap(self.center, r, [x, y], [x + 1.0, y + 1.0]) else {
            return 0.0;
        };
        let (ci, rj) = ((i - self.i0) as usize, (j - self.j0) as usize);
        let ends = [(x0, self.cols[ci][0]), (x1, self.cols[ci + 1][1])];
        area_between(ends, ys, [self.rows[rj], self.rows[rj + 1]], r).clamp(0.0, 1.0)
    }
}

/// Area of the disc inside the square [x, x + size]² estimated by adaptive sub-sampling:
/// squares wholly inside or outside count exactly, the others are split in four down to
/// `depth` levels, where the centre point decides. For checking [`disc_rectangle_area`].
pub fn sampled_square_area(center: [f64; 2], r: f64, x: f64, y: f64, size: f64, depth: u32) -> f64 {
    let (dx0, dx1) = (x - center[0], x + size - center[0]);
    let (dy0, dy1) = (y - center[1], y + size - center[1]);
    let fx = dx0.abs().max(dx1.abs());
    let fy = dy0.abs().max(dy1.abs());
    if fx * fx + fy * fy <= r * r {
        return size * size;
    }
    let nx = if dx0 > 0.0 {
        dx0
    } else if dx1 < 0.0 {
        -dx1
    } else {
        0.0
    };
    let ny = if dy0 > 0.0 {
        dy0
    } else if dy1 < 0.0 {
        -dy1
    } else {
        0.0
    };
    if nx * nx + ny * ny >= r * r {
        return 0.0;
    }
    if depth == 0 {
        let (cx, cy) = (0.5 * (dx0 + dx1), 0.5 * (dy0 + dy1));
        return if cx * cx + cy * cy <= r * r { size * size } else { 0.0 };
    }
    let h = 0.5 * size;
    sampled_square_area(center, r, x, y, h, depth - 1)
        + sampled_square_area(center, r, x + h, y, h, depth - 1)
        + sampled_square_area(center, r, x, y + h, h, depth - 1)
        + sampled_square_area(center, r, x + h, y + h, h, depth - 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn whole_disc_inside_a_large_rectangle() {
        let a = disc_rectangle_area([0.3, -0.2], 2.5, [-10.0, -10.0], [10.0, 10.0]);
        assert!((a - PI * 6.25).abs() < 1e-12);
    }

    #[test]
    fn half_and_quarter_discs() {
        let r = 3.0;
        let half = disc_rectangle_area([0.0, 0.0], r, [-5.0, 0.0], [5.0, 5.0]);
        assert!((half - 0.5 * PI * r * r).abs() < 1e-12);
        let quarter = disc_rectangle_area([0.0, 0.0], r, [0.0, 0.0], [5.0, 5.0]);
        assert!((quarter - 0.25 * PI * r * r).abs() < 1e-12);
    }

    #[test]
    fn cells_agree_with_adaptive_sub_sampling() {
        // Centre-point errors of the ~2·10⁴ finest boundary squares (2⁻¹⁴ wide) largely cancel: ~1e-7.
        let mut worst: f64 = 0.0;
        for (cx, cy, r) in [(0.37, 0.81, 0.6), (2.13, -1.4, 3.3), (0.5, 0.5, 0.2), (-0.9, 0.1, 1.7)] {
            for j in -5..5 {
                for i in -5..5 {
                    let exact = cell_fraction([cx, cy], r, i as f64, j as f64);
                    let sampled = sampled_square_area([cx, cy], r, i as f64, j as f64, 1.0, 14);
                    worst = worst.max((exact - sampled).abs());
                }
            }
        }
        assert!(worst < 1e-6, "worst difference {worst}");
    }

    #[test]
    fn cached_edges_give_the_bits_of_each_cell_alone() {
        // Centres on and off the lattice's lines, radii below a cell and up to the cache's limit.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut discs = vec![([5.0, 7.0], 3.0), ([5.5, 7.5], 0.5), ([0.0, 0.0], 2.0), ([3.25, -1.75], 0.25)];
        for _ in 0..200 {
            discs.push(([40.0 * uniform() - 20.0, 40.0 * uniform() - 20.0], 0.1 + 22.0 * uniform()));
        }
        let mut rims = 0;
        for (c, r) in discs {
            let (i0, i1) = ((c[0] - r).floor() as i64, (c[0] + r).floor() as i64);
            let (j0, j1) = ((c[1] - r).floor() as i64, (c[1] + r).floor() as i64);
            let edges = CellEdges::new(c, r, [i0, i1], [j0, j1]).expect("a box within the cache");
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let alone = cell_fraction(c, r, i as f64, j as f64);
                    assert_eq!(edges.fraction(i, j).to_bits(), alone.to_bits(), "disc {c:?} r {r}, cell ({i}, {j})");
                    rims += usize::from(alone > 0.0 && alone < 1.0);
                }
            }
        }
        assert!(rims > 10_000, "{rims} rim cells");
        assert!(CellEdges::new([0.0; 2], 30.0, [-30, 29], [-30, 29]).is_none(), "a box beyond the cache");
    }

    #[test]
    fn breakpoints_come_in_the_order_of_a_sort() {
        let v = [-2.5, -1.0, -0.3, -0.0, 0.0, 0.3, 1.0, 2.5];
        // A stand-in for P, to check that each point keeps its own.
        let tag = |q: f64| 3.0 * q + 0.5;
        let crossings = [None, Some(0.0), Some(0.3), Some(1.0), Some(2.5)];
        for &x0 in &v {
            for &x1 in &v {
                for a in crossings {
                    for b in crossings {
                        let c = [a, b].map(|s| s.map(|s: f64| [s, tag(-s), tag(s)]));
                        let (pts, ps, n) = breakpoints([(x0, tag(x0)), (x1, tag(x1))], c);
                        let mut sorted = vec![];
                        for s in [a, b].into_iter().flatten() {
                            sorted.extend([-s, s].into_iter().filter(|&q| q > x0 && q < x1));
                        }
                        sorted.sort_by(|p, q| p.total_cmp(q));
                        // x0 first and x1 last whatever their values, as the area's segments take them.
                        let inner: Vec<u64> = sorted.iter().map(|q| q.to_bits()).collect();
                        let got: Vec<u64> = pts[1..n - 1].iter().map(|q| q.to_bits()).collect();
                        assert_eq!(got, inner, "x0 {x0} x1 {x1} crossings {a:?} {b:?}");
                        assert_eq!((pts[0].to_bits(), pts[n - 1].to_bits()), (x0.to_bits(), x1.to_bits()));
                        assert!((0..n).all(|k| ps[k].to_bits() == tag(pts[k]).to_bits()), "P follows its point");
                    }
                }
            }
        }
    }
}
