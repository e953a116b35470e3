//! The analytical cases at quick fidelity: every check must pass (the checks themselves state
//! their references and tolerances, in `validation/src/cases/`).

use validation::cases::{self, Fidelity, RunContext};

fn run_case(name: &str) {
    let case = cases::find(name).expect("case is registered");
    let dir = std::env::temp_dir().join(format!("lbdem-test-{name}-{}", std::process::id()));
    let result = case.run(Fidelity::Quick, &RunContext::silent(&dir)).expect("case runs");
    for c in &result.checks {
        println!("{:>6} {} = {:e} (limit {:e})", if c.passed { "ok" } else { "FAIL" }, c.name, c.value, c.limit);
    }
    assert!(
        result.passed,
        "{name}: failed checks: {:?}",
        result.checks.iter().filter(|c| !c.passed).map(|c| &c.name).collect::<Vec<_>>()
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn poiseuille_quick() {
    run_case("poiseuille");
}

#[test]
fn couette_quick() {
    run_case("couette");
}

#[test]
fn taylor_green_quick() {
    run_case("taylor-green");
}

#[test]
fn womersley_quick() {
    run_case("womersley");
}
