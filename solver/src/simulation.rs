//! The run assembled from a checked scene: only what the scene asks for is built (no forcing
//! term without a body force, no solid mask without obstacles), then stepped with observers.

use crate::coupling::{CoupledDiscs, CouplingError, PsmParams};
use crate::fluid::curved::Interpolation;
use crate::fluid::{
    default_magic, Bgk, CollisionOperator, Divergence, Fluid, Kbc, Mrt, Shape, SideCondition, Sides, Trt,
    VelocityProfile, MRT_ODD_RATIO, TRT_ODD_RATIO,
};
use crate::particles::{
    ContactParams, DemError, DemParams, DemSystem, Disc, Obstacle, Outlet, Periodicity, Removal, Side, Vector, Wall,
};
use crate::real::Real;
use crate::scene::{
    BounceBackInterpolation, BoundarySpec, CheckedScene, CollisionSpec, CouplingMethod, Derived, ObstacleSpec,
    Precision, TimeProfile, WallTreatment,
};
use crate::units::UnitSystem;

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
    /// Inflow ramp length in steps (0: none).
    ramp_steps: f64,
    /// The velocity sides' amplitude in time, when they follow a profile.
    inflow_profile: Option<TimeProfile>,
    /// The body force (lattice) and its amplitude in time, when it follows a profile.
    force_profile: Option<([f64; 2], TimeProfile)>,
    /// Moving discs and their coupling; `None` for a scene without particles (bare kernel).
    pub particles: Option<CoupledDiscs>,
}

/// A simulation in the precision its scene asks for.
pub enum AnySimulation {
    F32(Simulation<f32>),
    F64(Simulation<f64>),
}

impl AnySimulation {
    pub fn from_scene(checked: &CheckedScene) -> Result<Self, SimulationError> {
        Ok(match checked.scene().precision {
            Precision::F32 => AnySimulation::F32(Simulation::from_scene(checked)?),
            Precision::F64 => AnySimulation::F64(Simulation::from_scene(checked)?),
        })
    }
}

impl<T: Real> Simulation<T> {
    /// Assembles the run a checked scene describes.
    pub fn from_scene(checked: &CheckedScene) -> Result<Self, SimulationError> {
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
        let mut shapes = Vec::new();
        for (k, o) in s.obstacles.iter().enumerate() {
            let l = |p: [f64; 2]| [units.length_to_lattice(p[0]), units.length_to_lattice(p[1])];
            match o {
                ObstacleSpec::Circle { center, radius, treatment } => {
                    if *treatment != WallTreatment::Staircase {
                        return Err(SimulationError::Unsupported {
                            field: format!("obstacles[{k}].treatment"),
                            message: format!("{treatment:?} is not assembled by this build; use \"staircase\""),
                        });
                    }
                    shapes.push(Shape::Circle { center: l(*center), radius: units.length_to_lattice(*radius) });
                }
                ObstacleSpec::Rectangle { min, max } => shapes.push(Shape::Rectangle { min: l(*min), max: l(*max) }),
            }
        }
        let solid = (!shapes.is_empty()).then(|| crate::fluid::obstacle::solid_mask(nx, ny, &shapes));
        let particles =
            if s.particles.is_empty() { None } else { Some(assemble_particles(checked, &sides, solid.clone())?) };
        // Body force density on the fluid: ρ_f g in lattice units is just the lattice
        // acceleration (lattice ρ = 1).
        let force = s
            .body_force
            .filter(|g| g[0] != 0.0 || g[1] != 0.0)
            .map(|g| [units.acceleration_to_lattice(g[0]), units.acceleration_to_lattice(g[1])]);
        let op = collision_operator::<T>(&s.collision, d.tau);
        let mut fluid = Fluid::new(nx, ny, op, &sides, solid, force);
        let u0 = [units.velocity_to_lattice(s.initial_velocity[0]), units.velocity_to_lattice(s.initial_velocity[1])];
        if u0 != [0.0, 0.0] {
            fluid.initialise(|_, _| (1.0, u0[0], u0[1]));
        }
        if let Some(field) = &s.initial_field {
            let amplitude = match field {
                crate::initial_field::InitialField::TaylorGreen { amplitude } => units.velocity_to_lattice(*amplitude),
            };
            fluid.initialise_populations(|i, j| field.populations(i, j, nx, ny, d.tau, amplitude));
        }
        // `check` made every velocity side share one ramp or profile.
        let (ramp, inflow_profile) = [&b.west, &b.east, &b.south, &b.north]
            .iter()
            .find_map(|x| match x {
                BoundarySpec::Velocity { ramp, profile, .. } => Some((*ramp, profile.clone())),
                _ => None,
            })
            .unwrap_or((0.0, None));
        let ramp_steps = units.time_to_steps(ramp);
        let force_profile = s.body_force_profile.clone().zip(force);
        let force_profile = force_profile.map(|(p, f)| (f, p));
        let mut sim = Self { fluid, units, derived: d.clone(), ramp_steps, inflow_profile, force_profile, particles };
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
        if self.ramp_steps > 0.0 {
            let t = (self.fluid.steps() as f64 / self.ramp_steps).min(1.0);
            let s = (0.5 * std::f64::consts::PI * t).sin();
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
        crate::scene::Memory {
            populations: populations as f64,
            masks: (mask + copy) as f64,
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
    pub fn step(&mut self) -> Result<(), SimulationError> {
        self.update_ramp();
        match &mut self.particles {
            None => self.fluid.step()?,
            Some(p) => p.step(&mut self.fluid)?,
        }
        Ok(())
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
        mut progress: impl FnMut(u64, u64),
    ) -> Result<(), SimulationError> {
        let total = self.derived.steps;
        let every = every.max(1);
        let tick = (total / 100).max(1);
        for o in observers.iter_mut() {
            o.observe(self);
        }
        while self.fluid.steps() < total {
            self.step()?;
            let n = self.fluid.steps();
            if n.is_multiple_of(every) || n == total {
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
        .with_global_damping(dem.global_damping, 0.0);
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
