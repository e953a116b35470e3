//! Steady-state acceleration and its stop rule (the scene's `steady` section): selective
//! frequency damping (Åkervik, Brandt, Henningson, Hœpffner, Marxen & Schlatter 2006, Phys.
//! Fluids 18, 068102) of the post-collision populations, and a run that ends once the drag
//! on the first obstacle has stopped changing.

use crate::lattice::CS2;
use crate::real::Real;
use crate::scene::SceneError;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

fn default_fraction() -> f64 {
    0.1
}
fn default_check_every() -> f64 {
    0.05
}
fn default_true() -> bool {
    true
}
fn default_apply_every() -> u64 {
    8
}

/// The scene's `steady` section (SI seconds).
///
/// With `damping`, f ← f − χ (f − f̄) after every collision, f̄ a running low-pass filter of
/// f of width Δ, f̄ ← f̄ + (f − f̄)/Δ. At a steady state f = f̄ and the term vanishes, so the
/// steady solution is the undamped scheme's own; on the way there every oscillation faster
/// than 1/Δ is damped — in a channel the acoustic quarter-wave mode between a velocity inlet
/// and a pressure outlet, which viscosity alone damps only slowly.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SteadySpec {
    /// Apply selective frequency damping (default true).
    #[serde(default = "default_true")]
    pub damping: bool,
    /// Filter width Δ (s). By default a third of the frequency of the channel's acoustic
    /// quarter-wave mode, Δ = 3P/2π with P = 4 n_x Δt / c_s.
    #[serde(default)]
    pub filter_width: Option<f64>,
    /// Damping gain χ (1/s); 1/Δ by default (χΔ = 1, the fastest of χΔ ∈ {¼, ½, 1, 2, 4}
    /// measured on the Schäfer–Turek channel at 10 and 20 cells per diameter).
    #[serde(default)]
    pub gain: Option<f64>,
    /// The damping is applied every this many steps with χ and 1/Δ multiplied by it (less
    /// memory traffic; harmless while Δ spans many more steps).
    #[serde(default = "default_apply_every")]
    pub apply_every: u64,
    /// Stop once (max − min)/|mean| of the first obstacle's drag over the last `fraction` of
    /// the steps is below `tol`; without it the run lasts its `duration` (the time limit).
    #[serde(default)]
    pub tol: Option<f64>,
    /// Fraction of the steps run so far that the spread is taken over, in (0, 1].
    #[serde(default = "default_fraction")]
    pub fraction: f64,
    /// No stop before this time (s).
    #[serde(default)]
    pub min_time: f64,
    /// The stop rule is evaluated every this many seconds.
    #[serde(default = "default_check_every")]
    pub check_every: f64,
}

impl SteadySpec {
    /// Refuses values the filter or the stop rule cannot use; `duration` is the scene's.
    pub fn check(&self, duration: f64, obstacles: usize) -> Result<(), SceneError> {
        let positive = |name: &str, v: Option<f64>| match v {
            Some(x) if !(x.is_finite() && x > 0.0) => {
                Err(SceneError::new(format!("steady.{name}"), format!("must be > 0 and finite (got {x})")))
            }
            _ => Ok(()),
        };
        positive("filter_width", self.filter_width)?;
        positive("gain", self.gain)?;
        positive("tol", self.tol)?;
        positive("check_every", Some(self.check_every))?;
        if !(1..=1_000_000).contains(&self.apply_every) {
            return Err(SceneError::new(
                "steady.apply_every",
                format!("must be an integer in [1, 1000000] (got {})", self.apply_every),
            ));
        }
        if !(self.fraction > 0.0 && self.fraction <= 1.0) {
            return Err(SceneError::new("steady.fraction", format!("must be in (0, 1] (got {})", self.fraction)));
        }
        if !(self.min_time.is_finite() && (0.0..=duration).contains(&self.min_time)) {
            return Err(SceneError::new(
                "steady.min_time",
                format!("must be in [0, duration = {duration}] s (got {})", self.min_time),
            ));
        }
        if self.tol.is_some() && obstacles == 0 {
            return Err(SceneError::new("steady.tol", "the stop rule watches the drag on `obstacles[0]`: add one"));
        }
        if !self.damping && self.tol.is_none() {
            return Err(SceneError::new("steady", "asks for neither `damping` nor a stop rule (`tol`)"));
        }
        Ok(())
    }
}

/// The running state of the filter and the stop rule: everything a checkpoint must keep to
/// continue a steady run exactly (lattice units; the filtered populations in the buffer
/// layout of the fluid).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SteadyState<T> {
    /// The low-pass filtered populations f̄ (empty without damping).
    pub filtered: Vec<T>,
    /// χ and 1/Δ per application (already multiplied by `apply_every`).
    pub chi: T,
    pub inv_delta: T,
    pub apply_every: u64,
    /// Steps damped so far (the filter is applied when this is a multiple of `apply_every`).
    pub count: u64,
    /// The watched drag coefficient (or force, lattice units, without scales) after each step.
    pub history: Vec<f64>,
    /// Stop rule: tolerance, fraction, earliest time (s), step stride.
    pub tol: Option<f64>,
    pub fraction: f64,
    pub min_time: f64,
    pub check_every: u64,
}

impl<T: Real> SteadyState<T> {
    /// The state of `spec` on a lattice `nx` wide with time step `dt` (s), starting from the
    /// populations `f`.
    pub fn new(spec: &SteadySpec, nx: usize, dt: f64, f: &[T]) -> Self {
        // The same operations as the period in seconds divided by Δt.
        let period = 4.0 * nx as f64 / CS2.sqrt() * dt / dt;
        let delta = spec.filter_width.map(|w| w / dt).unwrap_or(3.0 * period / (2.0 * PI));
        let chi = spec.gain.map(|g| g * dt).unwrap_or(1.0 / delta);
        let k = spec.apply_every.max(1) as f64;
        Self {
            filtered: if spec.damping { f.to_vec() } else { Vec::new() },
            chi: T::from_f64(chi * k),
            inv_delta: T::from_f64(k / delta),
            apply_every: spec.apply_every.max(1),
            count: 0,
            history: Vec::new(),
            tol: spec.tol,
            fraction: spec.fraction,
            min_time: spec.min_time,
            check_every: ((spec.check_every / dt).round() as u64).max(1),
        }
    }

    /// Damps a whole post-collision buffer (halo and padding included: they are refilled or
    /// never read), every `apply_every` steps.
    pub fn apply(&mut self, f: &mut [T]) {
        use rayon::prelude::*;
        if self.filtered.is_empty() {
            return;
        }
        self.count += 1;
        if !self.count.is_multiple_of(self.apply_every) {
            return;
        }
        let (chi, inv) = (self.chi, self.inv_delta);
        f.par_chunks_mut(1 << 14).zip(self.filtered.par_chunks_mut(1 << 14)).for_each(|(fc, gc)| {
            for (x, g) in fc.iter_mut().zip(gc.iter_mut()) {
                let v = *x - chi * (*x - *g);
                *g += (v - *g) * inv;
                *x = v;
            }
        });
    }

    /// Whether the stop rule holds after `steps` steps of `dt` seconds.
    pub fn reached(&self, steps: u64, dt: f64) -> bool {
        match self.tol {
            Some(tol) => {
                steps.is_multiple_of(self.check_every)
                    && steps as f64 * dt >= self.min_time
                    && tail_spread(&self.history, self.fraction) < tol
            }
            None => false,
        }
    }
}

/// The relative spread (max − min)/|mean| of the last `fraction` of `v` (NaN when empty).
pub fn tail_spread(v: &[f64], fraction: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let start = ((1.0 - fraction) * v.len() as f64).floor() as usize;
    let tail = &v[start.min(v.len() - 1)..];
    if tail.len() < 2 {
        // One sample has no spread to measure: not a sign of a steady state.
        return f64::NAN;
    }
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for &x in tail {
        lo = lo.min(x);
        hi = hi.max(x);
        sum += x;
    }
    (hi - lo) / (sum / tail.len() as f64).abs()
}
