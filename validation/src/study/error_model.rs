//! The error model of the accuracy study: e ≈ a·Δxᵖ + b·Ma², fitted per family by least squares.
//!
//! Δx is the lattice spacing in units of the case's length (1/N), Ma the lattice Mach number
//! u/c_s of the run. For a fixed exponent p the model is linear in (a, b); the relative residual
//! Σ ((a·Δxᵖ + b·Ma²)/e − 1)² is minimised with a column-pivoted QR (faer), so that errors
//! spanning several decades weigh alike, under a, b ≥ 0 (both terms are error magnitudes). The
//! exponent is then found by a scan over p ∈ [0.25, 5] refined by golden-section search on that
//! residual.
//!
//! The model adds magnitudes; a measured error is the magnitude of a signed sum, and where the
//! spatial and compressibility errors have opposite signs they cancel (the error falls, then
//! rises with N). The residual reports how far the model is from the data; a large one says
//! the family has such a cancellation, not that the fit failed.

use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use serde::Serialize;

/// One measured point of a family.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ModelPoint {
    /// Lattice spacing in units of the case's length (1/N).
    pub dx: f64,
    /// Lattice Mach number u/c_s.
    pub mach: f64,
    /// Relative error against the reference.
    pub error: f64,
}

/// The fitted model and how well it fits.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ErrorModel {
    /// Observed order in Δx.
    pub p: f64,
    /// Coefficient of Δxᵖ.
    pub a: f64,
    /// Coefficient of Ma².
    pub b: f64,
    /// Root-mean-square relative residual, √(mean ((model − e)/e)²).
    pub residual: f64,
    /// Points used.
    pub points: usize,
}

impl ErrorModel {
    /// The model's error at (Δx, Ma).
    pub fn predict(&self, dx: f64, mach: f64) -> f64 {
        self.a * dx.powf(self.p) + self.b * mach * mach
    }
}

/// (a, b, residual) of the weighted linear fit at exponent `p`, with a, b ≥ 0: the
/// unconstrained least-squares solution (column-pivoted QR) when both coefficients come out
/// non-negative, otherwise the better of the two one-term fits (the active-set solution of
/// the two-variable non-negative problem).
fn linear_fit(points: &[ModelPoint], p: f64) -> Option<(f64, f64, f64)> {
    let m = points.len();
    let cols = |q: &ModelPoint| [q.dx.powf(p) / q.error, q.mach * q.mach / q.error];
    let residual = |ca: f64, cb: f64| {
        let ss: f64 = points
            .iter()
            .map(|q| {
                let c = cols(q);
                let r = ca * c[0] + cb * c[1] - 1.0;
                r * r
            })
            .sum();
        (ss / m as f64).sqrt()
    };
    let a = Mat::<f64>::from_fn(m, 2, |i, j| cols(&points[i])[j]);
    let rhs = Mat::<f64>::from_fn(m, 1, |_, _| 1.0);
    let x = a.col_piv_qr().solve_lstsq(&rhs);
    let (ca, cb) = (x[(0, 0)], x[(1, 0)]);
    if ca.is_finite() && cb.is_finite() && ca >= 0.0 && cb >= 0.0 {
        return Some((ca, cb, residual(ca, cb)));
    }
    // One term only: c = Σ x_i / Σ x_i² (the minimiser of Σ (c x_i − 1)², positive).
    let single = |j: usize| {
        let (sx, sxx) = points.iter().fold((0.0, 0.0), |(s, ss), q| {
            let v = cols(q)[j];
            (s + v, ss + v * v)
        });
        if sxx > 0.0 {
            sx / sxx
        } else {
            0.0
        }
    };
    let (a_only, b_only) = (single(0), single(1));
    let (ra, rb) = (residual(a_only, 0.0), residual(0.0, b_only));
    let best = if ra <= rb { (a_only, 0.0, ra) } else { (0.0, b_only, rb) };
    best.2.is_finite().then_some(best)
}

/// The exponents p the fit searches.
pub const P_RANGE: [f64; 2] = [0.25, 5.0];

/// Fits e = a·Δxᵖ + b·Ma² to `points` (those with positive, finite Δx, Ma and e). Needs at
/// least three points and two distinct Δx; `None` otherwise.
pub fn fit(points: &[ModelPoint]) -> Option<ErrorModel> {
    let pts: Vec<ModelPoint> = points
        .iter()
        .copied()
        .filter(|q| {
            q.dx > 0.0 && q.dx.is_finite() && q.mach > 0.0 && q.mach.is_finite() && q.error > 0.0 && q.error.is_finite()
        })
        .collect();
    let distinct_dx = {
        let mut d: Vec<f64> = pts.iter().map(|q| q.dx).collect();
        d.sort_by(f64::total_cmp);
        d.dedup_by(|a, b| ((*a - *b) / *b).abs() < 1e-12);
        d.len()
    };
    if pts.len() < 3 || distinct_dx < 2 {
        return None;
    }
    let resid = |p: f64| linear_fit(&pts, p).map(|r| r.2).unwrap_or(f64::INFINITY);
    // Coarse scan, then golden-section search around the best exponent.
    let (lo, hi, steps) = (P_RANGE[0], P_RANGE[1], 96);
    let h = (hi - lo) / steps as f64;
    let best = (0..=steps).map(|k| lo + h * k as f64).min_by(|x, y| resid(*x).total_cmp(&resid(*y))).unwrap_or(2.0);
    let (mut a, mut b) = ((best - h).max(lo), (best + h).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (resid(c), resid(d));
    for _ in 0..60 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = resid(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = resid(d);
        }
    }
    let p = 0.5 * (a + b);
    let (ca, cb, r) = linear_fit(&pts, p)?;
    // Without the Δx term the exponent means nothing.
    let p = if ca > 0.0 { p } else { f64::NAN };
    Some(ErrorModel { p, a: ca, b: cb, residual: r, points: pts.len() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_model() {
        let mut pts = Vec::new();
        for n in [16.0, 32.0, 64.0, 128.0] {
            for ma in [0.05, 0.1, 0.2] {
                let dx = 1.0 / n;
                pts.push(ModelPoint { dx, mach: ma, error: 3.0 * dx * dx + 0.02 * ma * ma });
            }
        }
        let m = fit(&pts).expect("fits");
        assert!((m.p - 2.0).abs() < 1e-6, "{m:?}");
        assert!((m.a - 3.0).abs() < 1e-4 && (m.b - 0.02).abs() < 1e-6, "{m:?}");
        assert!(m.residual < 1e-8);
    }

    #[test]
    fn too_few_points_give_none() {
        let pts = [ModelPoint { dx: 0.1, mach: 0.1, error: 0.01 }, ModelPoint { dx: 0.05, mach: 0.1, error: 0.003 }];
        assert!(fit(&pts).is_none());
    }
}
