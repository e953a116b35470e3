//! The ParaView output of `lbdem run`: fluid snapshots (`.vti`: density, velocity) and disc
//! snapshots (`.vtp` points: radius, velocity, spin, hydrodynamic force) every
//! `output.vtk_every`, listed with their times in `fluid.pvd` and `discs.pvd`. SI units.

use crate::report::write_atomic;
use crate::vtk::{self, Array, Encoding, Values};
use solver::simulation::{Observer, Simulation};
use solver::Real;
use std::path::{Path, PathBuf};

/// The fluid's density (kg/m³) and velocity (m/s, three components with z = 0) at every node,
/// as a `.vti` document.
pub fn fluid_document<T: Real>(sim: &Simulation<T>, encoding: Encoding) -> Vec<u8> {
    let l = *sim.fluid.layout();
    let mut rho = Vec::with_capacity(l.nx() * l.ny());
    let mut vel = Vec::with_capacity(3 * l.nx() * l.ny());
    for y in 0..l.ny() {
        for x in 0..l.nx() {
            rho.push(sim.units.density_to_si(sim.fluid.density(x, y)));
            let u = sim.fluid.velocity(x, y);
            vel.extend([sim.units.velocity_to_si(u[0]), sim.units.velocity_to_si(u[1]), 0.0]);
        }
    }
    let arrays = [
        Array { name: "density", components: 1, values: Values::F64(&rho) },
        Array { name: "velocity", components: 3, values: Values::F64(&vel) },
    ];
    vtk::image_data(l.nx(), l.ny(), sim.units.dx, &arrays, encoding)
}

/// The discs still in the domain as points with radius (m), velocity (m/s), angular velocity
/// (rad/s, counter-clockwise) and the hydrodynamic force of the last fluid step (N, for the
/// scene's `dem.thickness`), as a `.vtp` document.
pub fn discs_document<T: Real>(sim: &Simulation<T>, encoding: Encoding) -> Vec<u8> {
    let (mut at, mut radius, mut velocity, mut spin, mut force) = (vec![], vec![], vec![], vec![], vec![]);
    if let Some(p) = &sim.particles {
        let loads = p.hydrodynamic_loads();
        for (k, d) in p.dem().discs().iter().enumerate().filter(|(_, d)| !d.is_removed()) {
            at.push([d.position.x, d.position.y]);
            radius.push(d.radius());
            velocity.extend([d.velocity.x, d.velocity.y, 0.0]);
            spin.push(d.angular_velocity);
            let f = loads.get(k).map(|l| [l.force.x, l.force.y]).unwrap_or([0.0; 2]);
            force.extend([f[0], f[1], 0.0]);
        }
    }
    let arrays = [
        Array { name: "radius", components: 1, values: Values::F64(&radius) },
        Array { name: "velocity", components: 3, values: Values::F64(&velocity) },
        Array { name: "angular_velocity", components: 1, values: Values::F64(&spin) },
        Array { name: "force", components: 3, values: Values::F64(&force) },
    ];
    vtk::points(&at, &arrays, encoding)
}

/// Writes a snapshot every `every` steps (and at the last step) under `dir/vtk/`, and the
/// collections after each, so that an interrupted run leaves a readable series.
pub struct Snapshots {
    dir: PathBuf,
    every: u64,
    total: u64,
    encoding: Encoding,
    discs: bool,
    fluid: Vec<(f64, String)>,
    particles: Vec<(f64, String)>,
    /// The first write error (an observer cannot return one); reported after the run.
    pub error: Option<String>,
}

impl Snapshots {
    pub fn new(dir: &Path, every: u64, total: u64, encoding: Encoding, discs: bool) -> Self {
        Self {
            dir: dir.to_path_buf(),
            every: every.max(1),
            total,
            encoding,
            discs,
            fluid: Vec::new(),
            particles: Vec::new(),
            error: None,
        }
    }

    /// Copies of the (time s, file) lists of the fluid and disc collections so far.
    pub fn collections(&self) -> [Vec<(f64, String)>; 2] {
        [self.fluid.clone(), self.particles.clone()]
    }

    /// Continues collections a checkpoint recorded (the files are already in `dir`).
    pub fn restore(&mut self, fluid: Vec<(f64, String)>, particles: Vec<(f64, String)>) {
        self.fluid = fluid;
        self.particles = particles;
    }

    fn write<T: Real>(&mut self, sim: &Simulation<T>) -> std::io::Result<()> {
        let n = sim.fluid.steps();
        let name = format!("vtk/fluid_{n:010}.vti");
        write_atomic(&self.dir.join(&name), &fluid_document(sim, self.encoding))?;
        self.fluid.push((sim.time(), name));
        write_atomic(&self.dir.join("fluid.pvd"), vtk::collection(&self.fluid).as_bytes())?;
        if self.discs {
            let name = format!("vtk/discs_{n:010}.vtp");
            write_atomic(&self.dir.join(&name), &discs_document(sim, self.encoding))?;
            self.particles.push((sim.time(), name));
            write_atomic(&self.dir.join("discs.pvd"), vtk::collection(&self.particles).as_bytes())?;
        }
        Ok(())
    }
}

impl<T: Real> Observer<T> for Snapshots {
    fn observe(&mut self, sim: &Simulation<T>) {
        let n = sim.fluid.steps();
        if self.error.is_some() || !(n.is_multiple_of(self.every) || n == self.total) {
            return;
        }
        if let Err(e) = self.write(sim) {
            self.error = Some(format!("cannot write the VTK series in {}: {e}", self.dir.display()));
        }
    }
}
