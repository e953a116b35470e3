//! The run assembled from a checked scene: only what the scene asks for is built (no forcing
//! term without a body force, no solid mask without obstacles), then stepped with observers.

use crate::coupling::{CoupledDiscs, CouplingError, PsmParams};
use crate::fluid::curved::Interpolation;
use crate::fluid::{
    default_magic, Bgk, CollisionOperator, Divergence, Fluid, Kbc, Mrt, SideCondition, Sides, Trt, VelocityProfile,
    MRT_ODD_RATIO, TRT_ODD_RATIO,
};
use crate::particles::{
    ContactParams, DemError, DemParams, DemSystem, Disc, Lubrication, Obstacle, Outlet, Periodicity, Removal, Side,
    Vector, Wall,
};
use crate::real::Real;
use crate::scene::{
    BounceBackInterpolation, BoundarySpec, CheckedScene, CollisionSpec, CouplingMethod, Derived, ObstacleSpec,
    Precision, Scene, TimeProfile,
};
use crate::units::UnitSystem;

mod obstacles;
mod state;
mod window;
use crate::grid_sequencing::SavedState;
use crate::steady::SteadyState;
pub use obstacles::{ObstacleInfo, ObstacleLoad};

/// Why a simulation stopped or could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum SimulationError {
    Diverged(Divergence),
    /// The DEM refused a parameter or diverged.
    Dem(DemError),
    /// The scene asks for something this build cannot assemble (field, reason).
    Unsupported {
        field: String,
        message: String,
    },
}

impl std::fmt::Display for SimulationError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimulationError::Diverged(d) => write!(f, "{d}"),
            SimulationError::Dem(e) => write!(f, "{e}"),
            SimulationError::Unsupported { field, message } => write!(f, "scene field `{field}`: {message}"),
        }
    }
}

impl std::error::Error for SimulationError {}

impl From<CouplingError> for SimulationError {
    fn from(e: CouplingError) -> Self {
        match e {
            CouplingError::Fluid(d) => SimulationError::Diverged(d),
            CouplingError::Dem(e) => SimulationError::Dem(e),
        }
    }
}

impl From<Divergence> for SimulationError {
    fn from(d: Divergence) -> Self {
        SimulationError::Diverged(d)
    }
}

/// Something that samples a running simulation (time series, probes, snapshots).
pub trait Observer<T: Real> {
    fn observe(&mut self, sim: &Simulation<T>);
}

/// The collision operator a scene asks for at relaxation time `tau`.
pub fn collision_operator<T: Real>(spec: &CollisionSpec, tau: f64) -> CollisionOperator<T> {
    match spec {
        CollisionSpec::Bgk => CollisionOperator::Bgk(Bgk::new(tau)),
        CollisionSpec::Trt { magic } => {
            CollisionOperator::Trt(Trt::new(tau, magic.unwrap_or_else(|| default_magic(tau, TRT_ODD_RATIO))))
        }
        CollisionSpec::Mrt { s_e, s_eps, s_q, magic } => {
            let magic = magic.unwrap_or_else(|| default_magic(tau, MRT_ODD_RATIO));
            let s_q = s_q.unwrap_or_else(|| Mrt::<T>::s_q_from_magic(tau, magic));
            CollisionOperator::Mrt(Mrt::new(tau, *s_e, *s_eps, s_q))
        }
        CollisionSpec::Kbc => CollisionOperator::Kbc(Kbc::new(tau)),
    }
}

fn side(spec: &BoundarySpec, units: &UnitSystem, rho_ref: f64) -> SideCondition {
    let v = |u: [f64; 2]| [units.velocity_to_lattice(u[0]), units.velocity_to_lattice(u[1])];
    match spec {
        BoundarySpec::Periodic => SideCondition::Periodic,
        BoundarySpec::Wall => SideCondition::Wall,
        BoundarySpec::MovingWall { velocity } => SideCondition::MovingWall { velocity: v(*velocity) },
        BoundarySpec::Velocity { velocity: Some(u), .. } => {
            SideCondition::Velocity { profile: VelocityProfile::Uniform(v(*u)) }
        }
        BoundarySpec::Velocity { peak, .. } => SideCondition::Velocity {
            profile: VelocityProfile::Parabolic { peak: units.velocity_to_lattice(peak.unwrap_or(0.0)) },
        },
        BoundarySpec::Pressure { density } => SideCondition::Pressure { density: density / rho_ref },
        BoundarySpec::Outflow { density } => SideCondition::Outflow { density: density / rho_ref },
    }
}

/// A fluid run (particles are coupled in by the coupling module) in precision `T`.
pub struct Simulation<T: Real> {
    pub fluid: Fluid<T>,
    pub units: UnitSystem,
    pub derived: Derived,
    /// Inflow ramp length (s; 0: none).
    ramp: f64,
    /// The velocity sides' amplitude in time, when they follow a profile.
    inflow_profile: Option<TimeProfile>,
    /// The body force (lattice) and its amplitude in time, when it follows a profile.
    force_profile: Option<([f64; 2], TimeProfile)>,
    /// Moving discs and their coupling; `None` for a scene without particles (bare kernel).
    pub particles: Option<CoupledDiscs>,
    /// The fixed obstacles' walls and the load on each in the last step.
    obstacles: obstacles::Obstacles<T>,
    /// The steady-state filter and stop rule of the scene's `steady` section (one plain
    /// struct: what a checkpoint keeps).
    pub steady: Option<SteadyState<T>>,
    /// Drag and lift coefficient per lattice force, 2/(ρ U² L) in lattice units, when the
    /// scene states `velocity_scale` and `length_scale`.
    coefficient: Option<f64>,
    /// The scene's moving window and its travel so far.
    window: Option<window::Window>,
}

/// A simulation in the precision its scene asks for.
pub enum AnySimulation {
    F32(Simulation<f32>),
    F64(Simulation<f64>),
}

impl AnySimulation {
    pub fn from_scene(checked: &CheckedScene) -> Result<Self, SimulationError> {
        Self::from_scene_with_state(checked, None)
    }

    /// As [`Simulation::from_scene_with_state`].
    pub fn from_scene_with_state(checked: &CheckedScene, state: Option<&SavedState>) -> Result<Self, SimulationError> {
        Ok(match checked.scene().precision {
            Precision::F32 => AnySimulation::F32(Simulation::from_scene_with_state(checked, state)?),
            Precision::F64 => AnySimulation::F64(Simulation::from_scene_with_state(checked, state)?),
        })
    }

    /// As [`Simulation::from_scene_to_resume`].
    pub fn from_scene_to_resume(checked: &CheckedScene) -> Result<Self, SimulationError> {
        Ok(match checked.scene().precision {
            Precision::F32 => AnySimulation::F32(Simulation::from_scene_to_resume(checked)?),
            Precision::F64 => AnySimulation::F64(Simulation::from_scene_to_resume(checked)?),
        })
    }
}

impl<T: Real> Simulation<T> {
    /// Assembles the run a checked scene describes (one without `initial_state`).
    pub fn from_scene(checked: &CheckedScene) -> Result<Self, SimulationError> {
        Self::from_scene_with_state(checked, None)
    }

    /// Assembles the run a checked scene describes; `state` is the saved state its
    /// `initial_state` names, read by the caller.
    pub fn from_scene_with_state(checked: &CheckedScene, state: Option<&SavedState>) -> Result<Self, SimulationError> {
        Self::assemble(checked, state, false)
    }

    /// Assembles the run a checked scene describes, to be continued from a checkpoint
    /// ([`import_state`](Self::import_state)) before its first step: the checkpoint replaces
    /// the fluid's state, so the saved state `initial_state` names is not needed (its run may
    /// be gone) and the fluid starts from the scene's other initial fields meanwhile.
    pub fn from_scene_to_resume(checked: &CheckedScene) -> Result<Self, SimulationError> {
        Self::assemble(checked, None, true)
    }

    fn assemble(checked: &CheckedScene, state: Option<&SavedState>, resuming: bool) -> Result<Self, SimulationError> {
        let s = checked.scene();
        let units = checked.units();
        let d = checked.derived();
        let [nx, ny] = s.lattice.nodes;
        let b = &s.boundaries;
        let sides = Sides {
            west: side(&b.west, &units, s.fluid.density),
            east: side(&b.east, &units, s.fluid.density),
            south: side(&b.south, &units, s.fluid.density),
            north: side(&b.north, &units, s.fluid.density),
        };
        let periodic = [sides.west == SideCondition::Periodic, sides.south == SideCondition::Periodic];
        let mut obstacles = obstacles::Obstacles::<T>::new(s, &units, periodic);
        let solid = obstacles.solid.clone();
        let particles =
            if s.particles.is_empty() { None } else { Some(assemble_particles(checked, &sides, solid.clone())?) };
        // Body force density on the fluid: ρ_f g in lattice units is just the lattice
        // acceleration (lattice ρ = 1).
        let force = s
            .body_force
            .filter(|g| g[0] != 0.0 || g[1] != 0.0)
            .map(|g| [units.acceleration_to_lattice(g[0]), units.acceleration_to_lattice(g[1])]);
        let op = collision_operator::<T>(&s.collision, d.tau);
        let links = std::mem::take(&mut obstacles.links);
        let mut fluid = if links.is_empty() {
            Fluid::new(nx, ny, op, &sides, solid, force)
        } else {
            Fluid::with_links(nx, ny, op, &sides, solid, force, links)
        };
        // Before the state is set, so that each value is rounded once in the stored form.
        if checked.zero_centred_storage() {
            fluid
                .zero_centre()
                .map_err(|e| SimulationError::Unsupported { field: "precision".into(), message: e.into() })?;
        }
        let u0 = [units.velocity_to_lattice(s.initial_velocity[0]), units.velocity_to_lattice(s.initial_velocity[1])];
        if u0 != [0.0, 0.0] {
            fluid.initialise(|_, _| (1.0, u0[0], u0[1]));
        }
        if let Some(field) = &s.initial_field {
            let amplitude = match field {
                crate::initial_field::InitialField::TaylorGreen { amplitude } => units.velocity_to_lattice(*amplitude),
                crate::initial_field::InitialField::Poiseuille => 0.0,
            };
            match field {
                crate::initial_field::InitialField::Poiseuille => {
                    // The developed profile of the body force between the south and north walls.
                    let g = force.map(|f| f[0]).unwrap_or(0.0);
                    let (h, nu) = (ny as f64, d.viscosity_lattice);
                    fluid.initialise(|_, j| {
                        let y = j as f64 + 0.5;
                        (1.0, g * y * (h - y) / (2.0 * nu), 0.0)
                    });
                }
                _ => fluid.initialise_populations(|i, j| field.populations(i, j, nx, ny, d.tau, amplitude)),
            }
        }
        match (&s.initial_state, state) {
            (Some(_), Some(st)) => {
                if !st.same_domain([nx, ny], units.dx) {
                    return Err(SimulationError::Unsupported {
                        field: "initial_state.from_run".into(),
                        message: format!(
                            "the saved state spans {} × {} m, the scene {} × {} m",
                            st.nodes[0] as f64 * st.dx,
                            st.nodes[1] as f64 * st.dx,
                            nx as f64 * units.dx,
                            ny as f64 * units.dx
                        ),
                    });
                }
                fluid.initialise_populations(|i, j| st.populations_for(units.dx, units.dt, d.tau, i, j));
            }
            (Some(_), None) if !resuming => {
                return Err(SimulationError::Unsupported {
                    field: "initial_state.from_run".into(),
                    message: "the saved state was not read (run the scene with `lbdem run`)".into(),
                })
            }
            _ => {}
        }
        // `check` made every velocity side share one ramp or profile.
        let (ramp, inflow_profile) = [&b.west, &b.east, &b.south, &b.north]
            .iter()
            .find_map(|x| match x {
                BoundarySpec::Velocity { ramp, profile, .. } => Some((*ramp, profile.clone())),
                _ => None,
            })
            .unwrap_or((0.0, None));
        let force_profile = s.body_force_profile.clone().zip(force);
        let force_profile = force_profile.map(|(p, f)| (f, p));
        let steady = s.steady.as_ref().map(|spec| SteadyState::new(spec, nx, units.dt, fluid.populations()));
        let coefficient = s.velocity_scale.zip(s.length_scale).map(|(u, l)| {
            let (u, l) = (units.velocity_to_lattice(u), units.length_to_lattice(l));
            (u, l)
        });
        let coefficient = coefficient.map(|(u, l)| 2.0 / (u * u * l));
        let mut sim = Self {
            fluid,
            units,
            derived: d.clone(),
            ramp,
            inflow_profile,
            force_profile,
            particles,
            obstacles,
            steady,
            coefficient,
            window: s.moving_window.as_ref().map(window::Window::new),
        };
        sim.update_ramp();
        // Until the first step the state is that of t = 0, and so is the force read with it.
        if let Some((f, p)) = &sim.force_profile {
            let k = p.factor(0.0);
            sim.fluid.set_force([f[0] * k, f[1] * k]);
        }
        Ok(sim)
    }

    /// Sets the time-dependent amplitudes for the step that starts now.
    fn update_ramp(&mut self) {
        if self.ramp > 0.0 {
            // sin²(π t / 2T) at the end of the step, t = t_{n+1}.
            let t = (self.fluid.steps() + 1) as f64 * self.units.dt;
            let s = if t >= self.ramp { 1.0 } else { (0.5 * std::f64::consts::PI * t / self.ramp).sin() };
            self.fluid.set_inflow_scale(s * s);
        }
        // The step from t_n to t_{n+1} streams links during (t_n, t_{n+1}) and collides at
        // t_{n+1}; the stored post-collision state is that of t_{n+1}, so the force it and
        // the velocity read from it (u = (Σ f* c − F/2)/ρ) take is F(t_{n+1}), and the walls'
        // and inlets' data are taken at the links' midpoint t_n + Δt/2.
        let n = self.fluid.steps() as f64;
        if let Some(p) = &self.inflow_profile {
            self.fluid.set_inflow_scale(p.factor((n + 0.5) * self.units.dt));
        }
        if let Some((f, p)) = &self.force_profile {
            let k = p.factor((n + 1.0) * self.units.dt);
            self.fluid.set_force([f[0] * k, f[1] * k]);
        }
    }

    /// The heap bytes the run holds now, by buffer, from the buffers' capacities (what
    /// [`Derived::memory`] estimates before the run).
    pub fn memory(&self) -> crate::scene::Memory {
        let [populations, mask, solid_nodes, links] = self.fluid.heap_bytes();
        let [copy, psm, dem] = self.particles.as_ref().map(|p| p.heap_bytes()).unwrap_or([0; 3]);
        let filter = self.steady.as_ref().map(|d| crate::memory::vec_bytes(&d.filtered)).unwrap_or(0);
        let inside = if self.obstacles.info.is_empty() { 0 } else { crate::memory::vec_bytes(&self.obstacles.inside) };
        crate::scene::Memory {
            populations: (populations + filter) as f64,
            masks: (mask + copy + inside) as f64,
            solid_nodes: solid_nodes as f64,
            links: links as f64,
            psm: psm as f64,
            dem: dem as f64,
        }
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.fluid.steps() as f64 * self.units.dt
    }

    /// One fluid step.
    ///
    /// The step forks and joins rayon tasks a few times; call it from a rayon worker (inside
    /// `ThreadPool::install` or `rayon::scope`, as `lbdem` does), not from a thread outside the
    /// pool, where each join puts the caller to sleep and wakes it again.
    pub fn step(&mut self) -> Result<(), SimulationError> {
        self.update_ramp();
        match (&mut self.particles, &mut self.obstacles.psm, self.steady.as_mut()) {
            (Some(p), _, _) => p.step(&mut self.fluid)?,
            (None, None, None) => self.fluid.step()?,
            (None, None, Some(d)) => self.fluid.step_with(|_, dst, _, _| d.apply(dst))?,
            (None, Some(psm), d) => psm.step_fluid(&mut self.fluid, |dst| {
                if let Some(d) = d {
                    d.apply(dst);
                }
            })?,
        }
        self.obstacles.update(self.fluid.last_source());
        if let Some(d) = self.steady.as_mut() {
            let fx = self.obstacles.last.first().map(|l| l.force[0]).unwrap_or(f64::NAN);
            d.history.push(self.coefficient.map(|c| c * fx).unwrap_or(fx));
        }
        self.follow_window();
        Ok(())
    }

    /// Whether the `steady` stop rule holds now (never without one).
    pub fn steady_reached(&self) -> bool {
        self.steady.as_ref().is_some_and(|d| d.reached(self.fluid.steps(), self.units.dt))
    }

    /// The load on each obstacle (scene order) in the last step, lattice units.
    pub fn obstacle_loads(&self) -> &[ObstacleLoad] {
        &self.obstacles.last
    }

    /// How each obstacle sits on the lattice.
    pub fn obstacle_info(&self) -> &[ObstacleInfo] {
        &self.obstacles.info
    }

    /// Drag and lift coefficients [C_x, C_y] = 2F/(ρ U² L) of each obstacle in the last
    /// step, when the scene states `velocity_scale` U and `length_scale` L.
    pub fn obstacle_coefficients(&self) -> Option<Vec<[f64; 2]>> {
        (0..self.obstacles.last.len()).map(|k| self.obstacle_coefficient(k)).collect()
    }

    /// As [`Simulation::obstacle_coefficients`] for obstacle `k` (`None` also if there is none).
    pub fn obstacle_coefficient(&self, k: usize) -> Option<[f64; 2]> {
        let (c, l) = (self.coefficient?, self.obstacles.last.get(k)?);
        Some([c * l.force[0], c * l.force[1]])
    }

    /// Whether the centre of node (x, y) lies inside an obstacle (PSM ones included).
    pub fn inside_obstacle(&self, x: usize, y: usize) -> bool {
        self.obstacles.inside.get(y * self.fluid.layout().nx() + x).copied().unwrap_or(false)
    }

    /// The current state, to start another run from (`initial_state`).
    pub fn saved_state(&self) -> SavedState {
        let l = self.fluid.layout();
        let inside =
            if self.obstacles.inside.is_empty() { vec![false; l.nx() * l.ny()] } else { self.obstacles.inside.clone() };
        SavedState::of(&self.fluid, self.units.dx, self.units.dt, self.derived.tau, inside)
    }

    /// The discs that left through an open side so far (empty without particles).
    pub fn removed_discs(&self) -> &[Removal] {
        self.particles.as_ref().map(|p| p.removals()).unwrap_or(&[])
    }

    /// Runs to the scene's duration, calling each observer at the start and every `every`
    /// steps, and `progress(done, total)` about a hundred times.
    pub fn run(
        &mut self,
        observers: &mut [&mut dyn Observer<T>],
        every: u64,
        progress: impl FnMut(u64, u64),
    ) -> Result<(), SimulationError> {
        for o in observers.iter_mut() {
            o.observe(self);
        }
        let total = self.derived.steps;
        self.run_until(observers, every, total, progress)
    }

    /// As [`run`](Self::run) from the current step up to step `until` (at most the scene's
    /// last), without the call at the start: a run cut into pieces (checkpoints, a resumed
    /// run) calls the observers at the same steps as one uninterrupted run.
    pub fn run_until(
        &mut self,
        observers: &mut [&mut dyn Observer<T>],
        every: u64,
        until: u64,
        mut progress: impl FnMut(u64, u64),
    ) -> Result<(), SimulationError> {
        let total = self.derived.steps;
        let until = until.min(total);
        let every = every.max(1);
        let tick = (total / 100).max(1);
        while self.fluid.steps() < until && !self.steady_reached() {
            self.step()?;
            let n = self.fluid.steps();
            if n.is_multiple_of(every) || n == total || self.steady_reached() {
                for o in observers.iter_mut() {
                    o.observe(self);
                }
            }
            if n.is_multiple_of(tick) || n == total {
                progress(n, total);
            }
        }
        Ok(())
    }

    /// Density (kg/m³) and velocity (m/s) at a point (m), bilinear between node centres.
    pub fn probe(&self, p: [f64; 2]) -> (f64, [f64; 2]) {
        let l = self.fluid.layout();
        let gx = (self.units.length_to_lattice(p[0]) - 0.5).clamp(0.0, (l.nx() - 1) as f64);
        let gy = (self.units.length_to_lattice(p[1]) - 0.5).clamp(0.0, (l.ny() - 1) as f64);
        let (x0, y0) = (gx.floor() as usize, gy.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(l.nx() - 1), (y0 + 1).min(l.ny() - 1));
        let (tx, ty) = (gx - x0 as f64, gy - y0 as f64);
        let mut rho = 0.0;
        let mut u = [0.0; 2];
        for (x, y, w) in
            [(x0, y0, (1.0 - tx) * (1.0 - ty)), (x1, y0, tx * (1.0 - ty)), (x0, y1, (1.0 - tx) * ty), (x1, y1, tx * ty)]
        {
            rho += w * self.fluid.density(x, y);
            let v = self.fluid.velocity(x, y);
            u[0] += w * v[0];
            u[1] += w * v[1];
        }
        (self.units.density_to_si(rho), [self.units.velocity_to_si(u[0]), self.units.velocity_to_si(u[1])])
    }
}

/// The DEM discs, walls and PSM coupling of a checked scene with particles. DEM walls sit on
/// the domain edges of the `wall` and `moving_wall` sides (where the fluid's halfway
/// bounce-back walls are; a moving wall slides with the side's velocity), the scene's
/// obstacles are DEM obstacles with the walls' contact law, periodic sides wrap the
/// discs, and open sides (`velocity`, `pressure`, `outflow`) are DEM outlets. Stiffness and damping are for discs of `dem.thickness`, so the hydrodynamic loads
/// are multiplied by it (see [`CoupledDiscs`]).
fn assemble_particles(
    checked: &CheckedScene,
    sides: &Sides,
    solid: Option<Vec<bool>>,
) -> Result<CoupledDiscs, SimulationError> {
    let s = checked.scene();
    let units = checked.units();
    let dem = s.dem.as_ref().ok_or_else(|| SimulationError::Unsupported {
        field: "dem".into(),
        message: "is required when `particles` are given".into(),
    })?;
    let t = dem.thickness;
    let mut discs = Vec::with_capacity(s.particles.len());
    for p in &s.particles {
        let mut d = Disc::new(Vector::new(p.center[0], p.center[1]), p.radius, p.density)
            .and_then(|d| d.with_thickness(t))
            .and_then(|d| d.with_velocity(Vector::new(p.velocity[0], p.velocity[1])))
            .and_then(|d| d.with_angular_velocity(p.angular_velocity))
            .map_err(SimulationError::Dem)?;
        if p.fixed {
            d = d.fixed();
        } else if p.density < crate::particles::virtual_mass::BELOW_RATIO * s.fluid.density {
            d = d
                .with_virtual_mass(crate::particles::virtual_mass::COEFFICIENT, s.fluid.density)
                .map_err(SimulationError::Dem)?;
        }
        discs.push(d);
    }
    let contact = ContactParams::new(
        dem.normal_stiffness,
        dem.tangential_stiffness,
        dem.normal_damping,
        dem.tangential_damping,
        dem.friction,
    )
    .map_err(SimulationError::Dem)?;
    let params = DemParams::new(contact)
        .with_gravity(Vector::new(s.gravity[0], s.gravity[1]))
        .with_fluid_density(s.fluid.density)
        .with_global_damping(dem.global_damping, 0.0)
        .with_lubrication(lubrication(s, &units, checked.derived().tau)?);
    let [nx, ny] = s.lattice.nodes;
    let (lx, ly) = (nx as f64 * units.dx, ny as f64 * units.dx);
    let mut walls = Vec::new();
    let candidates = [
        (&sides.west, Vector::new(0.0, 0.0), Vector::new(1.0, 0.0)),
        (&sides.east, Vector::new(lx, 0.0), Vector::new(-1.0, 0.0)),
        (&sides.south, Vector::new(0.0, 0.0), Vector::new(0.0, 1.0)),
        (&sides.north, Vector::new(0.0, ly), Vector::new(0.0, -1.0)),
    ];
    for (side, point, normal) in candidates {
        let velocity = match side {
            SideCondition::Wall => Vector::zeros(),
            // The fluid's wall velocity is in lattice units.
            SideCondition::MovingWall { velocity: u } => {
                Vector::new(units.velocity_to_si(u[0]), units.velocity_to_si(u[1]))
            }
            _ => continue,
        };
        walls.push(Wall::new(point, normal).and_then(|w| w.with_velocity(velocity)).map_err(SimulationError::Dem)?);
    }
    let obstacles = s
        .obstacles
        .iter()
        .map(|o| match o {
            ObstacleSpec::Circle { center, radius, .. } => Obstacle::circle(Vector::new(center[0], center[1]), *radius),
            ObstacleSpec::Rectangle { min, max } => {
                Obstacle::rectangle(Vector::new(min[0], min[1]), Vector::new(max[0], max[1]))
            }
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(SimulationError::Dem)?;
    let periodicity = Periodicity::new(
        (sides.west == SideCondition::Periodic).then_some((0.0, lx)),
        (sides.south == SideCondition::Periodic).then_some((0.0, ly)),
    )
    .map_err(SimulationError::Dem)?;
    // Open sides: a disc whose centre crosses one is removed from the DEM and the PSM map.
    let mut outlets = Vec::new();
    for (side, spec, at) in [
        (Side::West, &sides.west, 0.0),
        (Side::East, &sides.east, lx),
        (Side::South, &sides.south, 0.0),
        (Side::North, &sides.north, ly),
    ] {
        if matches!(
            spec,
            SideCondition::Velocity { .. } | SideCondition::Pressure { .. } | SideCondition::Outflow { .. }
        ) {
            outlets.push(Outlet::new(side, at).map_err(SimulationError::Dem)?);
        }
    }
    let system = DemSystem::new(discs, walls, params)
        .map_err(SimulationError::Dem)?
        .with_obstacles(obstacles)
        .with_periodicity(periodicity)
        .with_outlets(outlets);
    let psm = PsmParams { weighting: s.coupling.weighting, solid_collision: s.coupling.solid_collision };
    let periodic = [sides.west == SideCondition::Periodic, sides.south == SideCondition::Periodic];
    let coupled = CoupledDiscs::new(system, psm, periodic, units, t, checked.derived().dem_substeps, solid);
    Ok(match s.coupling.method {
        CouplingMethod::Psm => coupled,
        CouplingMethod::MomentumExchange => coupled.with_momentum_exchange(match s.coupling.interpolation {
            Some(BounceBackInterpolation::Quadratic) => Interpolation::Quadratic,
            _ => Interpolation::Linear,
        }),
    })
}

/// The scene's lubrication correction in SI units (μ = ρ_f ν, gaps in metres), if any.
fn lubrication(s: &Scene, units: &UnitSystem, tau: f64) -> Result<Option<Lubrication>, SimulationError> {
    let Some(l) = &s.coupling.lubrication else { return Ok(None) };
    let mu = s.fluid.density * units.viscosity_to_si(crate::units::viscosity_from_tau(tau));
    Lubrication::new(mu, l.cutoff * units.dx, l.min_gap * units.dx).map(Some).map_err(SimulationError::Dem)
}
