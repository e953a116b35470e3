// Experiment driver: first DKT cycle for a given start. Args: separation_mm offset_mm duration_s.
use validation::cases::dkt::{analyse, pair_centres, run_pair};
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let r = run_pair(pair_centres(a[0] * 1e-3, a[1] * 1e-3), a[2], 1, &|_, _| {}).unwrap();
    let c = analyse(&r);
    let first_contact = r.t.iter().zip(&r.gap).find(|(_, g)| **g <= 0.0).map(|(t, _)| *t);
    println!(
        "sep {} off {} T {}: min_gap {:.3} mm at {:.3} s, exchanges {} (first {:?}), overall min {:.3} mm at {:.3}, contact steps {} first {:?}, Re {:.2}, drag lo/up {:.4}/{:.4}, {:.1}s",
        a[0], a[1], a[2], c.min_gap * 1e3, c.min_gap_time, c.exchanges, c.first_exchange, r.min_gap * 1e3, r.min_gap_time,
        r.contact_steps, first_contact, c.reynolds_first_cycle, c.drafting_drag_lower, c.drafting_drag_upper, r.seconds
    );
}
