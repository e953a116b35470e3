//! Moving discs coupled to the fluid: the cycle of the implemented paper (its Fig. 3; see
//! reference-data/README.md) per fluid step,
//!
//! 1. fluid step, with the PSM overlay on the solid map of the discs' current positions and
//!    velocities;
//! 2. hydrodynamic force and torque from that overlay (lattice → SI);
//! 3. Δt_LBM/Δt_DEM DEM sub-steps with that load held (gravity, contacts, damping by the DEM);
//! 4. the new positions give the next step's solid map; a disc whose centre left through an
//!    open side during the sub-steps is removed by the DEM (see
//!    [`Outlet`](crate::particles::Outlet)) and is absent from that map.
//!
//! Units: the fluid is in lattice units, the DEM in SI. A lattice force per unit depth F
//! becomes F · ρ_f Δx³/Δt² (N/m) by [`UnitSystem::force_to_si`], times the DEM thickness t
//! (m) when the discs are given a thickness other than 1 m (the force on the whole disc, in N);
//! torques likewise with [`UnitSystem::torque_to_si`]. Positions x_lattice = x/Δx (the domain
//! spans [0, nx Δx] × [0, ny Δx], node centres at (i + ½) Δx), velocities u Δt/Δx, angular
//! velocities ω Δt.
//!
//! The fluid inside a disc (cells with B = 1) is relaxed to the solid velocity every step, so it
//! moves with the disc (its momentum is within 0.5 % of ρ_f V U for a disc accelerated through
//! fluid at rest) and the hydrodynamic force includes the rate of change of its momentum. As in
//! the implemented paper's Eq. 12 no internal-fluid correction is made: in transients a disc behaves
//! as if its mass were m + ρ_f V; terminal states are unaffected.

use super::moving_bounce_back::MovingBounceBack;
use super::psm::{PartiallySaturatedCells, PsmParams, SolidDisc};
use crate::fluid::curved::Interpolation;
use crate::fluid::{Divergence, Fluid};
use crate::particles::{DemError, DemSystem, ExternalLoad, StepStats, Vector};
use crate::real::Real;
use crate::units::UnitSystem;

/// Why a coupled step stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum CouplingError {
    Fluid(Divergence),
    Dem(DemError),
}

impl std::fmt::Display for CouplingError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CouplingError::Fluid(d) => write!(f, "{d}"),
            CouplingError::Dem(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for CouplingError {}

/// A DEM system of discs moving in a fluid through PSM, or through momentum exchange on
/// interpolated bounce-back links ([`MovingBounceBack`], see
/// [`with_momentum_exchange`](Self::with_momentum_exchange)).
#[derive(Clone, Debug)]
pub struct CoupledDiscs {
    dem: DemSystem,
    psm: PartiallySaturatedCells,
    exchange: Option<MovingBounceBack>,
    units: UnitSystem,
    thickness: f64,
    substeps: usize,
    periodic: [bool; 2],
    excluded: Option<Vec<bool>>,
    solids: Vec<SolidDisc>,
    loads: Vec<ExternalLoad>,
    stats: StepStats,
}

impl CoupledDiscs {
    /// Couples `dem` (SI) to a fluid with `units`. `thickness` (m) is the discs' out-of-plane
    /// thickness (1 m: everything per unit depth); `substeps` DEM steps are taken per fluid
    /// step; `periodic` = [x, y] as the fluid's sides; `excluded` marks fixed obstacle nodes.
    pub fn new(
        dem: DemSystem,
        params: PsmParams,
        periodic: [bool; 2],
        units: UnitSystem,
        thickness: f64,
        substeps: usize,
        excluded: Option<Vec<bool>>,
    ) -> Self {
        let n = dem.discs().len();
        let mut coupled = Self {
            dem,
            psm: PartiallySaturatedCells::new(params, periodic).with_excluded(excluded.clone()),
            exchange: None,
            periodic,
            excluded,
            units,
            thickness,
            substeps: substeps.max(1),
            solids: Vec::with_capacity(n),
            loads: vec![ExternalLoad::ZERO; n],
            stats: StepStats::EMPTY,
        };
        coupled.sync_solids();
        coupled
    }

    /// Couples through momentum exchange with BFL `interpolation` instead of PSM (the PSM
    /// overlay then stays with an empty map and no loads).
    pub fn with_momentum_exchange(mut self, interpolation: Interpolation) -> Self {
        self.exchange = Some(MovingBounceBack::new(interpolation, self.periodic).with_excluded(self.excluded.clone()));
        self
    }

    /// The discs in lattice units, from the DEM state; a removed disc gets radius 0 (it covers
    /// no cell, so it leaves the solid map and receives no load).
    fn sync_solids(&mut self) {
        let u = self.units;
        self.solids.clear();
        self.solids.extend(self.dem.discs().iter().map(|d| SolidDisc {
            center: [u.length_to_lattice(d.position.x), u.length_to_lattice(d.position.y)],
            radius: if d.is_removed() { 0.0 } else { u.length_to_lattice(d.radius()) },
            velocity: [u.velocity_to_lattice(d.velocity.x), u.velocity_to_lattice(d.velocity.y)],
            angular_velocity: d.angular_velocity * u.dt,
        }));
    }

    /// One coupled cycle: fluid step with PSM (or momentum exchange), hydrodynamic loads, DEM
    /// sub-steps.
    pub fn step<T: Real>(&mut self, fluid: &mut Fluid<T>) -> Result<(), CouplingError> {
        self.sync_solids();
        let solids = &self.solids;
        if let Some(me) = &mut self.exchange {
            let (src, layout) = fluid.populations_mut();
            let layout = *layout;
            me.prepare(solids, src, &layout);
            let me = &*me;
            fluid
                .step_with(|_, dst, layout, _| me.reset_interior(solids, dst, layout))
                .map_err(CouplingError::Fluid)?;
        } else {
            self.psm.step_fluid(solids, fluid).map_err(CouplingError::Fluid)?;
        }
        let (u, t) = (self.units, self.thickness);
        // The body force a stands for a driving pressure gradient −∇p₀ = ρ_f a, which a disc feels as
        // −V∇p₀ = ρ_f V a (the undisturbed-flow term of Maxey & Riley, Phys. Fluids 26 (1983) 883).
        // Guo forcing skips the solid share B of covered cells, so that share, Σ B ρ_f a ≈ ρ_f V a,
        // goes to the disc; with it a hydrostatic gradient the body force builds in a closed box
        // (PSM load −Σ B ρ_f a) cancels exactly, and gravity's buoyancy stays the DEM's alone.
        // Momentum exchange resolves that gradient on the disc's surface (load ≈ −ρ_f π R² a), so
        // its share is the disc's area π R².
        let body = fluid.force().unwrap_or([0.0, 0.0]);
        let (raw, shares) = match &self.exchange {
            Some(me) => (me.loads(), None),
            None => (self.psm.loads(), Some(self.psm.solid_shares())),
        };
        for (k, ((load, h), d)) in self.loads.iter_mut().zip(raw).zip(self.dem.discs()).enumerate() {
            // A removed disc keeps the load of its last step in the fluid (the DEM ignores it).
            if d.is_removed() {
                continue;
            }
            let share = match shares {
                Some(s) => s.get(k).copied().unwrap_or(0.0),
                None => std::f64::consts::PI * self.solids[k].radius * self.solids[k].radius,
            };
            let (fx, fy) = (h.force[0] + share * body[0], h.force[1] + share * body[1]);
            *load = ExternalLoad::new(
                Vector::new(u.force_to_si(fx) * t, u.force_to_si(fy) * t),
                u.torque_to_si(h.torque) * t,
            );
        }
        let stats = self.dem.advance(u.dt, self.substeps, &self.loads).map_err(CouplingError::Dem)?;
        self.stats = stats;
        Ok(())
    }

    /// The evolving state: the DEM's, the last step's loads and bookkeeping, and the
    /// momentum-exchange maps when the discs use it.
    pub fn export_state(&self) -> crate::checkpoint::CouplingState {
        crate::checkpoint::CouplingState {
            dem: self.dem.export_state(),
            loads: self.loads.clone(),
            stats: self.stats,
            exchange: self.exchange.as_ref().map(|me| me.export_state()),
        }
    }

    /// Restores a state exported from the coupling of the same scene on an `nx`·`ny` fluid.
    pub fn import_state(
        &mut self,
        s: &crate::checkpoint::CouplingState,
        grid: [usize; 2],
    ) -> Result<(), crate::checkpoint::StateError> {
        use crate::checkpoint::{same_len, StateError};
        let n = self.dem.discs().len();
        same_len("coupling.loads", s.loads.len(), n)?;
        self.dem.import_state(&s.dem)?;
        match (&mut self.exchange, &s.exchange) {
            (Some(me), Some(e)) => me.import_state(e, n, grid)?,
            (None, None) => {}
            _ => {
                return Err(StateError {
                    part: "coupling.exchange".into(),
                    message: "the checkpoint and the scene use different coupling methods".into(),
                })
            }
        }
        self.loads = s.loads.clone();
        self.stats = s.stats;
        self.sync_solids();
        Ok(())
    }

    /// The DEM system (discs, walls, contacts, energies).
    /// Heap bytes of the obstacle mask copy, of the PSM map (with the coupling's disc and load
    /// lists) and of the DEM.
    pub fn heap_bytes(&self) -> [usize; 3] {
        use crate::memory::vec_bytes;
        let [mask, map] = self.psm.heap_bytes();
        [mask, map + vec_bytes(&self.solids) + vec_bytes(&self.loads), self.dem.heap_bytes()]
    }

    pub fn dem(&self) -> &DemSystem {
        &self.dem
    }

    /// Mutable access to the DEM system (to place or kick discs between steps).
    pub fn dem_mut(&mut self) -> &mut DemSystem {
        &mut self.dem
    }

    /// The momentum-exchange coupling, when the discs use it (links, refill counts, loads).
    pub fn momentum_exchange(&self) -> Option<&MovingBounceBack> {
        self.exchange.as_ref()
    }

    /// The fluid and every disc were moved up one row together (a moving window): the
    /// coupling's record of the last step's solid nodes follows.
    pub fn shift_up_one_row(&mut self, nx: usize, ny: usize) {
        if let Some(me) = &mut self.exchange {
            me.shift_up(nx, ny);
        }
    }

    /// The PSM overlay (options, solid map of the last step, lattice loads); with momentum
    /// exchange its map is empty.
    pub fn psm(&self) -> &PartiallySaturatedCells {
        &self.psm
    }

    /// The hydrodynamic loads (SI: N and N·m for the thickness, N/m per unit depth by
    /// default) of the last fluid step, one per disc; a removed disc keeps that of its last
    /// step in the domain. With a body force a on the fluid they include the disc's share of
    /// it, ρ_f a Σ B (≈ ρ_f V a, see [`PartiallySaturatedCells::solid_shares`]).
    pub fn hydrodynamic_loads(&self) -> &[ExternalLoad] {
        &self.loads
    }

    /// The discs that left through an open side (index, side, time, state at exit).
    pub fn removals(&self) -> &[crate::particles::Removal] {
        self.dem.removals()
    }

    /// DEM bookkeeping merged over the sub-steps of the last cycle.
    pub fn last_stats(&self) -> StepStats {
        self.stats
    }

    /// DEM sub-steps per fluid step.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Out-of-plane thickness t (m) the SI loads are for.
    pub fn thickness(&self) -> f64 {
        self.thickness
    }
}
