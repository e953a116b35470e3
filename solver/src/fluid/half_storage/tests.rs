use super::*;
use crate::fluid::collision::{Bgk, Mrt, Trt};
use crate::fluid::kbc::Kbc;
use crate::lattice::equilibrium;

/// A periodic field near rest with a shear wave and some noise, stored zero-centred in 16 bits.
fn field(layout: &Layout) -> Vec<u16> {
    let mut f = vec![0u16; layout.len()];
    for y in 0..layout.ny() as isize {
        for x in 0..layout.nx() as isize {
            let t = (x * 7 + y * 13) as f64;
            let (ux, uy) = (0.05 * (0.3 * t).sin(), 0.03 * (0.11 * t).cos());
            let feq = equilibrium::<f64>(1.0 + 0.01 * (0.7 * t).sin(), ux, uy);
            for (i, v) in feq.iter().enumerate() {
                let noise = 1e-3 * ((i as f64 + 1.0) * t * 0.37).sin();
                f[layout.at(i, layout.node(x, y))] = store(i, v + noise);
            }
        }
    }
    f
}

/// The step node by node from its definition: pull from the periodic image, decode, the
/// operator's scalar f32 collision of the centred form, encode.
fn reference(src: &[u16], layout: &Layout, op: &CollisionOperator<f32>, force: Option<[f32; 2]>) -> Vec<u16> {
    let mut dst = vec![0u16; layout.len()];
    let (nx, ny) = (layout.nx() as isize, layout.ny() as isize);
    for y in 0..ny {
        for x in 0..nx {
            let mut f: [f32; Q] = std::array::from_fn(|i| {
                let (sx, sy) = ((x - E[i][0] as isize).rem_euclid(nx), (y - E[i][1] as isize).rem_euclid(ny));
                decode(src[layout.at(i, layout.node(sx, sy))])
            });
            let [fx, fy] = force.unwrap_or([0.0; 2]);
            macro_rules! collide {
                ($o:expr) => {
                    if force.is_some() {
                        $o.collide_stored::<true, true>(&mut f, fx, fy)
                    } else {
                        $o.collide_stored::<false, true>(&mut f, fx, fy)
                    }
                };
            }
            match op {
                CollisionOperator::Bgk(o) => collide!(o),
                CollisionOperator::Trt(o) => collide!(o),
                CollisionOperator::Mrt(o) => collide!(o),
                CollisionOperator::Kbc(o) => collide!(o),
            };
            for (i, v) in f.iter().enumerate() {
                dst[layout.at(i, layout.node(x, y))] = encode(*v);
            }
        }
    }
    dst
}

fn interior(f: &[u16], layout: &Layout) -> Vec<u16> {
    let mut v = Vec::new();
    for i in 0..Q {
        for y in 0..layout.ny() as isize {
            for x in 0..layout.nx() as isize {
                v.push(f[layout.at(i, layout.node(x, y))]);
            }
        }
    }
    v
}

fn configs() -> Vec<KernelConfig> {
    let mut v = Vec::new();
    for isa in [Isa::Baseline, Isa::Avx2, Isa::Avx512].into_iter().filter(|&i| available(i)) {
        for stores in [Stores::Cached, Stores::NonTemporal] {
            for (rows_per_task, prefetch_lines) in [(1, 0), (3, 8), (64, 2)] {
                v.push(KernelConfig { isa, stores, rows_per_task, prefetch_lines });
            }
        }
    }
    v
}

/// Every instruction set, store kind, task size and thread count gives the bits of decoding,
/// colliding in f32 node by node and encoding, for each operator with and without a body
/// force, on rows shorter than a block, shorter than a line and longer, with the buffers
/// starting anywhere in a cache line (planes a whole number of lines apart, so that the
/// non-temporal path streams wherever a row holds a whole line).
#[test]
fn a_step_is_decode_then_the_f32_collision_then_encode_on_every_path() {
    let ops: [CollisionOperator<f32>; 4] = [
        Bgk::new(0.53).into(),
        Trt::new(0.6, 0.25).into(),
        Mrt::new(0.7, 1.64, 1.54, 1.9).into(),
        Kbc::new(0.51).into(),
    ];
    let pools: Vec<_> = [1, 3].map(|t| rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap()).into();
    for (nx, ny) in [(77, 9), (5, 4), (16, 3), (8, 5), (20, 4), (33, 6)] {
        let layout = Layout::with_plane(nx, ny, Layout::new(nx, ny).plane().next_multiple_of(LINE)).unwrap();
        let src = field(&layout);
        for op in &ops {
            for force in [None, Some([2e-5f32, -1e-5])] {
                let want = interior(&reference(&src, &layout, op, force), &layout);
                for config in configs() {
                    for (pool, shift) in pools.iter().flat_map(|p| [0, 7, 19].map(|k| (p, k))) {
                        let (mut s, mut d) = (vec![0u16; layout.len() + LINE], vec![0u16; layout.len() + LINE]);
                        s[shift..shift + layout.len()].copy_from_slice(&src);
                        let (s, d) = (&mut s[shift..], &mut d[shift..]);
                        let bad = pool.install(|| stream_collide_f16(s, d, &layout, op, force, config));
                        assert_eq!(bad, None);
                        let what = format!(
                            "{} {nx}×{ny} {config:?} {} threads, shift {shift}, force {force:?}",
                            op.name(),
                            pool.current_num_threads()
                        );
                        assert!(interior(d, &layout) == want, "{what}");
                    }
                }
            }
        }
    }
}

/// A row of negative densities is reported: the first row whose nodes pull from it.
#[test]
fn a_bad_row_is_reported() {
    let layout = Layout::new(40, 12);
    let mut src = field(&layout);
    for i in 0..Q {
        for x in 0..40 {
            src[layout.at(i, layout.node(x, 5))] = encode(-1.0);
        }
    }
    for config in configs() {
        let mut s = src.clone();
        let mut d = vec![0u16; layout.len()];
        let op = CollisionOperator::Bgk(Bgk::new(0.6));
        assert_eq!(stream_collide_f16(&mut s, &mut d, &layout, &op, None, config), Some(4), "{config:?}");
    }
}

/// The stored form round-trips a population to binary16's precision of its deviation.
#[test]
fn the_stored_form_keeps_the_deviation_to_its_precision() {
    for (i, &w) in WEIGHTS.iter().enumerate() {
        for d in [3e-2, -2e-3, 1e-4, 0.0] {
            let back = load(i, store(i, w + d));
            assert!((back - (w + d)).abs() <= d.abs() * 4.9e-4 + 1e-12, "{i} {d}: {back}");
        }
    }
}
