//! The checkpoint file of `lbdem run` (`checkpoint.bin` in the run directory): a run's
//! [`SimulationState`] plus what its outputs accumulated so far, in a small little-endian
//! binary format, so that `lbdem run --resume` continues bitwise.
//!
//! Layout: the magic `LBDEMCKP`, the format version (u32), the FNV-1a hash of the scene (u64,
//! see [`scene_hash`]), the body's length (u64), the body, and its FNV-1a checksum (u64).
//! Floats are stored as their bits, so they round-trip exactly. A file with another magic,
//! version or scene, a truncated file and a corrupt body are refused with a message naming the
//! problem.

use solver::checkpoint::{
    CouplingState, DemState, DiscState, ExchangeState, FluidState, SimulationState, SolidNodeState, Spring, SteadyState,
};
use solver::coupling::{HydrodynamicLoad, RefillStats};
use solver::particles::{Body, Contact, ContactForce, ExternalLoad, Removal, Side, StepStats, Vector};
use solver::scene::Scene;

/// The file's first eight bytes.
pub const MAGIC: &[u8; 8] = b"LBDEMCKP";
/// The format version this build writes. Version 2 added the moving window's travel after the
/// steady-state filter's record; version 3 whether the populations are held zero-centred (a
/// flag after the fluid's precision), so that a zero-centred f32 run resumes bit for bit.
pub const VERSION: u32 = 3;
/// The oldest version this build reads: version 2 files hold f_i, read as plain populations.
pub const OLDEST_READ: u32 = 2;
/// The checkpoint's file name in a run directory.
pub const FILE_NAME: &str = "checkpoint.bin";

/// A run's state and its outputs' accumulated records.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    pub state: SimulationState,
    /// The time series' rows so far (`series.csv` without its header).
    pub series_rows: Vec<String>,
    /// The ParaView collections so far: (time s, file) of the fluid and disc snapshots.
    pub vtk_fluid: Vec<(f64, String)>,
    pub vtk_discs: Vec<(f64, String)>,
}

/// 64-bit FNV-1a (Fowler, Noll & Vo): a fixed, dependency-free hash, identical on every
/// platform and build.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The hash of a scene's canonical JSON (its fields in schema order, whatever the file's
/// spacing and key order): a checkpoint is only resumed with the scene it was written for.
pub fn scene_hash(scene: &Scene) -> u64 {
    fnv1a(serde_json::to_string(scene).unwrap_or_default().as_bytes())
}

/// The bytes of a checkpoint for a scene with hash `scene`.
pub fn encode(c: &Checkpoint, scene: u64) -> Vec<u8> {
    let mut w = Writer(Vec::new());
    w.fluid(&c.state.fluid);
    w.opt(&c.state.particles, Writer::coupling);
    w.opt(&c.state.steady, |w, s| {
        w.len(s.fields.len());
        for f in &s.fields {
            w.f64s(f);
        }
        w.len(s.counters.len());
        for v in &s.counters {
            w.u64(*v);
        }
    });
    w.opt(&c.state.window_travel, |w, t| w.f64(*t));
    w.len(c.series_rows.len());
    for r in &c.series_rows {
        w.str(r);
    }
    for list in [&c.vtk_fluid, &c.vtk_discs] {
        w.len(list.len());
        for (t, name) in list {
            w.f64(*t);
            w.str(name);
        }
    }
    let body = w.0;
    let mut out = Vec::with_capacity(body.len() + 36);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&scene.to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&body);
    out.extend_from_slice(&fnv1a(&body).to_le_bytes());
    out
}

/// Reads a checkpoint written for the scene with hash `scene`; the error names the problem.
pub fn decode(bytes: &[u8], scene: u64) -> Result<Checkpoint, String> {
    if bytes.len() < 8 || &bytes[..8] != MAGIC {
        return Err("is not an lbdem checkpoint (its first bytes are not `LBDEMCKP`)".into());
    }
    if bytes.len() < 28 {
        return Err(format!("is truncated: {} bytes, shorter than the 28-byte header", bytes.len()));
    }
    let u64_at = |k: usize| u64::from_le_bytes(bytes[k..k + 8].try_into().unwrap_or([0; 8]));
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap_or([0; 4]));
    if !(OLDEST_READ..=VERSION).contains(&version) {
        return Err(format!("has format version {version}; this lbdem reads versions {OLDEST_READ} to {VERSION}"));
    }
    let written_for = u64_at(12);
    if written_for != scene {
        return Err(format!(
            "was written for another scene (scene hash {written_for:016x}; this scene's is {scene:016x})"
        ));
    }
    let len = u64_at(20);
    let expected = 28u64.saturating_add(len).saturating_add(8);
    if (bytes.len() as u64) < expected {
        return Err(format!("is truncated: {} bytes, the header announces {expected}", bytes.len()));
    }
    if (bytes.len() as u64) > expected {
        return Err(format!("is corrupt: {} bytes, the header announces {expected}", bytes.len()));
    }
    let body = &bytes[28..28 + len as usize];
    if fnv1a(body) != u64_at(28 + len as usize) {
        return Err("is corrupt: the body's checksum does not match".into());
    }
    let mut r = Reader { bytes: body, at: 0, version };
    let fluid = r.fluid()?;
    let particles = r.opt(Reader::coupling)?;
    let steady = r.opt(|r| {
        let fields = r.many(|r| r.f64s())?;
        let counters = r.many(Reader::u64)?;
        Ok(SteadyState { fields, counters })
    })?;
    let window_travel = r.opt(Reader::f64)?;
    let series_rows = r.many(Reader::str)?;
    let vtk_fluid = r.many(|r| Ok((r.f64()?, r.str()?)))?;
    let vtk_discs = r.many(|r| Ok((r.f64()?, r.str()?)))?;
    if r.at != body.len() {
        return Err(format!("is corrupt: {} unread bytes after its last record", body.len() - r.at));
    }
    Ok(Checkpoint {
        state: SimulationState { fluid, particles, steady, window_travel },
        series_rows,
        vtk_fluid,
        vtk_discs,
    })
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn len(&mut self, n: usize) {
        self.u64(n as u64);
    }
    fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    fn v2(&mut self, v: [f64; 2]) {
        self.f64(v[0]);
        self.f64(v[1]);
    }
    fn f64s(&mut self, v: &[f64]) {
        self.len(v.len());
        for x in v {
            self.f64(*x);
        }
    }
    fn str(&mut self, s: &str) {
        self.len(s.len());
        self.0.extend_from_slice(s.as_bytes());
    }
    fn opt<T>(&mut self, v: &Option<T>, f: impl FnOnce(&mut Self, &T)) {
        self.bool(v.is_some());
        if let Some(v) = v {
            f(self, v);
        }
    }
    fn fluid(&mut self, s: &FluidState) {
        self.u64(s.steps);
        self.u8(s.precision_bytes);
        self.bool(s.zero_centred);
        self.f64s(&s.populations);
        self.f64s(&s.last_source);
        self.opt(&s.force, |w, f| w.v2(*f));
        self.f64(s.inflow_scale);
    }
    fn body(&mut self, b: Body) {
        let (kind, k) = match b {
            Body::Disc(k) => (0, k),
            Body::Wall(k) => (1, k),
            Body::Obstacle(k) => (2, k),
        };
        self.u8(kind);
        self.len(k);
    }
    fn stats(&mut self, s: &StepStats) {
        self.len(s.contacts);
        self.len(s.max_contacts);
        self.f64(s.min_gap);
        self.f64(s.max_overlap);
    }
    fn dem(&mut self, s: &DemState) {
        self.len(s.discs.len());
        for d in &s.discs {
            self.v2(d.position);
            self.v2(d.velocity);
            self.f64(d.angle);
            self.f64(d.angular_velocity);
            self.bool(d.removed);
        }
        self.len(s.forces.len());
        for f in &s.forces {
            self.v2(*f);
        }
        self.f64s(&s.torques);
        self.bool(s.forces_current);
        self.len(s.springs.len());
        for sp in &s.springs {
            self.body(sp.a);
            self.len(sp.b);
            self.v2(sp.displacement);
        }
        self.len(s.contacts.len());
        for c in &s.contacts {
            self.body(c.a);
            self.len(c.b);
            self.v2([c.normal.x, c.normal.y]);
            self.v2([c.point.x, c.point.y]);
            self.f64(c.overlap);
            self.v2([c.tangential_displacement.x, c.tangential_displacement.y]);
            self.f64(c.force.normal);
            self.v2([c.force.tangential.x, c.force.tangential.y]);
            self.bool(c.force.sliding);
        }
        self.len(s.removals.len());
        for r in &s.removals {
            self.len(r.disc);
            self.u8(r.side as u8);
            self.f64(r.time);
            self.u64(r.step);
            self.v2([r.position.x, r.position.y]);
            self.v2([r.velocity.x, r.velocity.y]);
            self.f64(r.angular_velocity);
        }
        self.f64(s.time);
        self.u64(s.steps);
        self.stats(&s.last_stats);
        self.len(s.advance_start.len());
        for (u, w) in &s.advance_start {
            self.v2(*u);
            self.f64(*w);
        }
    }
    fn exchange(&mut self, e: &ExchangeState) {
        self.u64(e.grid_len);
        self.len(e.nodes.len());
        for n in &e.nodes {
            self.u64(n.x as u64);
            self.u64(n.y as u64);
            self.u64(n.disc as u64);
            self.v2(n.offset);
        }
        self.len(e.loads.len());
        for l in &e.loads {
            self.v2(l.force);
            self.f64(l.torque);
        }
        self.u64(e.links);
        self.u64(e.fallbacks);
        let r = &e.refill;
        self.u64(r.covered);
        self.f64(r.covered_mass);
        self.u64(r.uncovered);
        self.f64(r.uncovered_mass);
        self.u64(r.fallbacks);
        self.bool(e.started);
    }
    fn coupling(&mut self, c: &CouplingState) {
        self.dem(&c.dem);
        self.len(c.loads.len());
        for l in &c.loads {
            self.v2([l.force.x, l.force.y]);
            self.f64(l.torque);
        }
        self.stats(&c.stats);
        self.opt(&c.exchange, Writer::exchange);
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    /// The file's format version.
    version: u32,
}

type Read<T> = Result<T, String>;

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Read<&[u8]> {
        if self.bytes.len() - self.at < n {
            return Err(format!("is corrupt: a record runs past the body's end at byte {}", self.at));
        }
        self.at += n;
        Ok(&self.bytes[self.at - n..self.at])
    }
    fn u8(&mut self) -> Read<u8> {
        Ok(self.take(1)?[0])
    }
    fn u64(&mut self) -> Read<u64> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().map_err(|_| "is corrupt".to_string())?))
    }
    fn u32(&mut self) -> Read<u32> {
        let at = self.at;
        u32::try_from(self.u64()?).map_err(|_| format!("is corrupt: a node index out of range at byte {at}"))
    }
    fn f64(&mut self) -> Read<f64> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A count, bounded by the bytes left (each entry takes at least one), so a corrupt
    /// count cannot ask for a huge allocation.
    fn len(&mut self) -> Read<usize> {
        let at = self.at;
        let n = self.u64()?;
        if n > (self.bytes.len() - self.at) as u64 {
            return Err(format!("is corrupt: a count of {n} at byte {at} exceeds the bytes left"));
        }
        Ok(n as usize)
    }
    fn bool(&mut self) -> Read<bool> {
        let at = self.at;
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(format!("is corrupt: a flag of {v} at byte {at}")),
        }
    }
    fn v2(&mut self) -> Read<[f64; 2]> {
        Ok([self.f64()?, self.f64()?])
    }
    fn vector(&mut self) -> Read<Vector> {
        let v = self.v2()?;
        Ok(Vector::new(v[0], v[1]))
    }
    fn many<T>(&mut self, mut f: impl FnMut(&mut Self) -> Read<T>) -> Read<Vec<T>> {
        let n = self.len()?;
        (0..n).map(|_| f(self)).collect()
    }
    fn f64s(&mut self) -> Read<Vec<f64>> {
        self.many(Reader::f64)
    }
    fn str(&mut self) -> Read<String> {
        let n = self.len()?;
        let at = self.at;
        String::from_utf8(self.take(n)?.to_vec())
            .map_err(|_| format!("is corrupt: text that is not UTF-8 at byte {at}"))
    }
    fn opt<T>(&mut self, f: impl FnOnce(&mut Self) -> Read<T>) -> Read<Option<T>> {
        if self.bool()? {
            Ok(Some(f(self)?))
        } else {
            Ok(None)
        }
    }
    fn fluid(&mut self) -> Read<FluidState> {
        Ok(FluidState {
            steps: self.u64()?,
            precision_bytes: self.u8()?,
            zero_centred: if self.version >= 3 { self.bool()? } else { false },
            populations: self.f64s()?,
            last_source: self.f64s()?,
            force: self.opt(Reader::v2)?,
            inflow_scale: self.f64()?,
        })
    }
    fn body(&mut self) -> Read<Body> {
        let at = self.at;
        let kind = self.u8()?;
        let k = self.u64()? as usize;
        match kind {
            0 => Ok(Body::Disc(k)),
            1 => Ok(Body::Wall(k)),
            2 => Ok(Body::Obstacle(k)),
            v => Err(format!("is corrupt: a contact body kind {v} at byte {at}")),
        }
    }
    fn stats(&mut self) -> Read<StepStats> {
        Ok(StepStats {
            contacts: self.u64()? as usize,
            max_contacts: self.u64()? as usize,
            min_gap: self.f64()?,
            max_overlap: self.f64()?,
        })
    }
    fn side(&mut self) -> Read<Side> {
        let at = self.at;
        match self.u8()? {
            0 => Ok(Side::West),
            1 => Ok(Side::East),
            2 => Ok(Side::South),
            3 => Ok(Side::North),
            v => Err(format!("is corrupt: a side {v} at byte {at}")),
        }
    }
    fn dem(&mut self) -> Read<DemState> {
        let discs = self.many(|r| {
            Ok(DiscState {
                position: r.v2()?,
                velocity: r.v2()?,
                angle: r.f64()?,
                angular_velocity: r.f64()?,
                removed: r.bool()?,
            })
        })?;
        let forces = self.many(Reader::v2)?;
        let torques = self.f64s()?;
        let forces_current = self.bool()?;
        let springs = self.many(|r| Ok(Spring { a: r.body()?, b: r.u64()? as usize, displacement: r.v2()? }))?;
        let contacts = self.many(|r| {
            Ok(Contact {
                a: r.body()?,
                b: r.u64()? as usize,
                normal: r.vector()?,
                point: r.vector()?,
                overlap: r.f64()?,
                tangential_displacement: r.vector()?,
                force: ContactForce { normal: r.f64()?, tangential: r.vector()?, sliding: r.bool()? },
            })
        })?;
        let removals = self.many(|r| {
            Ok(Removal {
                disc: r.u64()? as usize,
                side: r.side()?,
                time: r.f64()?,
                step: r.u64()?,
                position: r.vector()?,
                velocity: r.vector()?,
                angular_velocity: r.f64()?,
            })
        })?;
        Ok(DemState {
            discs,
            forces,
            torques,
            forces_current,
            springs,
            contacts,
            removals,
            time: self.f64()?,
            steps: self.u64()?,
            last_stats: self.stats()?,
            advance_start: self.many(|r| Ok((r.v2()?, r.f64()?)))?,
        })
    }
    fn exchange(&mut self) -> Read<ExchangeState> {
        Ok(ExchangeState {
            grid_len: self.u64()?,
            nodes: self.many(|r| Ok(SolidNodeState { x: r.u32()?, y: r.u32()?, disc: r.u32()?, offset: r.v2()? }))?,
            loads: self.many(|r| Ok(HydrodynamicLoad { force: r.v2()?, torque: r.f64()? }))?,
            links: self.u64()?,
            fallbacks: self.u64()?,
            refill: RefillStats {
                covered: self.u64()?,
                covered_mass: self.f64()?,
                uncovered: self.u64()?,
                uncovered_mass: self.f64()?,
                fallbacks: self.u64()?,
            },
            started: self.bool()?,
        })
    }
    fn coupling(&mut self) -> Read<CouplingState> {
        Ok(CouplingState {
            dem: self.dem()?,
            loads: self.many(|r| Ok(ExternalLoad { force: r.vector()?, torque: r.f64()? }))?,
            stats: self.stats()?,
            exchange: self.opt(Reader::exchange)?,
        })
    }
}
