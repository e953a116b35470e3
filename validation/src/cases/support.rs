//! Small tools the cases share: convergence-order fits, error norms, steady-state stepping.

use super::CaseError;
use solver::fluid::{Divergence, Fluid};
use solver::scene::{Limits, Scene};
use solver::simulation::Simulation;
use solver::Real;
use std::path::Path;
use std::time::Instant;

/// Least-squares slope of log(e) against log(h): the observed order p in e ≈ C hᵖ. Returns
/// (p, C). Needs at least two points with positive, finite values.
pub fn fit_order(h: &[f64], e: &[f64]) -> (f64, f64) {
    let pts: Vec<(f64, f64)> = h
        .iter()
        .zip(e)
        .filter(|(h, e)| **h > 0.0 && **e > 0.0 && h.is_finite() && e.is_finite())
        .map(|(h, e)| (h.ln(), e.ln()))
        .collect();
    if pts.len() < 2 {
        return (f64::NAN, f64::NAN);
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let p = sxy / sxx;
    (p, (my - p * mx).exp())
}

/// Relative L2 norm ‖a − b‖ / ‖b‖ over pairs of values.
pub fn relative_l2(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

/// Steps `fluid` in blocks of `block` steps until the relative L2 change of `field` over one
/// block falls below `tol` or `max_steps` is reached. Returns (steps taken, last change,
/// seconds spent stepping).
pub fn run_to_steady<T: Real>(
    fluid: &mut Fluid<T>,
    field: impl Fn(&Fluid<T>) -> Vec<f64>,
    block: u64,
    tol: f64,
    max_steps: u64,
) -> Result<(u64, f64, f64), Divergence> {
    let mut prev = field(fluid);
    let mut taken = 0;
    let mut seconds = 0.0;
    loop {
        let t0 = Instant::now();
        for _ in 0..block {
            fluid.step()?;
        }
        seconds += t0.elapsed().as_secs_f64();
        taken += block;
        let now = field(fluid);
        let change = relative_l2(&now, &prev);
        if change < tol || taken >= max_steps {
            return Ok((taken, change, seconds));
        }
        prev = now;
    }
}

/// Checks a case's scene (a refusal is an internal error of the case) and assembles the
/// `Simulation` that `lbdem run` would run from it.
pub fn simulation(scene: &Scene) -> Result<Simulation<f64>, CaseError> {
    let checked = scene
        .check(&Limits::default())
        .map_err(|e| CaseError::Other(format!("scene `{}` refused: {e}", scene.name)))?;
    Simulation::<f64>::from_scene(&checked).map_err(super::settling::sim_error)
}

/// Writes the scene of one run to `<case dir>/scenes/<scene name>.json`, so that
/// `lbdem run` on it repeats the run.
pub fn save_scene(case_dir: &Path, scene: &Scene) -> Result<(), CaseError> {
    let dir = case_dir.join("scenes");
    std::fs::create_dir_all(&dir)?;
    let text = serde_json::to_string_pretty(scene).map_err(|e| CaseError::Other(e.to_string()))?;
    crate::report::write_atomic(&dir.join(format!("{}.json", scene.name)), text.as_bytes())?;
    Ok(())
}

/// Writes the final state of run `name` to `<case dir>/runs/<name>/state.bin`, the folder a
/// finer run's `initial_state.from_run` names (relative to `scenes/`).
pub fn save_state(case_dir: &Path, name: &str, state: &solver::grid_sequencing::SavedState) -> Result<(), CaseError> {
    let dir = case_dir.join("runs").join(name);
    std::fs::create_dir_all(&dir)?;
    crate::report::write_atomic(&dir.join(solver::grid_sequencing::STATE_FILE), &state.to_bytes())?;
    Ok(())
}

/// As [`save_scene`] to `<case dir>/scenes/<label as a file name>.json`, for cases whose runs
/// share a scene name or are named by a label with spaces and symbols ("τ = 0.52, ME + TRT").
pub fn save_scene_as(case_dir: &Path, label: &str, scene: &Scene) -> Result<(), CaseError> {
    let dir = case_dir.join("scenes");
    std::fs::create_dir_all(&dir)?;
    let text = serde_json::to_string_pretty(scene).map_err(|e| CaseError::Other(e.to_string()))?;
    crate::report::write_atomic(&dir.join(format!("{}.json", file_stem(label))), text.as_bytes())?;
    Ok(())
}

/// `label` as a portable file name: lower-case ASCII letters, digits and dots, τ as "tau", ν as "nu",
/// Δ as "d", every other run of characters one '-'.
pub fn file_stem(label: &str) -> String {
    let mut out = String::new();
    for c in label.replace('τ', "tau").replace('ν', "nu").replace('Δ', "d").chars() {
        if c.is_ascii_alphanumeric() || c == '.' {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') {
            out.push('-');
        }
    }
    out.trim_matches('-').to_string()
}

/// As [`run_to_steady`] for a scene's simulation: steps in blocks of `block` until the relative
/// L2 change of `field` over a block is below `tol` or `max_steps` are taken.
pub fn run_scene_to_steady(
    sim: &mut Simulation<f64>,
    field: impl Fn(&Simulation<f64>) -> Vec<f64>,
    block: u64,
    tol: f64,
    max_steps: u64,
) -> Result<(u64, f64, f64), CaseError> {
    let mut prev = field(sim);
    let (mut taken, mut seconds) = (0, 0.0);
    loop {
        let t0 = Instant::now();
        for _ in 0..block {
            sim.step().map_err(super::settling::sim_error)?;
        }
        seconds += t0.elapsed().as_secs_f64();
        taken += block;
        let now = field(sim);
        let change = relative_l2(&now, &prev);
        if change < tol || taken >= max_steps {
            return Ok((taken, change, seconds));
        }
        prev = now;
    }
}

/// The x-velocity profile along y at column `x` (lattice units).
pub fn profile_ux<T: Real>(fluid: &Fluid<T>, x: usize) -> Vec<f64> {
    (0..fluid.layout().ny()).map(|y| fluid.velocity(x, y)[0]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_fit_recovers_a_power_law() {
        let h = [1.0, 0.5, 0.25, 0.125];
        let e: Vec<f64> = h.iter().map(|h: &f64| 3.0 * h.powf(1.7)).collect();
        let (p, c) = fit_order(&h, &e);
        assert!((p - 1.7).abs() < 1e-12 && (c - 3.0).abs() < 1e-10);
    }

    #[test]
    fn labels_become_portable_file_names() {
        assert_eq!(file_stem("τ = 0.52, ME + TRT"), "tau-0.52-me-trt");
        assert_eq!(file_stem("sedimentation bed, 8 discs"), "sedimentation-bed-8-discs");
        assert_eq!(file_stem("τ = 0.6 (Δx/2)"), "tau-0.6-dx-2");
        assert_eq!(file_stem("ν = 5e-4"), "nu-5e-4");
    }
}
