//! Time-dependent amplitudes: the factor a velocity side or the body force is multiplied by at
//! simulated time t (SI seconds). The factor is evaluated at the start of every fluid step.

use crate::scene::SceneError;
use serde::{Deserialize, Serialize};

/// How an amplitude varies in time (t in seconds; the factor is dimensionless).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeProfile {
    /// sin²(π t / 2 `duration`) up to `duration`, then 1: a start without an impulse.
    Ramp { duration: f64 },
    /// `mean` + `amplitude` · sin(2π t / `period` + `phase`), phase in radians (π/2 for a
    /// cosine).
    Sin {
        amplitude: f64,
        period: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        mean: f64,
    },
    /// (t, factor) pairs, times strictly increasing, interpolated linearly; the first and last
    /// factors hold before and after the table.
    Table { points: Vec<[f64; 2]> },
}

impl TimeProfile {
    /// The factor at time `t` (s).
    pub fn factor(&self, t: f64) -> f64 {
        match self {
            TimeProfile::Ramp { duration } => {
                let s = (0.5 * std::f64::consts::PI * (t / duration).min(1.0)).sin();
                s * s
            }
            TimeProfile::Sin { amplitude, period, phase, mean } => {
                mean + amplitude * (2.0 * std::f64::consts::PI * t / period + phase).sin()
            }
            TimeProfile::Table { points } => {
                let k = points.partition_point(|p| p[0] <= t);
                match k {
                    0 => points[0][1],
                    k if k == points.len() => points[k - 1][1],
                    k => {
                        let ([t0, f0], [t1, f1]) = (points[k - 1], points[k]);
                        f0 + (f1 - f0) * (t - t0) / (t1 - t0)
                    }
                }
            }
        }
    }

    /// The largest |factor| the profile reaches (for the Mach number check).
    pub fn max_abs(&self) -> f64 {
        match self {
            TimeProfile::Ramp { .. } => 1.0,
            TimeProfile::Sin { amplitude, mean, .. } => mean.abs() + amplitude.abs(),
            TimeProfile::Table { points } => points.iter().map(|p| p[1].abs()).fold(0.0, f64::max),
        }
    }

    /// Refuses a profile whose numbers cannot be evaluated; `field` names it in the error.
    pub fn check(&self, field: &str) -> Result<(), SceneError> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(SceneError::new(format!("{field}.{name}"), format!("must be finite (got {v})")))
            }
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(SceneError::new(format!("{field}.{name}"), format!("must be > 0 and finite (got {v})")))
            }
        };
        match self {
            TimeProfile::Ramp { duration } => positive("duration", *duration),
            TimeProfile::Sin { amplitude, period, phase, mean } => {
                finite("amplitude", *amplitude)?;
                positive("period", *period)?;
                finite("phase", *phase)?;
                finite("mean", *mean)
            }
            TimeProfile::Table { points } => {
                if points.is_empty() {
                    return Err(SceneError::new(format!("{field}.points"), "needs at least one (t, factor) pair"));
                }
                for (k, p) in points.iter().enumerate() {
                    finite(&format!("points[{k}]"), p[0])?;
                    finite(&format!("points[{k}]"), p[1])?;
                    if k > 0 && p[0] <= points[k - 1][0] {
                        return Err(SceneError::new(
                            format!("{field}.points[{k}]"),
                            format!("times must increase strictly (got {} after {})", p[0], points[k - 1][0]),
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_profile_gives_its_factor() {
        let ramp = TimeProfile::Ramp { duration: 2.0 };
        assert_eq!(ramp.factor(0.0), 0.0);
        assert!((ramp.factor(1.0) - 0.5).abs() < 1e-15);
        assert_eq!(ramp.factor(5.0), 1.0);
        let cos = TimeProfile::Sin { amplitude: 2.0, period: 4.0, phase: std::f64::consts::FRAC_PI_2, mean: 1.0 };
        assert!((cos.factor(0.0) - 3.0).abs() < 1e-15);
        assert!((cos.factor(2.0) + 1.0).abs() < 1e-15);
        assert_eq!(cos.max_abs(), 3.0);
        let table = TimeProfile::Table { points: vec![[1.0, 0.0], [3.0, 4.0]] };
        assert_eq!(table.factor(0.0), 0.0);
        assert_eq!(table.factor(2.0), 2.0);
        assert_eq!(table.factor(3.0), 4.0);
        assert_eq!(table.factor(9.0), 4.0);
    }

    #[test]
    fn bad_profiles_name_their_field() {
        let e = TimeProfile::Sin { amplitude: 1.0, period: 0.0, phase: 0.0, mean: 0.0 }.check("body_force_profile");
        assert_eq!(e.unwrap_err().field, "body_force_profile.period");
        let e = TimeProfile::Table { points: vec![[0.0, 1.0], [0.0, 2.0]] }.check("p");
        assert_eq!(e.unwrap_err().field, "p.points[1]");
        assert!(TimeProfile::Table { points: vec![] }.check("p").is_err());
        assert!(TimeProfile::Ramp { duration: f64::NAN }.check("p").is_err());
    }
}
