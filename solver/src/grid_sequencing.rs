//! Starting a run from the final state of another (the scene's `initial_state`): grid
//! sequencing interpolates a converged coarser state onto a finer lattice of the same domain,
//! rescaling the non-equilibrium part of the populations (Dupuis & Chopard 2003), so a fine
//! steady run starts next to its steady state instead of from rest.
//!
//! The solver does no I/O: the caller reads the saved state ([`SavedState::from_bytes`]) from
//! the run directory the scene names and hands it to the simulation.

use crate::fluid::probe;
use crate::fluid::Fluid;
use crate::lattice::{equilibrium, Q};
use crate::real::Real;
use crate::scene::SceneError;
use serde::{Deserialize, Serialize};

/// The file a run directory holds its final state in.
pub const STATE_FILE: &str = "state.bin";

/// The scene's `initial_state` section.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    /// The output directory of an earlier run of the same domain (its `state.bin`), relative
    /// to the scene file's directory unless absolute.
    pub from_run: String,
}

impl InitialState {
    pub fn check(&self) -> Result<(), SceneError> {
        if self.from_run.trim().is_empty() {
            return Err(SceneError::new("initial_state.from_run", "must name a run directory"));
        }
        Ok(())
    }
}

/// The final state of a run, in lattice units: per node (y · nx + x) ρ, u_x, u_y, then
/// f_i − f_i^eq(ρ, u) of the stored populations for i = 0..9; with the lattice it lives on.
#[derive(Clone, Debug, PartialEq)]
pub struct SavedState {
    pub nodes: [usize; 2],
    /// Lattice spacing (m), time step (s) and relaxation time of the run.
    pub dx: f64,
    pub dt: f64,
    pub tau: f64,
    /// Nodes whose centres lie inside an obstacle: not sampled.
    pub inside: Vec<bool>,
    pub fields: Vec<[f64; 12]>,
}

const MAGIC: &[u8; 8] = b"LBDMST01";

impl SavedState {
    /// The state of `fluid` (spacing `dx`, step `dt`, relaxation time `tau`).
    pub fn of<T: Real>(fluid: &Fluid<T>, dx: f64, dt: f64, tau: f64, inside: Vec<bool>) -> Self {
        let (nx, ny) = (fluid.layout().nx(), fluid.layout().ny());
        let mut fields = vec![[0.0; 12]; nx * ny];
        for y in 0..ny {
            for x in 0..nx {
                let f = fluid.node_populations(x, y);
                let rho = fluid.density(x, y);
                let u = fluid.velocity(x, y);
                let feq = equilibrium::<f64>(rho, u[0], u[1]);
                let v = &mut fields[y * nx + x];
                v[0] = rho;
                v[1] = u[0];
                v[2] = u[1];
                for i in 0..Q {
                    v[3 + i] = f[i].to_f64() - feq[i];
                }
            }
        }
        Self { nodes: [nx, ny], dx, dt, tau, inside, fields }
    }

    /// Whether a lattice of `nodes` × `dx` spans the same domain (to 1e-9 relative).
    pub fn same_domain(&self, nodes: [usize; 2], dx: f64) -> bool {
        (0..2).all(|k| {
            let (a, b) = (self.nodes[k] as f64 * self.dx, nodes[k] as f64 * dx);
            (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
        })
    }

    /// The populations of node (x, y) of a lattice of spacing `dx`, step `dt` and relaxation
    /// time `tau` over the same domain: the fields probed at the same physical point and
    /// rescaled to the new lattice's units — u with the ratio r of Δt/Δx, ρ − 1 with r² (the
    /// pressure), f^neq ∝ τ Δt ∂u with (τ/τ₀)(Δt/Δt₀).
    pub fn populations_for(&self, dx: f64, dt: f64, tau: f64, x: usize, y: usize) -> [f64; Q] {
        let [nx, ny] = self.nodes;
        let ratio = dx / self.dx;
        let p = [(x as f64 + 0.5) * ratio, (y as f64 + 0.5) * ratio];
        let r = (dt / dx) / (self.dt / self.dx);
        let neq = (tau / self.tau) * (dt / self.dt);
        let mut v = [0.0; 12];
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = probe::sample(nx, ny, p, |i, j| (!self.inside[j * nx + i]).then(|| self.fields[j * nx + i][k]))
                .map(|s| s.0)
                .unwrap_or(if k == 0 { 1.0 } else { 0.0 });
        }
        let rho = 1.0 + (v[0] - 1.0) * r * r;
        let mut f = equilibrium::<f64>(rho, v[1] * r, v[2] * r);
        for i in 0..Q {
            f[i] += v[3 + i] * neq;
        }
        f
    }

    /// The state as bytes: a tag, the lattice, the mask and the fields (little-endian).
    pub fn to_bytes(&self) -> Vec<u8> {
        let n = self.nodes[0] * self.nodes[1];
        let mut b = Vec::with_capacity(48 + n * (1 + 96));
        b.extend_from_slice(MAGIC);
        for v in [self.nodes[0] as u64, self.nodes[1] as u64] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        for v in [self.dx, self.dt, self.tau] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend(self.inside.iter().map(|&m| m as u8));
        for f in &self.fields {
            for v in f {
                b.extend_from_slice(&v.to_le_bytes());
            }
        }
        b
    }

    /// Reads [`SavedState::to_bytes`]; the error says what is wrong with the data.
    pub fn from_bytes(b: &[u8]) -> Result<Self, String> {
        if b.len() < 48 || &b[..8] != MAGIC {
            return Err("not an lbdem state file".into());
        }
        let word = |k: usize| <[u8; 8]>::try_from(&b[8 + 8 * k..16 + 8 * k]).expect("8 bytes");
        let (nx, ny) = (u64::from_le_bytes(word(0)) as usize, u64::from_le_bytes(word(1)) as usize);
        let [dx, dt, tau] = [2, 3, 4].map(|k| f64::from_le_bytes(word(k)));
        let n = nx.checked_mul(ny).ok_or("lattice size overflows")?;
        if b.len() != 48 + n * 97 {
            return Err(format!("a {nx} × {ny} state needs {} bytes, the file has {}", 48 + n * 97, b.len()));
        }
        let inside = b[48..48 + n].iter().map(|&m| m != 0).collect();
        let fields = b[48 + n..]
            .chunks_exact(96)
            .map(|c| std::array::from_fn(|k| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().expect("8 bytes"))))
            .collect();
        Ok(Self { nodes: [nx, ny], dx, dt, tau, inside, fields })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> SavedState {
        let fields = (0..6).map(|k| std::array::from_fn(|i| (k * 12 + i) as f64 * 0.1 + 1.0 / 3.0)).collect();
        SavedState {
            nodes: [3, 2],
            dx: 0.1,
            dt: 0.01,
            tau: 0.55,
            inside: vec![false, true, false, false, false, true],
            fields,
        }
    }

    #[test]
    fn a_state_survives_its_bytes_exactly_and_truncated_bytes_are_refused() {
        let s = state();
        let b = s.to_bytes();
        assert_eq!(SavedState::from_bytes(&b).unwrap(), s);
        assert!(SavedState::from_bytes(&b[..b.len() - 1]).unwrap_err().contains("needs"));
        assert!(SavedState::from_bytes(b"not a state at all, not a state at all, not a state").is_err());
    }

    #[test]
    fn a_uniform_state_on_a_lattice_twice_as_fine_keeps_its_physical_velocity() {
        // u = 0.04 lattice at Δt/Δx = 0.1; at half the spacing and a quarter of the step
        // (diffusive), Δt/Δx halves and so does the lattice velocity; ρ − 1 goes with its square.
        let n = [8, 8];
        let fields = vec![[1.01, 0.04, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]; 64];
        let s = SavedState { nodes: n, dx: 0.1, dt: 0.01, tau: 0.6, inside: vec![false; 64], fields };
        let f = s.populations_for(0.05, 0.0025, 0.6, 5, 7);
        let rho: f64 = f.iter().sum();
        let ux: f64 = f.iter().zip(crate::lattice::E.iter()).map(|(f, e)| f * e[0] as f64).sum::<f64>() / rho;
        assert!((rho - 1.0025).abs() < 1e-12 && (ux - 0.02).abs() < 1e-12, "ρ = {rho}, u = {ux}");
    }
}
