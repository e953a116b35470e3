//! Quick variants of the moving-particle cases, run by `cargo test --release`:
//! the paper's most viscous settling disc reaches the FEM terminal velocity on the centreline,
//! a disc in the 4 D channel migrates to the centreline, and the DKT pair's first minimum gap
//! comes at the paper's depth and time with the lower disc feeling the larger drag while drafting.

use validation::cases::dkt::DktPaper;
use validation::cases::settling::{SettlingChannel4, SettlingPaper};
use validation::cases::{Case, Fidelity, RunContext};
use validation::results::CaseResult;

fn run(case: &dyn Case) -> CaseResult {
    let dir = std::env::temp_dir().join(format!("lbdem-test-{}-{}", case.name(), std::process::id()));
    let result = case.run(Fidelity::Quick, &RunContext::silent(&dir)).expect("the case runs");
    for c in &result.checks {
        println!(
            "{} {}: {} (ref {:?}, limit {})",
            if c.passed { "ok  " } else { "FAIL" },
            c.name,
            c.value,
            c.reference,
            c.limit
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn assert_passed(result: &CaseResult) {
    let failed: Vec<&str> = result.checks.iter().filter(|c| !c.passed).map(|c| c.name.as_str()).collect();
    assert!(failed.is_empty(), "{}: failed checks {failed:?}", result.case);
}

#[test]
fn settling_paper_quick_reaches_the_fem_terminal_velocity_on_the_centreline() {
    assert_passed(&run(&SettlingPaper));
}

#[test]
fn settling_channel4_quick_migrates_to_the_centreline() {
    assert_passed(&run(&SettlingChannel4));
}

#[test]
fn dkt_quick_first_kiss_comes_at_the_papers_time_after_drafting() {
    // The first cycle of the calibrated start: gap and time within 20 % of the paper's, and
    // the lower disc feeling the larger drag while drafting.
    assert_passed(&run(&DktPaper));
}
