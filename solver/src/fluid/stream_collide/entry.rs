//! The kernel's public entry points, one per precision, compiled inside this crate.
//!
//! Rust compiles a generic function in every crate that instantiates it (release builds share
//! no instances), so a generic kernel call in `Fluid<T>` made each test, example and binary
//! compile the kernel's instances again: four operators × forcing × storage form × three
//! instruction sets, 48 per precision (the store kind is chosen per row). [`KernelPrecision`]
//! is implemented for `f32` and `f64` here; its non-generic methods are compiled once and
//! linked everywhere else.
//!
//! rustc assigns a generic method's instances to the code generation unit of its type's module,
//! so all of them used to land in one unit, compiled by one LLVM thread. Each operator and
//! precision has a module of its own below with a non-generic band function; the kernel's
//! inlinable body is generated there, and in optimised builds the units compile in parallel (as
//! many as the profile's `codegen-units`; one unit or fat LTO undoes it). The band functions must
//! stay free functions called through a pointer: as trait impls they would follow their self
//! type's module, and a direct call from the rayon closure would copy them into rayon's units.

use super::{stream_collide_typed, Isa, Kernel, KernelConfig};
use crate::fluid::band_rows::{AfterBand, Source};
use crate::fluid::collision::{Bgk, CollisionOperator, Mrt, Trt};
use crate::fluid::kbc::Kbc;
use crate::fluid::layout::Layout;
use crate::real::Real;
use std::ops::Range;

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
    T::stream_collide_op(Source::ready(src), dst, layout, op, force, false, config, None)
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
    T::stream_collide_op(Source::ready(src), dst, layout, op, force, centred, config, None)
}

/// [`stream_collide_stored`] from `src` (whose links the tasks may fill, each for its rows,
/// before computing them), and `after` run by each rayon task on the rows of `dst` it has
/// just written and what they pulled, before the task ends: an overlay that rewrites a few
/// nodes (partially saturated cells) does so while its rows are in the cache, inside the
/// step's one fork–join.
///
/// # Panics
/// As [`stream_collide_with`].
#[allow(clippy::too_many_arguments)]
pub fn stream_collide_banded<T: Real>(
    src: Source<'_, T>,
    dst: &mut [T],
    layout: &Layout,
    op: &CollisionOperator<T>,
    force: Option<[T; 2]>,
    centred: bool,
    config: KernelConfig,
    after: AfterBand<'_, T>,
) -> Option<usize> {
    T::stream_collide_op(src, dst, layout, op, force, centred, config, Some(after))
}

/// A precision the kernel is compiled for (`f32`, `f64`): a supertrait of [`Real`], so that
/// generic code reaches the instances compiled in this crate.
pub trait KernelPrecision: Sized {
    /// [`stream_collide_banded`]; call that or [`stream_collide_stored`] instead.
    #[allow(clippy::too_many_arguments)]
    fn stream_collide_op(
        src: Source<'_, Self>,
        dst: &mut [Self],
        layout: &Layout,
        op: &CollisionOperator<Self>,
        force: Option<[Self; 2]>,
        centred: bool,
        config: KernelConfig,
        after: Option<AfterBand<'_, Self>>,
    ) -> Option<usize>;
}

/// A module per operator and precision holding its band function (see the module docs).
macro_rules! band_units {
    ($($unit:ident: $op:ident<$t:ty>;)*) => {$(
        mod $unit {
            use super::*;

            /// `Kernel::band` for this operator with forcing and storage form chosen at run time.
            ///
            /// # Safety
            /// As `Kernel::band`.
            #[inline(never)]
            pub(super) unsafe fn band(
                k: &Kernel<$t>,
                op: &$op<$t>,
                forced: bool,
                centred: bool,
                isa: Isa,
                nt: bool,
                rows: Range<usize>,
            ) -> Option<usize> {
                match (forced, centred) {
                    (false, false) => k.band::<$op<$t>, false, false>(isa, nt, op, rows),
                    (false, true) => k.band::<$op<$t>, false, true>(isa, nt, op, rows),
                    (true, false) => k.band::<$op<$t>, true, false>(isa, nt, op, rows),
                    (true, true) => k.band::<$op<$t>, true, true>(isa, nt, op, rows),
                }
            }
        }
    )*};
}

band_units! {
    bgk_f32: Bgk<f32>;
    trt_f32: Trt<f32>;
    mrt_f32: Mrt<f32>;
    kbc_f32: Kbc<f32>;
    bgk_f64: Bgk<f64>;
    trt_f64: Trt<f64>;
    mrt_f64: Mrt<f64>;
    kbc_f64: Kbc<f64>;
}

macro_rules! kernel_precision {
    ($t:ty, $bgk:ident, $trt:ident, $mrt:ident, $kbc:ident) => {
        impl KernelPrecision for $t {
            // Never inlined: an inlinable body would be compiled again in the calling crate.
            #[inline(never)]
            fn stream_collide_op(
                src: Source<'_, Self>,
                dst: &mut [Self],
                layout: &Layout,
                op: &CollisionOperator<Self>,
                force: Option<[Self; 2]>,
                centred: bool,
                config: KernelConfig,
                after: Option<AfterBand<'_, Self>>,
            ) -> Option<usize> {
                macro_rules! run {
                    ($o:expr, $band:path) => {
                        stream_collide_typed(src, dst, layout, $o, force, centred, config, $band, after)
                    };
                }
                match op {
                    CollisionOperator::Bgk(o) => run!(o, $bgk::band),
                    CollisionOperator::Trt(o) => run!(o, $trt::band),
                    CollisionOperator::Mrt(o) => run!(o, $mrt::band),
                    CollisionOperator::Kbc(o) => run!(o, $kbc::band),
                }
            }
        }
    };
}

kernel_precision!(f32, bgk_f32, trt_f32, mrt_f32, kbc_f32);
kernel_precision!(f64, bgk_f64, trt_f64, mrt_f64, kbc_f64);
