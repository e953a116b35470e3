//! The many-disc case at quick fidelity (8 bidisperse discs, 48 mm box): the bed comes to rest,
//! the floor's reaction balances Σ (ρ_s − ρ_f) V g within 1 %, and no contact overlaps by more
//! than 1 % of the small radius. About 8 s of CPU.

use validation::cases::sedimentation_bed::SedimentationBed;
use validation::cases::{Case, Fidelity, RunContext};

#[test]
fn a_quick_bed_comes_to_rest_on_the_floor_with_its_weight_on_the_floor() {
    let dir = std::env::temp_dir().join(format!("lbdem-bed-{}", std::process::id()));
    let result = SedimentationBed.run(Fidelity::Quick, &RunContext::silent(&dir)).expect("the case runs");
    for c in &result.checks {
        assert!(c.passed, "{}: {} (limit {})", c.name, c.value, c.limit);
    }
    assert_eq!(result.checks.len(), 4);
    assert!(result.config["at_rest_at_s"].is_number(), "the rest rule was met");
    let _ = std::fs::remove_dir_all(&dir);
}
