//! The particle part of a scene's check: the DEM parameters, each disc, and what the coupled
//! run does not model, refused with the field and the reason (nothing is run half-modelled).

use super::{
    finite2, non_negative, positive, BoundarySpec, CouplingMethod, ObstacleSpec, ParticleSpec, Scene, SceneError,
    SolidCollision, ACCURATE_RADIUS_CELLS, MACH_LIMIT, MAX_DEM_SUBSTEPS, ME_MIN_RADIUS_CELLS,
};
use crate::particles::{Obstacle, Periodicity, Vector};

/// Lightest moving disc accepted, as ρ_s/ρ_f: the lightest at which `lbdem study light-discs`
/// verified the virtual-mass coupling (a disc rising at 0.5 reaches the terminal speed of one
/// settling at 1.5 within 0.01 %, SC1 and SC2, 4 and 6 cells per radius).
pub const LIGHTEST_RATIO: f64 = 0.5;
/// The bare explicit coupling's stability threshold in ρ_s/ρ_f measured by bisection (upper
/// end of the bracket) at 6 cells per radius: SC1 between 0.903 and 0.913, SC2 between 0.866
/// and 0.875 (at 4 cells SC1 between 0.838 and 0.875). Above ρ_s = ρ_f the paper's scheme runs
/// unchanged; below, the virtual mass is added ([`crate::particles::virtual_mass`]).
pub const BARE_THRESHOLD: f64 = 0.913;
pub const BARE_THRESHOLD_SC2: f64 = 0.875;

/// Checks `particles` and `dem` (nothing to check without particles) and returns the number
/// of DEM sub-steps per fluid step; warnings are appended to `warnings`.
pub(super) fn check_particles(s: &Scene, warnings: &mut Vec<String>) -> Result<usize, SceneError> {
    if s.particles.is_empty() {
        return Ok(1);
    }
    let [nx, ny] = s.lattice.nodes;
    let (lx, ly) = (nx as f64 * s.lattice.dx, ny as f64 * s.lattice.dx);
    let inside = |p: [f64; 2]| p[0] >= 0.0 && p[0] <= lx && p[1] >= 0.0 && p[1] <= ly;
    let dem = s.dem.as_ref().ok_or_else(|| SceneError::new("dem", "is required when `particles` are given"))?;
    positive("dem.dt", dem.dt)?;
    if !(dem.normal_stiffness.is_finite() && dem.normal_stiffness > 0.0) {
        return Err(SceneError::new(
            "dem.normal_stiffness",
            format!(
                "must be a finite number > 0 (got {}): without a normal spring nothing stops a disc entering a wall, an obstacle or another disc (it sinks into the floor until the fluid alone holds it)",
                dem.normal_stiffness
            ),
        ));
    }
    non_negative("dem.tangential_stiffness", dem.tangential_stiffness)?;
    non_negative("dem.normal_damping", dem.normal_damping)?;
    non_negative("dem.tangential_damping", dem.tangential_damping)?;
    non_negative("dem.friction", dem.friction)?;
    positive("dem.thickness", dem.thickness)?;
    non_negative("dem.global_damping", dem.global_damping)?;
    refuse_unmodelled(s, lx, ly)?;
    check_coupling(s)?;
    let ratio = s.lattice.dt / dem.dt;
    let n = ratio.round();
    if n < 1.0 || (ratio - n).abs() > 1e-6 * ratio {
        return Err(SceneError::new(
            "dem.dt",
            format!("must divide lattice.dt into a whole number of sub-steps (Δt/Δt_DEM = {ratio})"),
        ));
    }
    if n > MAX_DEM_SUBSTEPS as f64 {
        return Err(SceneError::new(
            "dem.dt",
            format!(
                "gives {n:e} DEM sub-steps per fluid step; at most {MAX_DEM_SUBSTEPS} are allowed (dem.dt ≥ lattice.dt / {MAX_DEM_SUBSTEPS} = {:e} s)",
                s.lattice.dt / MAX_DEM_SUBSTEPS as f64
            ),
        ));
    }
    let b = &s.boundaries;
    let walls: Vec<(&str, usize, f64)> =
        [("west", &b.west, 0, 0.0), ("east", &b.east, 0, lx), ("south", &b.south, 1, 0.0), ("north", &b.north, 1, ly)]
            .into_iter()
            .filter(|(_, b, _, _)| matches!(b, BoundarySpec::Wall | BoundarySpec::MovingWall { .. }))
            .map(|(name, _, axis, at)| (name, axis, at))
            .collect();
    let periodic = [matches!(b.west, BoundarySpec::Periodic), matches!(b.south, BoundarySpec::Periodic)];
    let period = Periodicity::new(periodic[0].then_some((0.0, lx)), periodic[1].then_some((0.0, ly)))
        .map_err(|e| SceneError::new("lattice", e.to_string()))?;
    // Obstacles are valid here: the scene's obstacle checks ran first.
    let obstacles: Vec<Obstacle> = s
        .obstacles
        .iter()
        .filter_map(|o| match o {
            ObstacleSpec::Circle { center, radius, .. } => {
                Obstacle::circle(Vector::new(center[0], center[1]), *radius).ok()
            }
            ObstacleSpec::Rectangle { min, max } => {
                Obstacle::rectangle(Vector::new(min[0], min[1]), Vector::new(max[0], max[1])).ok()
            }
        })
        .collect();
    for (k, p) in s.particles.iter().enumerate() {
        let f = format!("particles[{k}]");
        finite2(&format!("{f}.center"), p.center)?;
        positive(&format!("{f}.radius"), p.radius)?;
        positive(&format!("{f}.density"), p.density)?;
        finite2(&format!("{f}.velocity"), p.velocity)?;
        if !p.angular_velocity.is_finite() {
            return Err(SceneError::new(format!("{f}.angular_velocity"), "must be finite"));
        }
        let mass = p.density * std::f64::consts::PI * p.radius * p.radius * dem.thickness;
        // A disc's surface speed is a fluid velocity too (the PSM imposes it on covered cells).
        let surface_speed = p.velocity[0].hypot(p.velocity[1]) + (p.angular_velocity * p.radius).abs();
        let mach = s.units().velocity_to_lattice(surface_speed) / crate::lattice::CS2.sqrt();
        if mach.is_nan() || mach > MACH_LIMIT {
            return Err(SceneError::new(
                format!("{f}.velocity"),
                format!("with the spin gives the disc's surface a lattice Mach number {mach:.3}; it must be ≤ {MACH_LIMIT} (|u| + |ω| r = {surface_speed:e} m/s)"),
            ));
        }
        // Over- or underflow: a zero mass makes every acceleration F/m infinite.
        if !(mass.is_normal() && (mass * p.radius * p.radius).is_normal()) {
            return Err(SceneError::new(
                format!("{f}.density"),
                format!("gives a disc mass ρ_s π r² thickness = {mass:e} kg (or a moment of inertia) that is not a finite number > 0 (radius {} m, dem.thickness {} m)", p.radius, dem.thickness),
            ));
        }
        if !inside(p.center) {
            return Err(SceneError::new(
                format!("{f}.center"),
                format!("must lie in the domain [0, {lx}] × [0, {ly}] m"),
            ));
        }
        if !p.fixed && s.coupling.solid_collision == SolidCollision::Sc3 {
            return Err(SceneError::new(
                "coupling.solid_collision",
                format!("sc3 is for fixed discs only, and {f} moves: its force on a moving disc grows by 1 + 2ρ_f/ρ_s every step (the run diverges within tens of steps); use sc1 or sc2, or set {f}.fixed"),
            ));
        }
        if !p.fixed && p.density < LIGHTEST_RATIO * s.fluid.density {
            return Err(SceneError::new(
                format!("{f}.density"),
                format!(
                    "is {} kg/m³, ρ_s/ρ_f = {:.3}: a moving disc needs ρ_s/ρ_f ≥ {LIGHTEST_RATIO} (ρ_s ≥ {} kg/m³), the lightest verified; set {f}.fixed or use a heavier disc. The bare explicit coupling diverged below ρ_s/ρ_f = {BARE_THRESHOLD} (SC1; SC2 {BARE_THRESHOLD_SC2}) at 6 cells per radius (`lbdem study light-discs`); discs lighter than the fluid get a virtual mass ρ_f V, with which a disc rising at {LIGHTEST_RATIO} reached the terminal speed of one settling at {} within 0.01 %",
                    p.density,
                    p.density / s.fluid.density,
                    LIGHTEST_RATIO * s.fluid.density,
                    2.0 - LIGHTEST_RATIO
                ),
            ));
        }
        if 2.0 * p.radius >= lx.min(ly) {
            return Err(SceneError::new(
                format!("{f}.radius"),
                format!(
                    "is {} m; a disc must fit in the domain: radius < {} m (half the smaller side)",
                    p.radius,
                    0.5 * lx.min(ly)
                ),
            ));
        }
        for (axis, (sides, length)) in [("west/east", lx), ("south/north", ly)].into_iter().enumerate() {
            // Two discs of r < L/4 touch through one periodic image only (r_A + r_B < L/2).
            if periodic[axis] && p.radius >= 0.25 * length {
                return Err(SceneError::new(
                    format!("{f}.radius"),
                    format!(
                        "is {} m; with periodic {sides} sides a disc must have radius < {} m (a quarter of the period), so that a contact across the seam has a single nearest image",
                        p.radius,
                        0.25 * length
                    ),
                ));
            }
        }
        for &(side, axis, at) in &walls {
            let gap = (p.center[axis] - at).abs() - p.radius;
            // Touching is allowed (gap 0 up to round-off); overlap starts a contact at a
            // force the scene did not ask for.
            if gap < -1e-9 * p.radius {
                return Err(SceneError::new(
                    format!("{f}.center"),
                    format!(
                        "puts the disc {:e} m into the {side} wall; its centre must be at least the radius ({} m) from a wall side",
                        -gap, p.radius
                    ),
                ));
            }
        }
        if !p.fixed {
            let centre = Vector::new(p.center[0], p.center[1]);
            for (o, obstacle) in obstacles.iter().enumerate() {
                let distance =
                    period.image_shifts().map(|d| obstacle.surface(centre + d).0).fold(f64::INFINITY, f64::min);
                let gap = distance - p.radius;
                if gap < -1e-9 * p.radius {
                    return Err(SceneError::new(
                        format!("{f}.center"),
                        format!(
                            "puts the disc {:e} m into obstacles[{o}]; discs may touch obstacles but not overlap them at the start",
                            -gap
                        ),
                    ));
                }
            }
        }
        if p.radius < 2.0 * s.lattice.dx {
            warnings.push(format!(
                "{f}.radius is {:.2} Δx: fewer than 2 cells per radius resolve no boundary layer",
                p.radius / s.lattice.dx
            ));
        } else if p.radius < ACCURATE_RADIUS_CELLS * s.lattice.dx {
            warnings.push(format!(
                "{f}.radius is {:.2} Δx: below {ACCURATE_RADIUS_CELLS} cells per radius the settling velocity was more than 10 % off in the stability study (12.5 % at 3 cells, 28 % at 2)",
                p.radius / s.lattice.dx
            ));
        }
        let m = p.density * std::f64::consts::PI * p.radius * p.radius * dem.thickness;
        let critical = 2.0 * (m / dem.normal_stiffness).sqrt();
        if dem.dt > 0.2 * critical {
            warnings.push(format!(
                "dem.dt = {:e} s is {:.2} of the contact's critical step 2√(m/k) = {critical:e} s for {f}: contacts may be inaccurate or unstable above ~0.2",
                dem.dt,
                dem.dt / critical
            ));
        }
    }
    if let Some((i, j, overlap)) = first_overlap(&s.particles, &period) {
        return Err(SceneError::new(
            format!("particles[{j}].center"),
            format!("puts the disc {overlap:e} m into particles[{i}]; discs may touch but not overlap at the start"),
        ));
    }
    Ok(n as usize)
}

/// Momentum exchange needs node centres inside every disc (a disc of radius < ½ Δx may cover
/// none and feel no force); below [`ME_MIN_RADIUS_CELLS`] its boundary links are too few to
/// make the interpolation meaningful. The PSM-only and exchange-only options are not mixed.
fn check_coupling(s: &Scene) -> Result<(), SceneError> {
    let c = &s.coupling;
    if let Some(l) = &c.lubrication {
        if !(l.cutoff.is_finite() && l.cutoff > 0.0 && l.cutoff <= 4.0) {
            return Err(SceneError::new(
                "coupling.lubrication.cutoff",
                format!("is {}; allowed: (0, 4] lattice spacings (the lattice resolves wider films itself)", l.cutoff),
            ));
        }
        if !(l.min_gap.is_finite() && l.min_gap > 0.0 && l.min_gap < l.cutoff) {
            return Err(SceneError::new(
                "coupling.lubrication.min_gap",
                format!("is {}; allowed: (0, cutoff = {}) lattice spacings", l.min_gap, l.cutoff),
            ));
        }
    }
    match c.method {
        CouplingMethod::Psm => {
            if c.interpolation.is_some() {
                return Err(SceneError::new(
                    "coupling.interpolation",
                    "applies to `method: \"momentum_exchange\"` only; PSM has no boundary links to interpolate (remove it or set the method)",
                ));
            }
        }
        CouplingMethod::MomentumExchange => {
            if s.body_force.is_some() {
                return Err(SceneError::new(
                    "body_force",
                    "is not supported with `coupling.method: \"momentum_exchange\"`: the disc's share of the driving gradient, ρ_f π R² a, misses what the bounce-back surface resolves (measured at 5 cells per radius: gravity also written as a body force settles 3.4 % slow, a body force alone in a closed box lifts the disc at 5 % of its settling speed); use `method: \"psm\"`, which balances it within 1 %",
                ));
            }
            if c.solid_collision == SolidCollision::Sc3 || c.weighting != Default::default() {
                return Err(SceneError::new(
                    "coupling.method",
                    "momentum_exchange takes no PSM `weighting` or `solid_collision`; remove them or use `method: \"psm\"`",
                ));
            }
            for (k, p) in s.particles.iter().enumerate() {
                if p.radius < ME_MIN_RADIUS_CELLS * s.lattice.dx {
                    return Err(SceneError::new(
                        format!("particles[{k}].radius"),
                        format!(
                            "is {:.2} Δx: momentum exchange needs ≥ {ME_MIN_RADIUS_CELLS} cells per radius (a smaller disc covers a dozen node centres or fewer and its bounce-back surface is a few links); use PSM or refine",
                            p.radius / s.lattice.dx
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Refuses, with particles, what the coupled run would get wrong silently.
fn refuse_unmodelled(s: &Scene, lx: f64, ly: f64) -> Result<(), SceneError> {
    // Open sides (velocity, pressure, outflow) are DEM outlets: a disc whose centre crosses
    // one is removed from the DEM and the PSM map and recorded (simulation.rs).
    let b = &s.boundaries;
    let periodic = [matches!(b.west, BoundarySpec::Periodic), matches!(b.south, BoundarySpec::Periodic)];
    for (k, o) in s.obstacles.iter().enumerate() {
        let (lo, hi) = match o {
            ObstacleSpec::Circle { center, radius, .. } => {
                ([center[0] - radius, center[1] - radius], [center[0] + radius, center[1] + radius])
            }
            ObstacleSpec::Rectangle { min, max } => (*min, *max),
        };
        for (axis, length) in [lx, ly].into_iter().enumerate() {
            if periodic[axis] && (lo[axis] < 0.0 || hi[axis] > length) {
                return Err(SceneError::new(
                    format!("obstacles[{k}]"),
                    format!("crosses a periodic side ({} ∉ [0, {length}] m): the fluid's obstacle mask does not wrap, so the discs would touch a shape the fluid does not have; keep obstacles inside the period", if lo[axis] < 0.0 { lo[axis] } else { hi[axis] }),
                ));
            }
        }
    }
    Ok(())
}

/// The first pair of discs (i < j) that overlap by more than round-off, and by how much (m),
/// nearest periodic images included: a sweep along x over discs sorted by their left edge
/// (with a copy shifted by +L of those in the left half of a periodic x), so that many discs
/// stay cheap.
fn first_overlap(particles: &[ParticleSpec], period: &Periodicity) -> Option<(usize, usize, f64)> {
    let mut entries: Vec<(usize, f64)> = particles.iter().enumerate().map(|(k, p)| (k, p.center[0])).collect();
    if let Some(l) = period.length(0) {
        entries.extend(
            particles.iter().enumerate().filter(|(_, p)| p.center[0] < 0.5 * l).map(|(k, p)| (k, p.center[0] + l)),
        );
    }
    let left = |e: &(usize, f64)| e.1 - particles[e.0].radius;
    entries.sort_by(|a, b| left(a).total_cmp(&left(b)));
    let mut found: Option<(usize, usize, f64)> = None;
    for (n, ea) in entries.iter().enumerate() {
        let (a, xa) = *ea;
        let (pa, right) = (&particles[a], xa + particles[a].radius);
        for eb in &entries[n + 1..] {
            if left(eb) > right {
                break;
            }
            let (b, xb) = *eb;
            if a == b {
                continue;
            }
            let pb = &particles[b];
            let dy = period.min_image(Vector::new(0.0, pb.center[1] - pa.center[1])).y;
            let overlap = pa.radius + pb.radius - (xb - xa).hypot(dy);
            if overlap > 1e-9 * (pa.radius + pb.radius) {
                let pair = (a.min(b), a.max(b), overlap);
                if found.is_none_or(|f| (pair.0, pair.1) < (f.0, f.1)) {
                    found = Some(pair);
                }
            }
        }
    }
    found
}
