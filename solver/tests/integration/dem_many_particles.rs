//! Many discs: a box of 200 polydisperse discs settling under gravity with global damping, and
//! the sort-and-sweep contact search checked against brute force.

use solver::particles::neighbours::brute_force;
use solver::particles::{contact_duration, ContactParams, DemParams, DemSystem, Disc, SweepAndPrune, Vector, Wall};

use crate::support::Rng;

#[test]
fn box_of_200_discs_settles() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (r0, density, g) = (1e-3, 2500.0, 9.81);
    let (columns, rows, spacing) = (14, 15, 2.5e-3);
    let width = columns as f64 * spacing;
    let mut discs = Vec::new();
    for k in 0..200 {
        let (i, j) = ((k % columns) as f64, (k / columns) as f64);
        let r = r0 * (0.8 + 0.4 * rng.uniform());
        let jitter = 0.1e-3 * (rng.uniform() - 0.5);
        let position = Vector::new((i + 0.5) * spacing + jitter, (j + 0.5) * spacing);
        discs.push(Disc::new(position, r, density).unwrap());
    }
    let lightest = discs.iter().map(Disc::mass).fold(f64::INFINITY, f64::min);
    let heaviest = discs.iter().map(Disc::mass).fold(0.0, f64::max);
    let kn = 1e6; // N/m per unit depth
    let contact = ContactParams::from_restitution(kn, 0.3 * kn, 0.3, 0.4, lightest / 2.0).unwrap();
    let walls = Wall::rectangle(Vector::zeros(), Vector::new(width, rows as f64 * spacing * 2.0)).unwrap().to_vec();
    let params =
        DemParams::new(contact).with_gravity(Vector::new(0.0, -g)).with_global_damping(0.1 * heaviest / 0.05, 0.0);
    let mut system = DemSystem::new(discs, walls, params).unwrap();
    let dt = contact_duration(lightest / 2.0, kn, contact.normal_damping) / 30.0;
    assert!(dt < system.critical_time_step() / 10.0);

    let duration = 0.4;
    let outer = 1e-3;
    let substeps = (outer / dt).ceil() as usize;
    let mut settled = solver::particles::StepStats::EMPTY;
    let mut whole = solver::particles::StepStats::EMPTY;
    let mut t = 0.0;
    while t < duration {
        let stats = system.advance(outer, substeps, &[]).expect("no divergence");
        whole = whole.merge(stats);
        if t > 0.5 * duration {
            settled = settled.merge(stats);
        }
        t += outer;
    }
    assert!(system.discs().iter().all(Disc::is_finite));
    let weight_scale: f64 = system.discs().iter().map(|d| d.mass() * g * r0).sum();
    let kinetic = system.kinetic_energy();
    let lowest_radius = 0.8 * r0;
    println!(
        "200 discs, {} steps of {dt:.2e} s: max overlap {:.2e} r (whole run), {:.2e} r (settled), \
         {} contacts, E_kin / (Σ m g r) = {:.1e}",
        system.step_count(),
        whole.max_overlap / lowest_radius,
        settled.max_overlap / lowest_radius,
        settled.contacts,
        kinetic / weight_scale
    );
    assert!(settled.max_overlap < 0.01 * lowest_radius);
    // The first impacts of the falling rows compress more than the static load does.
    assert!(whole.max_overlap < 0.05 * lowest_radius);
    assert!(kinetic < 1e-3 * weight_scale, "the pile must come to rest");
    assert!(settled.contacts > 200, "a settled pile is in contact everywhere");
    // Everything stays inside the box.
    for d in system.discs() {
        assert!(d.position.x > 0.0 && d.position.x < width && d.position.y > 0.0);
    }
}

fn random_discs(rng: &mut Rng, n: usize, size: f64) -> Vec<Disc> {
    (0..n)
        .map(|k| {
            let position = Vector::new(size * rng.uniform(), size * rng.uniform());
            let radius = 0.02 + 0.05 * rng.uniform();
            let disc = Disc::new(position, radius, 1000.0).unwrap();
            if k % 17 == 0 {
                disc.fixed()
            } else {
                disc
            }
        })
        .collect()
}

#[test]
fn sweep_finds_exactly_the_brute_force_contacts() {
    let mut rng = Rng(12345);
    let mut search = SweepAndPrune::new();
    let mut total = 0;
    for trial in 0..60 {
        let n = [2, 3, 10, 50, 300][trial % 5];
        let size = [0.3, 1.0, 3.0][trial % 3];
        let mut discs = random_discs(&mut rng, n, size);
        // Re-use the search's order from the previous trial on a moved copy too.
        for round in 0..2 {
            let found = search.search(&discs);
            let reference = brute_force(&discs);
            assert_eq!(found.pairs, reference.pairs, "trial {trial} round {round}");
            assert_eq!(found.min_gap, reference.min_gap, "trial {trial} round {round}");
            total += found.pairs.len();
            for d in &mut discs {
                d.position += Vector::new(0.01 * (rng.uniform() - 0.5), 0.0);
            }
        }
    }
    assert!(total > 1000, "the configurations must have contacts ({total})");
    // One disc (or none): nothing to search.
    let one = random_discs(&mut rng, 1, 1.0);
    assert!(search.search(&one).pairs.is_empty());
    assert_eq!(search.search(&[]).min_gap, f64::INFINITY);
}

#[test]
fn system_contacts_match_brute_force_pairs() {
    let mut rng = Rng(777);
    let discs = random_discs(&mut rng, 120, 1.0);
    let reference = brute_force(&discs);
    let contact = ContactParams::new(1e3, 1e2, 0.0, 0.0, 0.5).unwrap();
    let mut system = DemSystem::new(discs, vec![], DemParams::new(contact)).unwrap();
    let stats = system.step(1e-6, &[]).unwrap();
    let mut pairs: Vec<(usize, usize)> = system
        .contacts()
        .iter()
        .map(|c| match c.a {
            solver::particles::Body::Disc(i) => (i, c.b),
            solver::particles::Body::Wall(_) | solver::particles::Body::Obstacle(_) => unreachable!("no walls"),
        })
        .collect();
    pairs.sort_unstable();
    // One tiny step moves the discs by ~1e-12 m: the same pairs still overlap.
    assert_eq!(pairs, reference.pairs);
    assert_eq!(stats.contacts, reference.pairs.len());
}

#[test]
fn sweep_along_either_axis_finds_the_brute_force_contacts() {
    // Tall and wide boxes, and a layout that turns from one into the other between calls, so
    // the search changes its sweep axis with an order sorted along the other one.
    let mut rng = Rng(4242);
    let mut search = SweepAndPrune::new();
    search.set_margin(0.01);
    for trial in 0..24 {
        let n = [10, 60, 200][trial % 3];
        let (w, h) = if trial % 2 == 0 { (0.3, 3.0) } else { (3.0, 0.3) };
        let mut discs: Vec<Disc> = (0..n)
            .map(|_| {
                let p = Vector::new(w * rng.uniform(), h * rng.uniform());
                Disc::new(p, 0.02 + 0.05 * rng.uniform(), 1000.0).unwrap()
            })
            .collect();
        for round in 0..3 {
            let found = search.search(&discs);
            let reference = brute_force(&discs);
            assert_eq!(found.pairs, reference.pairs, "trial {trial} round {round}");
            assert_eq!(found.min_gap, reference.min_gap, "trial {trial} round {round}");
            let near: Vec<(usize, usize)> = found.near.iter().map(|p| (p.0, p.1)).collect();
            let expected: Vec<(usize, usize)> = (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .filter(|&(i, j)| {
                    let g = solver::particles::neighbours::surface_gap(&discs[i], &discs[j]);
                    (0.0..0.01).contains(&g)
                })
                .collect();
            assert_eq!(near, expected, "trial {trial} round {round}: near pairs");
            // Stretch the layout towards the other shape.
            for d in &mut discs {
                d.position = Vector::new(d.position.y * w / h * 4.0, d.position.x * h / w / 4.0);
            }
        }
    }
}
