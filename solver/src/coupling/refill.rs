//! Refilling the nodes a moving disc uncovers, and the mass that covering and uncovering move.
//!
//! A node that was inside a disc at the last step and is fluid now has no fluid populations.
//! It gets the equilibrium at the wall's velocity there plus the non-equilibrium part of the
//! neighbouring fluid node along the lattice direction closest to the disc's outward normal
//! (Caiazzo 2005, "Analysis of lattice Boltzmann nodes initialisation in moving boundary
//! problems", Prog. Comput. Fluid Dyn. 8; the "equilibrium and non-equilibrium" refilling that
//! Peng, Teng, Hwang, Guo & Wang 2016, Comput. Fluids 137, rank among the most accurate):
//!
//!   f_i(x) = f_i^eq(ρ(x_n), u_s(x)) + f*_i(x_n) − f_i^eq(ρ(x_n), u*(x_n)),
//!
//! with u* = Σ f* e / ρ the momentum the stored populations carry, so the added part carries no
//! mass or momentum of its own. x_n must have been fluid at the last step too; when no
//! neighbour qualifies the node gets f^eq(1, u_s) (counted as a fallback).
//!
//! Refilling adds the mass ρ(x_n) and covering a node removes its mass ρ(x); both are summed in
//! [`RefillStats`] (lattice units: ρ per node, Δx² per unit depth).

use super::moving_bounce_back::{Grid, NodeMap, NONE};
use super::psm::SolidDisc;
use crate::fluid::Layout;
use crate::lattice::{equilibrium, E, Q};
use crate::real::Real;

/// Nodes covered and uncovered and the fluid mass they took and gave (lattice units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefillStats {
    pub covered: u64,
    /// Σ ρ of the nodes at the step a disc covered them (mass the fluid lost).
    pub covered_mass: f64,
    pub uncovered: u64,
    /// Σ ρ given to refilled nodes (mass the fluid gained).
    pub uncovered_mass: f64,
    /// Refilled nodes with no fluid neighbour to extrapolate from.
    pub fallbacks: u64,
}

impl RefillStats {
    /// Mass the fluid gained net (uncovered − covered).
    pub fn net_mass(&self) -> f64 {
        self.uncovered_mass - self.covered_mass
    }
}

/// The refilling step and its running totals.
#[derive(Clone, Debug, Default)]
pub struct Refiller {
    pub stats: RefillStats,
}

impl Refiller {
    /// Refills in `src` every node of `previous` that is fluid under `current`, and books the
    /// nodes `current` newly covers. `discs` are the current states (the old owner's wall
    /// velocity and normal are taken at its new position).
    pub(crate) fn refill<T: Real>(
        &mut self,
        previous: &NodeMap,
        current: &NodeMap,
        discs: &[SolidDisc],
        grid: &Grid,
        src: &mut [T],
        layout: &Layout,
    ) {
        let nx = grid.nx;
        let density = |src: &[T], n: usize| -> f64 { (0..Q).map(|i| src[layout.at(i, n)].to_f64()).sum() };
        for c in &current.nodes {
            if previous.owner[c.y as usize * nx + c.x as usize] == NONE {
                self.stats.covered += 1;
                self.stats.covered_mass += density(src, layout.node(c.x as isize, c.y as isize));
            }
        }
        for p in &previous.nodes {
            let (x, y) = (p.x as usize, p.y as usize);
            if current.owner[y * nx + x] != NONE {
                continue;
            }
            let d = &discs[p.disc as usize];
            let o = [
                min_image(x as f64 + 0.5 - d.center[0], grid.nx as f64, grid.periodic[0]),
                min_image(y as f64 + 0.5 - d.center[1], grid.ny as f64, grid.periodic[1]),
            ];
            let us = d.velocity_at_offset(o);
            // The neighbour along the direction closest to the outward normal, fluid now and then.
            let mut best: Option<(f64, usize)> = None;
            for e in E.iter().skip(1) {
                let Some((qx, qy)) = grid.fluid(&current.owner, x as i64 + e[0] as i64, y as i64 + e[1] as i64) else {
                    continue;
                };
                if previous.owner[qy * nx + qx] != NONE {
                    continue;
                }
                let len = ((e[0] * e[0] + e[1] * e[1]) as f64).sqrt();
                let score = (e[0] as f64 * o[0] + e[1] as f64 * o[1]) / len;
                if best.is_none_or(|(b, _)| score > b) {
                    best = Some((score, layout.node(qx as isize, qy as isize)));
                }
            }
            let node = layout.node(x as isize, y as isize);
            match best {
                Some((_, n)) => {
                    let f: [f64; Q] = std::array::from_fn(|i| src[layout.at(i, n)].to_f64());
                    let (rho, jx, jy) = crate::lattice::moments(&f);
                    let feq_n = equilibrium::<f64>(rho, jx / rho, jy / rho);
                    let feq_s = equilibrium::<f64>(rho, us[0], us[1]);
                    for i in 0..Q {
                        src[layout.at(i, node)] = T::from_f64(feq_s[i] + f[i] - feq_n[i]);
                    }
                    self.stats.uncovered_mass += rho;
                }
                None => {
                    let feq_s = equilibrium::<f64>(1.0, us[0], us[1]);
                    for i in 0..Q {
                        src[layout.at(i, node)] = T::from_f64(feq_s[i]);
                    }
                    self.stats.uncovered_mass += 1.0;
                    self.stats.fallbacks += 1;
                }
            }
            self.stats.uncovered += 1;
        }
    }
}

/// The shortest periodic image of the offset `d` on a period `l` (unchanged when not periodic).
fn min_image(d: f64, l: f64, periodic: bool) -> f64 {
    if periodic {
        d - l * (d / l).round()
    } else {
        d
    }
}
