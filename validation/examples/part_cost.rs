//! Lab: the coupling's cost per part for N discs in the DKT domain. usage: part_cost DISCS STEPS
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let discs: usize = a.get(1).and_then(|v| v.parse().ok()).unwrap_or(100);
    let steps: usize = a.get(2).and_then(|v| v.parse().ok()).unwrap_or(50);
    let c = validation::bench::coupling_cost::coupling_cost(100, 1000, discs, steps).expect("runs");
    println!("{c:?}");
}
