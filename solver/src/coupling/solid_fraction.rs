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
    let x0 = (min[0] - center[0]).max(-r);
    let x1 = (max[0] - center[0]).min(r);
    let y0 = min[1] - center[1];
    let y1 = max[1] - center[1];
    if x0 >= x1 || y0 >= y1 || y0 >= r || y1 <= -r {
        return 0.0;
    }
    // Breakpoints inside (x0, x1), sorted.
    let mut pts = [0.0f64; 6];
    let mut n = 0;
    pts[n] = x0;
    n += 1;
    for y in [y0, y1] {
        if y.abs() < r {
            let s = (r * r - y * y).sqrt();
            for p in [-s, s] {
                if p > x0 && p < x1 {
                    pts[n] = p;
                    n += 1;
                }
            }
        }
    }
    pts[n] = x1;
    n += 1;
    let pts = &mut pts[..n];
    pts.sort_by(|a, b| a.total_cmp(b));
    let mut area = 0.0;
    // P at the last breakpoint it was computed for: the next segment starts there.
    let mut last: Option<(f64, f64)> = None;
    let mut p = |x: f64| match last {
        Some((at, v)) if at.to_bits() == x.to_bits() => v,
        _ => {
            let v = primitive(x, r);
            last = Some((x, v));
            v
        }
    };
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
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
        let pa = p(a);
        let circle = p(b) - pa;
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
    let (dx0, dx1) = (x - center[0], x + 1.0 - center[0]);
    let (dy0, dy1) = (y - center[1], y + 1.0 - center[1]);
    // Farthest corner inside: full cell.
    let fx = dx0.abs().max(dx1.abs());
    let fy = dy0.abs().max(dy1.abs());
    if fx * fx + fy * fy <= r * r {
        return 1.0;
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
    if nx * nx + ny * ny >= r * r {
        return 0.0;
    }
    disc_rectangle_area(center, r, [x, y], [x + 1.0, y + 1.0]).clamp(0.0, 1.0)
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
}
