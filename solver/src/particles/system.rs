//! `DemSystem`: discs, walls, parameters and contact history, advanced by DEM steps.

use super::contact::{effective_mass, ContactForce, ContactParams};
use super::error::{positive, DemError};
use super::integrator::{drift, kick};
use super::lubrication;
use super::neighbours::{centre_normal, Neighbours, SweepAndPrune};
use super::surface::{cross, obstacle_contacts, Ledger};
use super::virtual_mass;
use super::{Disc, Obstacle, Outlet, Periodicity, Removal, Vector, Wall};
use std::collections::HashMap;

mod state;

pub use super::params::{DemParams, ExternalLoad};

/// The other body of a contact, body A in the conventions of [`ContactParams`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Body {
    /// Disc with this index (always smaller than the index of body B).
    Disc(usize),
    /// Wall with this index.
    Wall(usize),
    /// Fixed obstacle with this index (walls' contact law).
    Obstacle(usize),
}

/// One active contact after the last force evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Body A.
    pub a: Body,
    /// Body B, always a disc (its index).
    pub b: usize,
    /// Unit normal from A to B (for a wall: its inward normal; for an obstacle: the outward
    /// normal of its surface point nearest to the disc).
    pub normal: Vector,
    /// Contact point (m): the middle of the overlap on the line of centres (measured from
    /// B's centre across a periodic side, so it may lie outside the period).
    pub point: Vector,
    /// Overlap δ (m), > 0.
    pub overlap: f64,
    /// Accumulated tangential displacement ξ (m).
    pub tangential_displacement: Vector,
    /// The force on B (A receives the opposite).
    pub force: ContactForce,
}

/// Bookkeeping of one step (or, merged, of several).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepStats {
    /// Active contacts (disc–disc, disc–wall, disc–obstacle) at the end of the (last) step.
    pub contacts: usize,
    /// The largest `contacts` over the merged steps.
    pub max_contacts: usize,
    /// Minimum surface gap (m) between two discs or a disc and a wall or obstacle, over the
    /// merged steps
    /// (negative = overlap); +∞ when there is nothing to touch.
    pub min_gap: f64,
    /// Maximum overlap (m, ≥ 0) over the merged steps; 0 means nothing ever touched.
    pub max_overlap: f64,
}

impl StepStats {
    /// Nothing measured yet (the identity of [`merge`](Self::merge)).
    pub const EMPTY: StepStats = StepStats { contacts: 0, max_contacts: 0, min_gap: f64::INFINITY, max_overlap: 0.0 };

    /// `self` followed by `later`.
    pub fn merge(self, later: StepStats) -> StepStats {
        StepStats {
            contacts: later.contacts,
            max_contacts: self.max_contacts.max(later.max_contacts),
            min_gap: self.min_gap.min(later.min_gap),
            max_overlap: self.max_overlap.max(later.max_overlap),
        }
    }
}

/// Rigid discs, walls and their contacts, advanced in time by velocity Verlet (see
/// [`integrator`](super::integrator)).
#[derive(Debug, Clone)]
pub struct DemSystem {
    discs: Vec<Disc>,
    walls: Vec<Wall>,
    obstacles: Vec<Obstacle>,
    periodicity: Periodicity,
    outlets: Vec<Outlet>,
    removals: Vec<Removal>,
    params: DemParams,
    forces: Vec<Vector>,
    torques: Vec<f64>,
    history: HashMap<(Body, usize), Vector>,
    previous_history: HashMap<(Body, usize), Vector>,
    contacts: Vec<Contact>,
    search: SweepAndPrune,
    neighbours: Neighbours,
    forces_current: bool,
    time: f64,
    steps: u64,
    last_stats: StepStats,
    /// Velocity and angular velocity of each disc at the start of the last `advance`.
    advance_start: Vec<(Vector, f64)>,
    /// The held loads plus the virtual-mass terms of the current `advance`.
    virtual_loads: Vec<ExternalLoad>,
    /// Force each wall exerts on the discs through lubrication films at the last evaluation.
    wall_films: Vec<Vector>,
}

impl DemSystem {
    /// A system of `discs` and `walls` with `params` (validated).
    pub fn new(discs: Vec<Disc>, walls: Vec<Wall>, params: DemParams) -> Result<Self, DemError> {
        params.validate()?;
        let n = discs.len();
        Ok(DemSystem {
            discs,
            walls,
            obstacles: Vec::new(),
            periodicity: Periodicity::NONE,
            outlets: Vec::new(),
            removals: Vec::new(),
            params,
            forces: vec![Vector::zeros(); n],
            torques: vec![0.0; n],
            history: HashMap::new(),
            previous_history: HashMap::new(),
            contacts: Vec::new(),
            search: SweepAndPrune::new(),
            neighbours: Neighbours::default(),
            forces_current: false,
            time: 0.0,
            steps: 0,
            last_stats: StepStats::EMPTY,
            advance_start: Vec::new(),
            virtual_loads: Vec::new(),
            wall_films: Vec::new(),
        })
    }

    /// The same system with fixed `obstacles` (touched with the walls' contact law).
    pub fn with_obstacles(mut self, obstacles: Vec<Obstacle>) -> Self {
        self.obstacles = obstacles;
        self.forces_current = false;
        self
    }

    /// The same system with periodic axes: discs are wrapped into the period now and after
    /// every drift (velocities untouched), and contacts use the nearest image.
    pub fn with_periodicity(mut self, periodicity: Periodicity) -> Self {
        self.periodicity = periodicity;
        for d in &mut self.discs {
            d.position = periodicity.wrap(d.position);
        }
        self.forces_current = false;
        self
    }

    /// The same system with open sides: a disc whose centre is beyond one of `outlets` at the
    /// end of a step is removed (see [`Outlet`]) and recorded in [`removals`](Self::removals).
    /// Without outlets (the default) nothing is ever removed.
    pub fn with_outlets(mut self, outlets: Vec<Outlet>) -> Self {
        self.outlets = outlets;
        self
    }

    /// The open sides.
    pub fn outlets(&self) -> &[Outlet] {
        &self.outlets
    }

    /// Replaces the open sides (an empty list: nothing is removed any more).
    pub fn set_outlets(&mut self, outlets: Vec<Outlet>) {
        self.outlets = outlets;
    }

    /// The discs that left through an open side, in the order they left.
    pub fn removals(&self) -> &[Removal] {
        &self.removals
    }

    /// One velocity-Verlet step of `dt` (s) with `external` loads (empty = none, otherwise one
    /// per disc, held over the step). Returns the step's contact bookkeeping.
    pub fn step(&mut self, dt: f64, external: &[ExternalLoad]) -> Result<StepStats, DemError> {
        positive("dt", dt)?;
        if !external.is_empty() && external.len() != self.discs.len() {
            return Err(DemError::LoadCount { expected: self.discs.len(), found: external.len() });
        }
        if !self.forces_current {
            self.evaluate_forces(0.0, dt);
            self.forces_current = true;
        }
        let half = 0.5 * dt;
        let load = |i: usize| external.get(i).copied().unwrap_or(ExternalLoad::ZERO);
        for (i, disc) in self.discs.iter_mut().enumerate() {
            let l = load(i);
            kick(disc, self.forces[i] + l.force, self.torques[i] + l.torque, half);
            drift(disc, dt);
            // Wrapping moves the centre by a whole period: velocity and momentum are kept.
            disc.position = self.periodicity.wrap(disc.position);
        }
        let stats = self.evaluate_forces(dt, dt);
        for (i, disc) in self.discs.iter_mut().enumerate() {
            let l = load(i);
            kick(disc, self.forces[i] + l.force, self.torques[i] + l.torque, half);
        }
        if let Some(disc) = self.discs.iter().position(|d| !d.is_finite()) {
            return Err(DemError::Diverged { disc, step: self.steps });
        }
        self.time += dt;
        self.steps += 1;
        self.last_stats = stats;
        if !self.outlets.is_empty() {
            self.remove_departed();
        }
        Ok(stats)
    }

    /// Removes the moving discs whose centre is beyond an outlet; the next step re-evaluates
    /// the forces without them (contacts with a removed disc open).
    fn remove_departed(&mut self) {
        for (i, d) in self.discs.iter_mut().enumerate() {
            if !d.is_moving() {
                continue;
            }
            if let Some(outlet) = self.outlets.iter().find(|o| o.has_left(d.position)) {
                d.remove();
                self.removals.push(Removal {
                    disc: i,
                    side: outlet.side(),
                    time: self.time,
                    step: self.steps,
                    position: d.position,
                    velocity: d.velocity,
                    angular_velocity: d.angular_velocity,
                });
                self.forces_current = false;
            }
        }
    }

    /// Sub-cycling: `substeps` (≥ 1) steps of `dt_total / substeps` (s) with the same held
    /// `external` loads. Returns the bookkeeping merged over the sub-steps.
    ///
    /// A disc with a virtual mass m_v (see [`Disc::with_virtual_mass`]) is advanced with
    /// (m + m_v) dU/dt = F + m_v a_lagged, a_lagged = (U^n − U^{n−1})/Δt_total from its
    /// velocities at the start of this and of the previous call (likewise for the spin with
    /// I_v): an explicit load whose fluid part carries −ρ_f V a_lagged (the fluid inside a PSM
    /// disc follows it one fluid step late) makes U^{n+1} − U^n = −(ρ_f/ρ_s)(U^n − U^{n−1}),
    /// unstable for ρ_s < ρ_f; the virtual term cancels it (Schwarz, Kempe & Fröhlich 2015) and
    /// vanishes in steady motion, so terminal states are unchanged.
    pub fn advance(
        &mut self,
        dt_total: f64,
        substeps: usize,
        external: &[ExternalLoad],
    ) -> Result<StepStats, DemError> {
        if substeps == 0 {
            return Err(DemError::ZeroSubsteps);
        }
        positive("dt_total", dt_total)?;
        let dt = dt_total / substeps as f64;
        let mut stats = StepStats::EMPTY;
        if !self.discs.iter().any(|d| d.virtual_mass() > 0.0) {
            for _ in 0..substeps {
                stats = stats.merge(self.step(dt, external)?);
            }
            return Ok(stats);
        }
        if !external.is_empty() && external.len() != self.discs.len() {
            return Err(DemError::LoadCount { expected: self.discs.len(), found: external.len() });
        }
        let mut loads = std::mem::take(&mut self.virtual_loads);
        virtual_mass::held_loads(&self.discs, external, dt_total, &mut self.advance_start, &mut loads);
        let mut result = Ok(());
        for _ in 0..substeps {
            match self.step(dt, &loads) {
                Ok(s) => stats = stats.merge(s),
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
        }
        self.virtual_loads = loads;
        result.map(|()| stats)
    }

    /// Forces and torques (gravity, damping, contacts) at the current positions, with
    /// velocity-dependent terms from the current velocities; the tangential history advances
    /// by `dt_history` × tangential velocity; `dt` (s) is the step the lubrication cap uses.
    fn evaluate_forces(&mut self, dt_history: f64, dt: f64) -> StepStats {
        let p = self.params;
        let n = self.discs.len();
        self.forces.resize(n, Vector::zeros());
        self.torques.resize(n, 0.0);
        for (i, d) in self.discs.iter().enumerate() {
            if d.is_removed() {
                self.forces[i] = Vector::zeros();
                self.torques[i] = 0.0;
                continue;
            }
            self.forces[i] = (d.density() - p.fluid_density) * d.volume() * p.gravity - p.global_damping * d.velocity;
            self.torques[i] = -p.rotational_damping * d.angular_velocity;
        }

        std::mem::swap(&mut self.history, &mut self.previous_history);
        self.history.clear();
        self.contacts.clear();

        // Disc–disc (and the pairs within the lubrication range).
        self.search.set_margin(p.lubrication.map_or(0.0, |l| l.cutoff));
        self.search.search_periodic_into(&self.discs, &self.periodicity, &mut self.neighbours);
        for &(i, j) in &self.neighbours.pairs {
            let (a, b) = (&self.discs[i], &self.discs[j]);
            // B's centre as seen from A: its nearest periodic image.
            let b_seen = a.position + self.periodicity.min_image(b.position - a.position);
            let (normal, distance) = centre_normal(a.position, b_seen);
            let overlap = a.radius() + b.radius() - distance;
            let arm_a = (a.radius() - 0.5 * overlap) * normal;
            let arm_b = -(b.radius() - 0.5 * overlap) * normal;
            let point = a.position + arm_a;
            let relative = b.velocity_at(b.position + arm_b) - a.velocity_at(point);
            let key = (Body::Disc(i), j);
            let mut xi = self.previous_history.remove(&key).unwrap_or_else(Vector::zeros);
            let force = p.disc_contact.force(overlap, normal, relative, &mut xi, dt_history);
            let on_b = force.normal * normal + force.tangential;
            self.forces[j] += on_b;
            self.forces[i] -= on_b;
            self.torques[j] += cross(arm_b, force.tangential);
            self.torques[i] -= cross(arm_a, force.tangential);
            self.history.insert(key, xi);
            self.contacts.push(Contact {
                a: Body::Disc(i),
                b: j,
                normal,
                point,
                overlap,
                tangential_displacement: xi,
                force,
            });
        }

        // Disc–wall.
        let mut min_wall_gap = f64::INFINITY;
        let mut ledger = Ledger {
            forces: &mut self.forces,
            torques: &mut self.torques,
            history: &mut self.history,
            previous: &mut self.previous_history,
            contacts: &mut self.contacts,
            law: p.wall_contact,
            dt: dt_history,
        };
        for (i, d) in self.discs.iter().enumerate() {
            if !d.is_moving() {
                continue;
            }
            for (k, wall) in self.walls.iter().enumerate() {
                let gap = wall.signed_distance(d.position) - d.radius();
                min_wall_gap = min_wall_gap.min(gap);
                if gap < 0.0 {
                    ledger.surface(Body::Wall(k), i, d, -gap, wall.normal(), wall.velocity());
                }
            }
        }
        let min_obstacle_gap = obstacle_contacts(&mut ledger, &self.discs, &self.obstacles, &self.periodicity);
        self.wall_films.clear();
        self.wall_films.resize(self.walls.len(), Vector::zeros());
        if let Some(l) = &p.lubrication {
            let (near, films) = (&self.neighbours.near, &mut self.wall_films);
            lubrication::apply(l, &self.discs, &self.walls, near, &self.periodicity, &mut self.forces, films, dt);
        }
        // Contacts that opened are dropped with the previous map.
        self.previous_history.clear();

        let min_gap = self.neighbours.min_gap.min(min_wall_gap).min(min_obstacle_gap);
        StepStats {
            contacts: self.contacts.len(),
            max_contacts: self.contacts.len(),
            min_gap,
            max_overlap: (-min_gap).max(0.0),
        }
    }

    /// The fixed obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The periodic axes.
    pub fn periodicity(&self) -> &Periodicity {
        &self.periodicity
    }

    /// Force (N) wall `k` exerts on the discs through lubrication films at the last evaluation
    /// (zero without the correction or out of range).
    pub fn wall_film_force(&self, k: usize) -> Vector {
        self.wall_films.get(k).copied().unwrap_or_else(Vector::zeros)
    }

    /// The discs.
    /// Heap bytes of the discs, bodies, per-disc forces, contacts, contact history and the
    /// neighbour search.
    pub fn heap_bytes(&self) -> usize {
        use crate::memory::{map_bytes, vec_bytes};
        vec_bytes(&self.discs)
            + vec_bytes(&self.walls)
            + vec_bytes(&self.obstacles)
            + vec_bytes(&self.outlets)
            + vec_bytes(&self.removals)
            + vec_bytes(&self.forces)
            + vec_bytes(&self.torques)
            + map_bytes(&self.history)
            + map_bytes(&self.previous_history)
            + vec_bytes(&self.contacts)
            + self.search.heap_bytes()
            + vec_bytes(&self.neighbours.pairs)
            + vec_bytes(&self.neighbours.near)
            + vec_bytes(&self.wall_films)
    }

    pub fn discs(&self) -> &[Disc] {
        &self.discs
    }

    /// Mutable access to the discs (e.g. to place or kick them); the forces are re-evaluated
    /// at the next step, the contact history is kept.
    pub fn discs_mut(&mut self) -> &mut [Disc] {
        self.forces_current = false;
        &mut self.discs
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The parameters.
    pub fn params(&self) -> &DemParams {
        &self.params
    }

    /// Replaces the parameters (validated); forces are re-evaluated at the next step.
    pub fn set_params(&mut self, params: DemParams) -> Result<(), DemError> {
        params.validate()?;
        self.params = params;
        self.forces_current = false;
        Ok(())
    }

    /// The contacts found by the last force evaluation.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Force (N) and torque (N·m) on disc `i` from gravity, damping and contacts at the last
    /// evaluation (external loads not included); `None` for an index out of range.
    pub fn internal_load(&self, i: usize) -> Option<ExternalLoad> {
        Some(ExternalLoad::new(*self.forces.get(i)?, *self.torques.get(i)?))
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of completed steps.
    pub fn step_count(&self) -> u64 {
        self.steps
    }

    /// Bookkeeping of the last step.
    pub fn last_stats(&self) -> StepStats {
        self.last_stats
    }

    /// Total kinetic energy Σ ½ m v² + ½ I ω² (J) of the movable discs.
    pub fn kinetic_energy(&self) -> f64 {
        self.discs.iter().map(Disc::kinetic_energy).sum()
    }

    /// Energy stored in the contact springs Σ ½ k_n δ² + ½ k_t |ξ|² (J) at the last evaluation.
    pub fn elastic_energy(&self) -> f64 {
        self.contacts
            .iter()
            .map(|c| {
                let params = match c.a {
                    Body::Disc(_) => &self.params.disc_contact,
                    Body::Wall(_) | Body::Obstacle(_) => &self.params.wall_contact,
                };
                0.5 * params.normal_stiffness * c.overlap * c.overlap
                    + 0.5 * params.tangential_stiffness * c.tangential_displacement.norm_squared()
            })
            .sum()
    }

    /// Total linear momentum Σ m v (kg·m/s) of the movable discs.
    pub fn momentum(&self) -> Vector {
        self.discs.iter().filter(|d| d.is_moving()).map(|d| d.mass() * d.velocity).sum()
    }

    /// Total angular momentum about `origin` (kg·m²/s), Σ m (x − o) × v + I ω, of the movable
    /// discs.
    pub fn angular_momentum(&self, origin: Vector) -> f64 {
        self.discs
            .iter()
            .filter(|d| d.is_moving())
            .map(|d| d.mass() * cross(d.position - origin, d.velocity) + d.moment_of_inertia() * d.angular_velocity)
            .sum()
    }

    /// The smallest explicit stability limit 2 √(m_eff/k) (s) over the movable discs, for
    /// disc–disc (m_eff = m/2, the lightest pair) and disc–wall or disc–obstacle (m_eff = m)
    /// contacts, with
    /// k the larger of k_n and k_t; +∞ without stiffness. Steps should be ≲ 1/10 of it.
    pub fn critical_time_step(&self) -> f64 {
        let lightest = self.discs.iter().filter(|d| d.is_moving()).map(Disc::mass).fold(f64::INFINITY, f64::min);
        if !lightest.is_finite() {
            return f64::INFINITY;
        }
        let limit = |m_eff: f64, c: &ContactParams| {
            let k = c.normal_stiffness.max(c.tangential_stiffness);
            if k > 0.0 {
                super::critical_time_step(m_eff, k)
            } else {
                f64::INFINITY
            }
        };
        let pair = if self.discs.len() > 1 {
            limit(effective_mass(lightest, lightest), &self.params.disc_contact)
        } else {
            f64::INFINITY
        };
        let wall = if self.walls.is_empty() && self.obstacles.is_empty() {
            f64::INFINITY
        } else {
            limit(lightest, &self.params.wall_contact)
        };
        pair.min(wall)
    }
}
