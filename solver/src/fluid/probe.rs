//! Point probes of nodal fields (pressure, velocity) at arbitrary points, lattice units: node
//! (x, y) has its centre at (x + ½, y + ½).
//!
//! Inside the fluid a probe is bilinear in the four surrounding nodes. Where one of them is not a
//! fluid node (a solid node, the halo, a covered cell), bilinear interpolation would mix in
//! values that mean nothing, so the probe fits a quadratic by least squares through the fluid
//! nodes within [`FIT_RADIUS`] of the point and evaluates it there; for a point on a wall this
//! is a second-order extrapolation from the fluid side.

use super::domain::Fluid;
use crate::lattice::CS2;
use crate::real::Real;

/// Radius (lattice units) of the neighbourhood used by the least-squares fit near walls.
pub const FIT_RADIUS: f64 = 3.0;

/// How a probe obtained its value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeMethod {
    /// Bilinear interpolation in the four surrounding fluid nodes.
    Bilinear,
    /// Least-squares quadratic (or, with too few nodes, linear) fit through nearby fluid nodes.
    Fit,
}

/// The value of a nodal field at `p`. `value(x, y)` returns the field at interior node (x, y),
/// or `None` where the node is not fluid. `None` when no fit is possible (fewer than three
/// fluid nodes near `p`).
pub fn sample(
    nx: usize,
    ny: usize,
    p: [f64; 2],
    value: impl Fn(usize, usize) -> Option<f64>,
) -> Option<(f64, ProbeMethod)> {
    let get = |x: isize, y: isize| -> Option<f64> {
        if x < 0 || y < 0 || x as usize >= nx || y as usize >= ny {
            None
        } else {
            value(x as usize, y as usize)
        }
    };
    let (gx, gy) = (p[0] - 0.5, p[1] - 0.5);
    let (x0, y0) = (gx.floor() as isize, gy.floor() as isize);
    let (tx, ty) = (gx - x0 as f64, gy - y0 as f64);
    if let (Some(a), Some(b), Some(c), Some(d)) = (get(x0, y0), get(x0 + 1, y0), get(x0, y0 + 1), get(x0 + 1, y0 + 1)) {
        let v = (1.0 - ty) * ((1.0 - tx) * a + tx * b) + ty * ((1.0 - tx) * c + tx * d);
        return Some((v, ProbeMethod::Bilinear));
    }
    // Fluid nodes near p, in coordinates relative to p.
    let reach = FIT_RADIUS.ceil() as isize + 1;
    let mut pts = Vec::new();
    for y in y0 - reach..=y0 + reach + 1 {
        for x in x0 - reach..=x0 + reach + 1 {
            let (dx, dy) = (x as f64 + 0.5 - p[0], y as f64 + 0.5 - p[1]);
            if dx * dx + dy * dy > FIT_RADIUS * FIT_RADIUS {
                continue;
            }
            if let Some(v) = get(x, y) {
                pts.push((dx, dy, v));
            }
        }
    }
    let quadratic = |dx: f64, dy: f64| [1.0, dx, dy, dx * dx, dx * dy, dy * dy];
    let linear = |dx: f64, dy: f64| [1.0, dx, dy, 0.0, 0.0, 0.0];
    let fit = |basis: &dyn Fn(f64, f64) -> [f64; 6], m: usize| -> Option<f64> {
        if pts.len() < m + 2 {
            return None;
        }
        let mut a = [[0.0; 6]; 6];
        let mut b = [0.0; 6];
        for &(dx, dy, v) in &pts {
            let phi = basis(dx, dy);
            for r in 0..m {
                b[r] += phi[r] * v;
                for c in 0..m {
                    a[r][c] += phi[r] * phi[c];
                }
            }
        }
        solve(&mut a, &mut b, m).map(|c| c[0])
    };
    fit(&quadratic, 6).or_else(|| fit(&linear, 3)).map(|v| (v, ProbeMethod::Fit))
}

/// Gaussian elimination with partial pivoting on the leading m × m block; `None` if singular.
fn solve(a: &mut [[f64; 6]; 6], b: &mut [f64; 6], m: usize) -> Option<[f64; 6]> {
    let scale = (0..m).map(|r| a[r][r].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    for k in 0..m {
        let piv = (k..m).max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))?;
        if a[piv][k].abs() < 1e-12 * scale {
            return None;
        }
        a.swap(k, piv);
        b.swap(k, piv);
        let pivot = a[k];
        for r in k + 1..m {
            let f = a[r][k] / pivot[k];
            for (x, p) in a[r][k..m].iter_mut().zip(&pivot[k..m]) {
                *x -= f * p;
            }
            b[r] -= f * b[k];
        }
    }
    let mut x = [0.0; 6];
    for k in (0..m).rev() {
        let mut s = b[k];
        for c in k + 1..m {
            s -= a[k][c] * x[c];
        }
        x[k] = s / a[k][k];
    }
    Some(x)
}

/// Pressure p = c_s² (ρ − 1) at `p` (lattice units); `is_fluid(x, y)` says which nodes carry
/// fluid values (e.g. not inside an obstacle).
pub fn pressure<T: Real>(fluid: &Fluid<T>, p: [f64; 2], is_fluid: impl Fn(usize, usize) -> bool) -> Option<f64> {
    let l = fluid.layout();
    sample(l.nx(), l.ny(), p, |x, y| is_fluid(x, y).then(|| CS2 * (fluid.density(x, y) - 1.0))).map(|s| s.0)
}

/// Velocity at `p` (lattice units), each component probed as in [`sample`].
pub fn velocity<T: Real>(fluid: &Fluid<T>, p: [f64; 2], is_fluid: impl Fn(usize, usize) -> bool) -> Option<[f64; 2]> {
    let l = fluid.layout();
    let ux = sample(l.nx(), l.ny(), p, |x, y| is_fluid(x, y).then(|| fluid.velocity(x, y)[0]))?;
    let uy = sample(l.nx(), l.ny(), p, |x, y| is_fluid(x, y).then(|| fluid.velocity(x, y)[1]))?;
    Some([ux.0, uy.0])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(x: f64, y: f64) -> f64 {
        1.0 + 0.3 * x - 0.2 * y + 0.05 * x * x - 0.04 * x * y + 0.02 * y * y
    }

    #[test]
    fn bilinear_is_exact_for_bilinear_fields() {
        let f = |x: usize, y: usize| {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            Some(2.0 + 0.5 * px - 0.25 * py + 0.1 * px * py)
        };
        let (v, m) = sample(10, 10, [3.3, 4.8], f).unwrap();
        assert_eq!(m, ProbeMethod::Bilinear);
        assert!((v - (2.0 + 0.5 * 3.3 - 0.25 * 4.8 + 0.1 * 3.3 * 4.8)).abs() < 1e-13);
    }

    #[test]
    fn near_a_wall_the_fit_reproduces_quadratics() {
        // Nodes with x < 5 are "solid": probing at x = 5 (the wall) must extrapolate.
        let f = |x: usize, y: usize| (x >= 5).then(|| quad(x as f64 + 0.5, y as f64 + 0.5));
        let (v, m) = sample(12, 12, [5.0, 6.0], f).unwrap();
        assert_eq!(m, ProbeMethod::Fit);
        assert!((v - quad(5.0, 6.0)).abs() < 1e-12, "{v} vs {}", quad(5.0, 6.0));
    }
}
