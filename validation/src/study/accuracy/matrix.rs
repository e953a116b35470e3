//! The configurations the accuracy study runs at each fidelity.

use super::super::families::{Config, MachScaling, CYLINDER_WALLS, OPERATORS, TG_OPERATORS};
use crate::cases::Fidelity;

/// The Taylor–Green configurations of a fidelity.
pub fn taylor_green_matrix(fidelity: Fidelity) -> Vec<Config> {
    let (ns, ops, scalings): (Vec<usize>, Vec<&'static str>, Vec<MachScaling>) = match fidelity {
        Fidelity::Quick => (
            vec![8, 16, 24, 32],
            vec!["trt"],
            vec![MachScaling::Acoustic { u: 0.1 }, MachScaling::Diffusive { u_ref: 0.1, n_ref: 16 }],
        ),
        Fidelity::Default | Fidelity::Full => (
            if fidelity == Fidelity::Full { vec![8, 16, 32, 64, 128, 256] } else { vec![8, 16, 32, 64, 128] },
            TG_OPERATORS.to_vec(),
            vec![
                MachScaling::Acoustic { u: 0.1 },
                MachScaling::Acoustic { u: 0.025 },
                MachScaling::Diffusive { u_ref: 0.1, n_ref: 16 },
            ],
        ),
    };
    let mut out = Vec::new();
    for &op in &ops {
        for scaling in &scalings {
            for precision in ["f64", "f32"] {
                for &n in &ns {
                    out.push(Config { n, operator: op, wall: "periodic", precision, scaling: *scaling });
                }
            }
        }
    }
    out
}

/// The cylinder configurations of a fidelity (none in the quick variant: `cylinder-2d1`'s own
/// test covers it). Default (17 minutes here): TRT × every wall × both scalings, BGK and MRT
/// with linear interpolated walls at acoustic scaling, f32 for TRT with linear interpolated
/// walls at both scalings, and quadratic interpolated walls at the case's own lower-Mach
/// diffusive scaling; full (the whole study: 26 minutes here on an idle machine): every
/// operator × wall × scaling in f64 and TRT × wall × scaling in f32, plus that family, at the
/// same four resolutions. A fifth level
/// (N = 60) would add about 2 h on a 2-core machine for 33 points whose trend the four levels
/// and the `cylinder-2d1` case's own convergence runs already show.
pub fn cylinder_matrix(fidelity: Fidelity) -> Vec<Config> {
    let ns: Vec<usize> = match fidelity {
        Fidelity::Quick => return Vec::new(),
        Fidelity::Default | Fidelity::Full => vec![10, 20, 30, 40],
    };
    let acoustic = MachScaling::Acoustic { u: 0.05 };
    let diffusive = MachScaling::Diffusive { u_ref: 0.1, n_ref: 10 };
    let full = fidelity == Fidelity::Full;
    let mut families: Vec<(&'static str, &'static str, &'static str, MachScaling)> = Vec::new();
    for op in OPERATORS {
        for wall in CYLINDER_WALLS {
            for scaling in [acoustic, diffusive] {
                let wanted = full || op == "trt" || (wall == "bfl-linear" && scaling == acoustic);
                if wanted {
                    families.push((op, wall, "f64", scaling));
                }
            }
        }
    }
    for wall in CYLINDER_WALLS {
        if full || wall == "bfl-linear" {
            families.push(("trt", wall, "f32", acoustic));
            families.push(("trt", wall, "f32", diffusive));
        }
    }
    // The scaling of `cylinder-2d1` itself (u = 0.05 at N = 10, then diffusive): at N = 40 its
    // Ma² term is a quarter of the other diffusive family's, which is what 0.1 % needs.
    families.push(("trt", "bfl-quadratic", "f64", MachScaling::Diffusive { u_ref: 0.05, n_ref: 10 }));
    let mut out = Vec::new();
    for (operator, wall, precision, scaling) in families {
        for &n in &ns {
            out.push(Config { n, operator, wall, precision, scaling });
        }
    }
    out
}

/// The settling-disc configurations of a fidelity: PSM walls, every operator, both precisions,
/// acoustic (u = 0.01) and diffusive (τ = 0.94 at every N) scaling of the terminal velocity; and
/// (default and full) momentum exchange with TRT in f64 at the same resolutions and scalings.
pub fn settling_matrix(fidelity: Fidelity) -> Vec<Config> {
    let (ns, ops, precisions): (Vec<usize>, Vec<&'static str>, Vec<&'static str>) = match fidelity {
        Fidelity::Quick => (vec![8, 12, 16], vec!["trt"], vec!["f64"]),
        Fidelity::Default => (vec![8, 12, 16, 24, 32], OPERATORS.to_vec(), vec!["f64", "f32"]),
        Fidelity::Full => (vec![8, 12, 16, 24, 32, 48], OPERATORS.to_vec(), vec!["f64", "f32"]),
    };
    // The two couplings' order fits (N = 16 … 48) need N = 48 at default fidelity too: TRT in f64.
    let coupling_ns = if fidelity == Fidelity::Default { vec![8, 12, 16, 24, 32, 48] } else { ns.clone() };
    let scalings = [MachScaling::Acoustic { u: 0.01 }, MachScaling::Diffusive { u_ref: 0.02, n_ref: 8 }];
    let mut out = Vec::new();
    for &operator in &ops {
        for scaling in scalings {
            for &precision in &precisions {
                let coupling_family = operator == "trt" && precision == "f64";
                for &n in if coupling_family { &coupling_ns } else { &ns } {
                    out.push(Config { n, operator, wall: "psm", precision, scaling });
                }
            }
        }
    }
    // Momentum exchange (linear BFL) with TRT in f64, the second-order coupling's family (not in
    // the quick variant: `cargo test` time).
    if fidelity != Fidelity::Quick {
        for scaling in scalings {
            for &n in &coupling_ns {
                out.push(Config { n, operator: "trt", wall: "me-linear", precision: "f64", scaling });
            }
        }
    }
    out
}
