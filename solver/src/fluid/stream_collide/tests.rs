use super::*;
use crate::fluid::collision::{Bgk, CollisionOperator, Mrt, Trt};
use crate::fluid::kbc::Kbc;
use crate::lattice::{equilibrium, W};

/// A field with some structure, so that every lane of a block differs.
fn field<T: Real>(layout: &Layout) -> Vec<T> {
    let mut f = vec![T::ZERO; layout.len()];
    for y in -1..=layout.ny() as isize {
        for x in -1..=layout.nx() as isize {
            let r = 1.0 + 0.01 * ((x * 7 + y * 3).rem_euclid(11)) as f64;
            let feq = equilibrium::<f64>(r, 0.02 * ((x % 5) as f64 - 2.0) / 2.0, -0.01 + 0.003 * (y % 4) as f64);
            let n = layout.node(x, y);
            for (i, v) in feq.iter().enumerate() {
                f[layout.at(i, n)] = T::from_f64(*v);
            }
        }
    }
    f
}

fn all_configs() -> Vec<KernelConfig> {
    let mut v = Vec::new();
    for isa in [Isa::Baseline, Isa::Avx2, Isa::Avx512] {
        if !isa.available() {
            continue;
        }
        for stores in [Stores::Cached, Stores::NonTemporal] {
            for (rows_per_task, prefetch_lines) in [(1, 0), (3, 8), (64, 1)] {
                v.push(KernelConfig { isa, stores, rows_per_task, prefetch_lines });
            }
        }
    }
    v
}

fn same_for_every_config<T: Real, C: Collide<T> + Copy + Into<CollisionOperator<T>>, const FORCED: bool>(op: C) {
    same_for_every_config_stored::<T, C, FORCED, false>(op);
    same_for_every_config_stored::<T, C, FORCED, true>(op);
}

/// Every ISA, store kind and task size against the baseline instance, bitwise, and the baseline
/// against a node-by-node evaluation; populations zero-centred (f_i − w_i) when `CENTRED`.
fn same_for_every_config_stored<
    T: Real,
    C: Collide<T> + Copy + Into<CollisionOperator<T>>,
    const FORCED: bool,
    const CENTRED: bool,
>(
    op: C,
) {
    // Odd sizes: rows start at every alignment and end with partial blocks.
    for (nx, ny) in [(37, 5), (8, 3), (5, 4), (64, 9)] {
        let layout = Layout::new(nx, ny);
        let mut src = field::<T>(&layout);
        if CENTRED {
            for (k, f) in src.iter_mut().enumerate() {
                *f -= T::from_f64(W[k / layout.plane()]);
            }
        }
        let (fx, fy) = (T::from_f64(1e-5), T::from_f64(-2e-5));
        let force = FORCED.then_some([fx, fy]);
        let whole: CollisionOperator<T> = op.into();
        let reference = {
            let mut dst = vec![T::ZERO; layout.len()];
            let mut cfg = KernelConfig::auto::<T>(&layout);
            cfg.isa = Isa::Baseline;
            cfg.stores = Stores::Cached;
            assert_eq!(stream_collide_stored(&src, &mut dst, &layout, &whole, force, CENTRED, cfg), None);
            dst
        };
        for y in 0..ny as isize {
            for x in 0..nx as isize {
                let n = layout.node(x, y);
                let mut f = [T::ZERO; Q];
                for (i, fi) in f.iter_mut().enumerate() {
                    *fi = src[layout.at(i, layout.node(x - E[i][0] as isize, y - E[i][1] as isize))];
                }
                op.collide_stored::<FORCED, CENTRED>(&mut f, fx, fy);
                for (i, fi) in f.iter().enumerate() {
                    assert_eq!(fi.to_f64().to_bits(), reference[layout.at(i, n)].to_f64().to_bits());
                }
            }
        }
        for cfg in all_configs() {
            let mut dst = vec![T::ZERO; layout.len()];
            assert_eq!(stream_collide_stored(&src, &mut dst, &layout, &whole, force, CENTRED, cfg), None);
            let same = dst.iter().zip(&reference).all(|(a, b)| a.to_f64().to_bits() == b.to_f64().to_bits());
            assert!(same, "{cfg:?} differs from the baseline kernel at {nx}×{ny} (centred: {CENTRED})");
        }
    }
}

#[test]
fn every_isa_store_kind_and_task_size_gives_bitwise_the_same_step() {
    same_for_every_config::<f64, _, false>(Bgk::<f64>::new(0.7));
    same_for_every_config::<f64, _, true>(Trt::<f64>::new(0.7, 3.0 / 16.0));
    same_for_every_config::<f64, _, true>(Mrt::<f64>::new(0.6, 1.64, 1.54, 1.9));
    same_for_every_config::<f32, _, false>(Mrt::<f32>::new(0.6, 1.64, 1.54, 1.9));
    same_for_every_config::<f32, _, true>(Bgk::<f32>::new(0.9));
    same_for_every_config::<f32, _, false>(Trt::<f32>::new(0.9, 0.25));
    same_for_every_config::<f64, _, true>(Kbc::<f64>::new(0.51));
    same_for_every_config::<f64, _, false>(Kbc::<f64>::new(0.5001));
    same_for_every_config::<f32, _, true>(Kbc::<f32>::new(0.51));
}

#[test]
fn a_bad_node_is_reported_by_its_row_on_every_path() {
    let layout = Layout::new(29, 7);
    for cfg in all_configs() {
        for (x, y) in [(0, 0), (3, 4), (28, 6), (17, 2)] {
            let mut src = field::<f64>(&layout);
            src[layout.at(0, layout.node(x, y))] = f64::NAN;
            let mut dst = vec![0.0; layout.len()];
            let op = CollisionOperator::from(Bgk::<f64>::new(0.8));
            let bad = stream_collide_with(&src, &mut dst, &layout, &op, None, cfg);
            assert_eq!(bad, Some(y as usize), "{cfg:?} node ({x}, {y})");
        }
    }
}
