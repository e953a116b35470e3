//! Lab: the coupling's cost per part for N discs in the DKT domain, on a pool of
//! RAYON_NUM_THREADS threads as `lbdem bench` runs it. usage: part_cost DISCS STEPS
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let discs: usize = a.get(1).and_then(|v| v.parse().ok()).unwrap_or(100);
    let steps: usize = a.get(2).and_then(|v| v.parse().ok()).unwrap_or(50);
    let pool = rayon::ThreadPoolBuilder::new().build().expect("a pool");
    let c = validation::bench::coupled::disc_cost(&pool, steps).expect("runs");
    assert_eq!(discs, c.discs, "the bench's disc count");
    println!("{c:?}");
}
