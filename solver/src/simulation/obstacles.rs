//! The scene's fixed obstacles on the lattice, and the hydrodynamic load on each: staircase
//! and interpolated (Bouzidi, Firdaouss & Lallemand 2001) bounce-back walls with momentum
//! exchange (Ladd 1994; Mei, Yu, Shyy & Luo 2002), partially saturated cells (Noble &
//! Torczynski 1998) with the PSM sum.

use crate::coupling::{FixedDiscs, PsmParams};
use crate::fluid::boundary::Link;
use crate::fluid::curved::{bouzidi_links, cut_links, CutLink, Interpolation};
use crate::fluid::momentum_exchange::SurfaceLinks;
use crate::fluid::obstacle::solid_mask;
use crate::fluid::{Layout, Shape};
use crate::lattice::E;
use crate::real::Real;
use crate::scene::{ObstacleSpec, Scene, WallTreatment};
use crate::units::UnitSystem;

/// Force and torque of the fluid on one obstacle during the last step (lattice units, per
/// unit depth; the torque counter-clockwise about the obstacle's centre).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObstacleLoad {
    pub force: [f64; 2],
    pub torque: f64,
}

/// How one obstacle sits on the lattice.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObstacleInfo {
    /// Its links to the fluid (bounce-back walls) or its covered cells (PSM).
    pub wall_elements: usize,
    /// Interpolated links that fell back to a lower-order rule for want of fluid nodes.
    pub fallbacks: usize,
    /// The fluid nodes next to it (receivers of its cut links), lattice indices.
    pub neighbours: Vec<[usize; 2]>,
}

enum Load {
    /// Momentum exchange over the links, with each link's wall point minus the centre.
    Links { links: SurfaceLinks, arms: Vec<[f64; 2]> },
    /// The PSM sum of disc `k` of the fixed discs.
    Psm(usize),
}

/// The obstacles of a scene, assembled.
pub(crate) struct Obstacles<T> {
    /// Nodes of bounce-back obstacles (the fluid's solid mask), `None` without any.
    pub solid: Option<Vec<bool>>,
    /// Nodes whose centres lie inside any obstacle, PSM ones included (for probes); empty
    /// without obstacles.
    pub inside: Vec<bool>,
    /// Interpolated wall links replacing the halfway ones.
    pub links: Vec<Link<T>>,
    pub psm: Option<FixedDiscs>,
    loads: Vec<Load>,
    pub info: Vec<ObstacleInfo>,
    pub last: Vec<ObstacleLoad>,
}

impl<T: Real> Obstacles<T> {
    pub fn new(s: &Scene, units: &UnitSystem, periodic: [bool; 2]) -> Self {
        let [nx, ny] = s.lattice.nodes;
        let layout = Layout::new(nx, ny);
        let l = |p: [f64; 2]| [units.length_to_lattice(p[0]), units.length_to_lattice(p[1])];
        let shapes: Vec<(Shape, WallTreatment)> = s
            .obstacles
            .iter()
            .map(|o| match o {
                ObstacleSpec::Circle { center, radius, treatment } => {
                    (Shape::Circle { center: l(*center), radius: units.length_to_lattice(*radius) }, *treatment)
                }
                ObstacleSpec::Rectangle { min, max } => {
                    (Shape::Rectangle { min: l(*min), max: l(*max) }, WallTreatment::Staircase)
                }
            })
            .collect();
        let walls: Vec<Shape> =
            shapes.iter().filter(|(_, t)| *t != WallTreatment::Psm).map(|(s, _)| s.clone()).collect();
        let all: Vec<Shape> = shapes.iter().map(|(s, _)| s.clone()).collect();
        let solid = (!walls.is_empty()).then(|| solid_mask(nx, ny, &walls));
        let inside = if all.is_empty() { Vec::new() } else { solid_mask(nx, ny, &all) };
        let own = |cut: Vec<CutLink>, shape: &Shape| -> Vec<CutLink> {
            cut.into_iter().filter(|c| shape.contains([c.solid[0] as f64 + 0.5, c.solid[1] as f64 + 0.5])).collect()
        };
        let psm_discs: Vec<([f64; 2], f64)> = shapes
            .iter()
            .filter_map(|(s, t)| match (s, t) {
                (Shape::Circle { center, radius }, WallTreatment::Psm) => Some((*center, *radius)),
                _ => None,
            })
            .collect();
        let psm = (!psm_discs.is_empty()).then(|| {
            let params = PsmParams { weighting: s.coupling.weighting, solid_collision: s.coupling.solid_collision };
            FixedDiscs::new(&psm_discs, params, &layout, periodic)
        });
        let (mut links, mut loads, mut info) = (Vec::new(), Vec::new(), Vec::new());
        let mut psm_k = 0;
        for (shape, treatment) in &shapes {
            let ring = own(cut_links(nx, ny, &inside, std::slice::from_ref(shape)), shape);
            let neighbours = ring.iter().map(|c| c.receiver).collect();
            if *treatment == WallTreatment::Psm {
                let k = psm_k;
                psm_k += 1;
                let cells = psm.as_ref().map(|p| p.map().cells().iter().filter(|c| c.disc == k).count()).unwrap_or(0);
                loads.push(Load::Psm(k));
                info.push(ObstacleInfo { wall_elements: cells, fallbacks: 0, neighbours });
                continue;
            }
            let mask = solid.as_ref().expect("a bounce-back obstacle makes the solid mask");
            let cut = own(cut_links(nx, ny, mask, std::slice::from_ref(shape)), shape);
            let scheme = match treatment {
                WallTreatment::InterpolatedLinear => Some(Interpolation::Linear),
                WallTreatment::InterpolatedQuadratic => Some(Interpolation::Quadratic),
                _ => None,
            };
            let mut fallbacks = 0;
            if let Some(scheme) = scheme {
                let curved = bouzidi_links::<T>(&layout, mask, &cut, scheme);
                fallbacks = curved.fallbacks();
                links.extend(curved.links);
            }
            let c = shape_centre(shape);
            let arms = cut
                .iter()
                .map(|k| {
                    let e = E[k.dir as usize];
                    // The wall cuts the link at q from the receiver towards the solid node.
                    let w = [
                        k.receiver[0] as f64 + 0.5 - k.q * e[0] as f64,
                        k.receiver[1] as f64 + 0.5 - k.q * e[1] as f64,
                    ];
                    [w[0] - c[0], w[1] - c[1]]
                })
                .collect();
            let surface = SurfaceLinks::new(&layout, &cut);
            info.push(ObstacleInfo { wall_elements: surface.len(), fallbacks, neighbours });
            loads.push(Load::Links { links: surface, arms });
        }
        let last = vec![ObstacleLoad::default(); loads.len()];
        Self { solid, inside, links, psm, loads, info, last }
    }

    /// Updates every obstacle's load after a step that streamed from `source`.
    pub fn update(&mut self, source: &[T]) {
        for (k, load) in self.loads.iter().enumerate() {
            self.last[k] = match load {
                Load::Links { links, arms } => {
                    let (force, torque) = links.force_and_torque(source, arms);
                    ObstacleLoad { force, torque }
                }
                Load::Psm(j) => {
                    let l = self.psm.as_ref().map(|p| p.loads()[*j]).unwrap_or_default();
                    ObstacleLoad { force: l.force, torque: l.torque }
                }
            };
        }
    }
}

fn shape_centre(s: &Shape) -> [f64; 2] {
    match s {
        Shape::Circle { center, .. } => *center,
        Shape::Rectangle { min, max } => [0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1])],
    }
}
