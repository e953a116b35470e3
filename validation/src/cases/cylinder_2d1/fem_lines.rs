//! The FEM velocity profiles the 2D-1 runs are compared with, and their sample lines.

use super::*;

/// One FEM profile line: u(y) on x = const (m, m/s).
#[derive(Clone, Debug)]
pub struct FemLine {
    pub x: f64,
    pub y: Vec<f64>,
    pub u: Vec<f64>,
}

/// The FEM profiles u(y) on the lines of [`FEM_LINES`], from the offline Taylor–Hood reference
/// (`reference-data/fem/schaefer_turek_2d1.json`).
pub fn fem_profiles() -> Result<Vec<FemLine>, String> {
    let fem = load_schaefer_turek(&reference_dir()).map_err(|e| format!("reference missing: {e}"))?;
    let mut out = Vec::new();
    for name in FEM_LINES {
        let p = fem.profiles.get(name).ok_or_else(|| format!("FEM reference has no profile {name}"))?;
        let (Coordinate::Fixed(x), Coordinate::Samples(y)) = (&p.x, &p.y) else {
            return Err(format!("FEM profile {name} is not a vertical line"));
        };
        out.push(FemLine { x: *x, y: y.clone(), u: p.u.clone() });
    }
    Ok(out)
}

/// The profile lines to sample when the FEM file is missing: the same lines, 81 points each,
/// outside the cylinder.
pub(super) fn default_lines() -> Vec<(f64, Vec<f64>)> {
    [0.15, 0.25, 0.3, 0.5, 1.0]
        .iter()
        .map(|&x| {
            let ys = (0..81)
                .map(|k| HEIGHT * k as f64 / 80.0)
                .filter(|&y| ((x - 0.2f64).powi(2) + (y - 0.2f64).powi(2)).sqrt() >= 0.5 * DIAMETER - 1e-12)
                .collect();
            (x, ys)
        })
        .collect()
}
