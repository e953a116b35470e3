//! Rows of a population buffer held by one task: the rows a kernel task has just written,
//! handed to an overlay in the same task so that it rewrites some of their nodes without a
//! second pass over the buffer or a second fork–join.

use super::layout::Layout;
use crate::lattice::Q;
use std::marker::PhantomData;
use std::ops::Range;

/// What a kernel task runs on the rows of the destination it has just written (see
/// [`super::stream_collide::stream_collide_banded`]).
pub type AfterBand<'h, T> = &'h (dyn Fn(BandRows<'_, T>) + Sync);

/// Exclusive access to interior rows `rows` (all nine planes, halo columns included) of a
/// buffer laid out by a [`Layout`]. Reads and writes outside those rows panic, so two handles
/// to disjoint rows can never touch the same element.
pub struct BandRows<'a, T> {
    ptr: *mut T,
    plane: usize,
    sx: usize,
    rows: Range<usize>,
    _buffer: PhantomData<&'a mut [T]>,
}

// SAFETY: a handle is the only access to its rows for 'a (see the constructors); sending it to
// another thread moves that access. It is not Sync: reads and writes go through `&self`.
unsafe impl<T: Send> Send for BandRows<'_, T> {}

impl<'a, T: Copy> BandRows<'a, T> {
    /// Every row of `buffer`.
    ///
    /// # Panics
    /// If `buffer` is shorter than `layout.len()`.
    pub fn whole(buffer: &'a mut [T], layout: &Layout) -> Self {
        assert!(buffer.len() >= layout.len(), "a buffer shorter than its layout");
        // SAFETY: the buffer holds the layout's nine planes and is borrowed mutably for 'a.
        unsafe { Self::from_raw(buffer.as_mut_ptr(), layout, 0..layout.ny()) }
    }

    /// # Safety
    /// `ptr` points to `layout.len()` elements valid for 'a, `rows` lies within
    /// `0..layout.ny()`, and nothing else reads or writes those rows of any plane during 'a.
    pub(crate) unsafe fn from_raw(ptr: *mut T, layout: &Layout, rows: Range<usize>) -> Self {
        debug_assert!(rows.end <= layout.ny());
        Self { ptr, plane: layout.plane(), sx: layout.sx(), rows, _buffer: PhantomData }
    }

    /// The interior rows (y) held.
    pub fn rows(&self) -> Range<usize> {
        self.rows.clone()
    }

    /// Splits into rows `start..at` and `at..end`.
    ///
    /// # Panics
    /// If `at` lies outside the rows held.
    pub fn split_at(self, at: usize) -> (Self, Self) {
        assert!(self.rows.contains(&at) || at == self.rows.end, "row {at} outside {:?}", self.rows);
        let lower = Self { rows: self.rows.start..at, ..self };
        let upper = Self { rows: at..self.rows.end, ..self };
        (lower, upper)
    }

    /// Plane index of the first element of population `i` at the `W` nodes from `node` on,
    /// checked to lie within the rows held (interior row y owns plane indices (y + 1)·sx ..
    /// (y + 2)·sx).
    #[inline(always)]
    fn index<const W: usize>(&self, i: usize, node: usize) -> usize {
        let (lo, hi) = ((self.rows.start + 1) * self.sx, (self.rows.end + 1) * self.sx);
        assert!(i < Q && node >= lo && node + W <= hi, "node {node} (+{W}) outside rows {:?}", self.rows);
        i * self.plane + node
    }

    /// Population `i` of the `W` nodes from plane index `node` on.
    #[inline(always)]
    pub fn read<const W: usize>(&self, i: usize, node: usize) -> [T; W] {
        let at = self.index::<W>(i, node);
        // SAFETY: checked inside the rows this handle alone accesses.
        unsafe { std::ptr::read_unaligned(self.ptr.add(at) as *const [T; W]) }
    }

    /// Writes population `i` of the `W` nodes from plane index `node` on.
    #[inline(always)]
    pub fn write<const W: usize>(&self, i: usize, node: usize, v: [T; W]) {
        let at = self.index::<W>(i, node);
        // SAFETY: as in `read`; the handle is not Sync, so no other thread writes through it.
        unsafe { std::ptr::write_unaligned(self.ptr.add(at) as *mut [T; W], v) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_band_reaches_its_rows_only() {
        let layout = Layout::new(5, 4);
        let mut buf = vec![0.0f64; layout.len()];
        let (lower, upper) = BandRows::whole(&mut buf, &layout).split_at(2);
        let (a, b) = (layout.node(0, 1), layout.node(0, 2));
        lower.write::<2>(3, a, [1.0, 2.0]);
        upper.write::<1>(8, b, [3.0]);
        assert_eq!(lower.read::<2>(3, a), [1.0, 2.0]);
        assert!(std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| lower.read::<1>(0, b))).is_err());
        assert!(std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| upper.write::<1>(0, a, [9.0]))).is_err());
        assert_eq!((buf[layout.at(3, a + 1)], buf[layout.at(8, b)]), (2.0, 3.0));
    }
}
