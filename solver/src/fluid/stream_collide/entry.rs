//! The kernel's public entry points, one per precision, compiled inside this crate.
//!
//! Rust compiles a generic function in every crate that instantiates it (release builds share
//! no instances), so a generic kernel call in `Fluid<T>` made each test, example and binary
//! compile the kernel's instances again: four operators × forcing × storage form × three
//! instruction sets × two store kinds, 96 per precision. [`KernelPrecision`] is implemented for
//! `f32` and `f64` here; its non-generic methods are compiled once and linked everywhere else.

use super::{stream_collide_typed, KernelConfig};
use crate::fluid::collision::{Collide, CollisionOperator};
use crate::fluid::layout::Layout;
use crate::real::Real;

/// Runs one step from `src` into `dst` with operator `op` and uniform body force `force`
/// (lattice units; `None` leaves the forcing term out). Returns the first row (lowest y) holding
/// a node whose density is not positive or finite or whose speed reaches the lattice sound
/// speed.
///
/// # Panics
/// If a buffer is shorter than `layout.len()`.
pub fn stream_collide<T: Real>(
    src: &[T],
    dst: &mut [T],
    layout: &Layout,
    op: &CollisionOperator<T>,
    force: Option<[T; 2]>,
) -> Option<usize> {
    stream_collide_with(src, dst, layout, op, force, KernelConfig::auto::<T>(layout))
}

/// [`stream_collide`] with explicit kernel choices (for benchmarks and tests). Every choice
/// gives bitwise the same result.
///
/// # Panics
/// If a buffer is shorter than `layout.len()` or `config.isa` is not available on this CPU.
pub fn stream_collide_with<T: Real>(
    src: &[T],
    dst: &mut [T],
    layout: &Layout,
    op: &CollisionOperator<T>,
    force: Option<[T; 2]>,
    config: KernelConfig,
) -> Option<usize> {
    T::stream_collide_op(src, dst, layout, op, force, false, config)
}

/// [`stream_collide_with`] on populations in the stored form: zero-centred (f_i − w_i in both
/// buffers) when `centred`, as they are otherwise ([`Collide::collide_stored`]).
///
/// # Panics
/// As [`stream_collide_with`].
pub fn stream_collide_stored<T: Real>(
    src: &[T],
    dst: &mut [T],
    layout: &Layout,
    op: &CollisionOperator<T>,
    force: Option<[T; 2]>,
    centred: bool,
    config: KernelConfig,
) -> Option<usize> {
    T::stream_collide_op(src, dst, layout, op, force, centred, config)
}

/// A precision the kernel is compiled for (`f32`, `f64`): a supertrait of [`Real`], so that
/// generic code reaches the instances compiled in this crate.
pub trait KernelPrecision: Sized {
    /// [`stream_collide_stored`]; call that instead.
    fn stream_collide_op(
        src: &[Self],
        dst: &mut [Self],
        layout: &Layout,
        op: &CollisionOperator<Self>,
        force: Option<[Self; 2]>,
        centred: bool,
        config: KernelConfig,
    ) -> Option<usize>;
}

macro_rules! kernel_precision {
    ($t:ty) => {
        impl KernelPrecision for $t {
            // Never inlined: an inlinable body would be compiled again in the calling crate.
            #[inline(never)]
            fn stream_collide_op(
                src: &[Self],
                dst: &mut [Self],
                layout: &Layout,
                op: &CollisionOperator<Self>,
                force: Option<[Self; 2]>,
                centred: bool,
                config: KernelConfig,
            ) -> Option<usize> {
                match op {
                    CollisionOperator::Bgk(c) => typed(src, dst, layout, c, force, centred, config),
                    CollisionOperator::Trt(c) => typed(src, dst, layout, c, force, centred, config),
                    CollisionOperator::Mrt(c) => typed(src, dst, layout, c, force, centred, config),
                    CollisionOperator::Kbc(c) => typed(src, dst, layout, c, force, centred, config),
                }
            }
        }
    };
}

kernel_precision!(f32);
kernel_precision!(f64);

/// Selects the instance for the forcing and storage form.
fn typed<T: Real, C: Collide<T>>(
    src: &[T],
    dst: &mut [T],
    layout: &Layout,
    op: &C,
    force: Option<[T; 2]>,
    centred: bool,
    config: KernelConfig,
) -> Option<usize> {
    match (force, centred) {
        (None, false) => stream_collide_typed::<T, C, false, false>(src, dst, layout, op, T::ZERO, T::ZERO, config),
        (None, true) => stream_collide_typed::<T, C, false, true>(src, dst, layout, op, T::ZERO, T::ZERO, config),
        (Some([fx, fy]), false) => stream_collide_typed::<T, C, true, false>(src, dst, layout, op, fx, fy, config),
        (Some([fx, fy]), true) => stream_collide_typed::<T, C, true, true>(src, dst, layout, op, fx, fy, config),
    }
}
