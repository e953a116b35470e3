//! Rows of a population buffer held by one task: the rows a kernel task has just written,
//! handed to an overlay in the same task so that it rewrites some of their nodes without a
//! second pass over the buffer or a second fork–join.

use super::layout::Layout;
use super::link_rows::RowCopies;
use crate::lattice::{E, Q};
use std::marker::PhantomData;
use std::ops::Range;

/// What a kernel task runs on the rows of the destination it has just written, with what those
/// rows pulled from the source (see [`super::stream_collide::stream_collide_banded`]).
pub type AfterBand<'h, T> = &'h (dyn Fn(Pulled<'_, T>, BandRows<'_, T>) + Sync);

/// The source buffer of a step: ready (its halo and solid nodes already filled), or filled by
/// the kernel's tasks, each with the link targets its own rows pull, before computing them.
pub struct Source<'a, T> {
    ptr: *mut T,
    len: usize,
    links: Option<&'a RowCopies>,
    _buffer: PhantomData<&'a mut [T]>,
}

// SAFETY: the tasks that share a source fill disjoint entries (`fill_rows`'s contract).
unsafe impl<T: Send + Sync> Sync for Source<'_, T> {}

impl<'a, T: Copy> Source<'a, T> {
    /// A source whose halo is filled; the step only reads it.
    pub fn ready(buffer: &'a [T]) -> Self {
        // Never written through: `links` is None.
        Self { ptr: buffer.as_ptr() as *mut T, len: buffer.len(), links: None, _buffer: PhantomData }
    }

    /// A source whose plain-copy links `links` the kernel's tasks fill band by band.
    ///
    /// # Panics
    /// If the buffer is shorter than what the links fill or read.
    pub(crate) fn filled_by_rows(buffer: &'a mut [T], links: &'a RowCopies) -> Self {
        assert!(buffer.len() >= links.bound(), "a buffer shorter than its links");
        Self { ptr: buffer.as_mut_ptr(), len: buffer.len(), links: Some(links), _buffer: PhantomData }
    }

    /// Elements in the buffer.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the buffer is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The buffer's start, for the kernel's raw reads.
    pub(crate) fn ptr(&self) -> *mut T {
        self.ptr
    }

    /// Whether the tasks may fill this source's links for a step on `layout`: the links were
    /// planned for it (or there are none to fill).
    pub(crate) fn fits(&self, layout: &Layout) -> bool {
        self.links.is_none_or(|l| l.layout() == layout)
    }

    /// Fills the link targets that rows `rows` pull, if the tasks fill them.
    ///
    /// # Safety
    /// The buffer holds `layout.len()` elements of the layout the links were planned for,
    /// and no other thread touches the entries rows `rows` pull during the call (each kernel
    /// task calls it for its own rows, before reading them).
    pub(crate) unsafe fn fill_rows(&self, rows: Range<usize>) {
        if let Some(links) = self.links {
            links.fill(self.ptr, rows);
        }
    }
}

/// Read access to the populations that interior rows `rows` (halo columns included) pull
/// from a source buffer: f_i at plane index n − e_i for nodes n of those rows. In a step that
/// fills the halo band by band, the task holding these rows alone wrote any of those entries.
#[derive(Clone, Copy)]
pub struct Pulled<'a, T> {
    ptr: *const T,
    sx: usize,
    /// Interior rows start .. end.
    rows: [usize; 2],
    offsets: [isize; Q],
    _buffer: PhantomData<&'a [T]>,
}

// SAFETY: read-only access to entries nothing writes while a handle lives (see `from_raw`).
unsafe impl<T: Sync> Send for Pulled<'_, T> {}
unsafe impl<T: Sync> Sync for Pulled<'_, T> {}

impl<'a, T: Copy> Pulled<'a, T> {
    /// What every row pulls from `buffer`.
    ///
    /// # Panics
    /// If `buffer` is shorter than `layout.len()`.
    pub fn whole(buffer: &'a [T], layout: &Layout) -> Self {
        assert!(buffer.len() >= layout.len(), "a buffer shorter than its layout");
        // SAFETY: the buffer holds the layout's nine planes and is borrowed for 'a.
        unsafe { Self::from_raw(buffer.as_ptr(), layout, 0..layout.ny()) }
    }

    /// # Safety
    /// `ptr` points to `layout.len()` elements valid for 'a, `rows` lies within
    /// `0..layout.ny()`, and nothing writes the entries those rows pull during 'a.
    pub(crate) unsafe fn from_raw(ptr: *const T, layout: &Layout, rows: Range<usize>) -> Self {
        debug_assert!(rows.end <= layout.ny());
        let sx = layout.sx() as isize;
        let offsets =
            std::array::from_fn(|i| (i * layout.plane()) as isize - (E[i][0] as isize + E[i][1] as isize * sx));
        Self { ptr, sx: layout.sx(), rows: [rows.start, rows.end], offsets, _buffer: PhantomData }
    }

    /// The interior rows (y) whose pulls are held.
    pub fn rows(&self) -> Range<usize> {
        self.rows[0]..self.rows[1]
    }

    /// The pulls of rows `rows`, a part of those held.
    ///
    /// # Panics
    /// If `rows` is not within the rows held.
    pub fn within(self, rows: Range<usize>) -> Self {
        assert!(rows.start >= self.rows[0] && rows.end <= self.rows[1], "rows {rows:?} outside {:?}", self.rows());
        Self { rows: [rows.start, rows.end], ..self }
    }

    /// Population `i` pulled into the `W` nodes from plane index `node` on (f_i at node − e_i).
    #[inline(always)]
    pub fn pull<const W: usize>(&self, i: usize, node: usize) -> [T; W] {
        let (lo, hi) = ((self.rows[0] + 1) * self.sx, (self.rows[1] + 1) * self.sx);
        // `W <= hi - node`, not `node + W <= hi`: no overflow for any node.
        assert!(
            i < Q && node >= lo && node <= hi && W <= hi - node,
            "node {node} (+{W}) outside rows {:?}",
            self.rows()
        );
        // Any node of an interior row pulls from within the nine planes (a node of the halo
        // columns pulls entries no interior node reads, which no link writes).
        let at = (node as isize + self.offsets[i]) as usize;
        // SAFETY: within the buffer (above), and nothing writes it while the handle lives.
        unsafe { std::ptr::read_unaligned(self.ptr.add(at) as *const [T; W]) }
    }
}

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
        assert!(i < Q && node >= lo && node <= hi && W <= hi - node, "node {node} (+{W}) outside rows {:?}", self.rows);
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
    fn a_band_pulls_from_its_rows_only() {
        let layout = Layout::new(5, 4);
        let buf: Vec<f64> = (0..layout.len()).map(|k| k as f64).collect();
        let pulled = Pulled::whole(&buf, &layout).within(1..3);
        let n = layout.node(2, 1);
        // f_5 (e = (1, 1)) pulled into (2, 1) comes from (1, 0).
        assert_eq!(
            pulled.pull::<2>(5, n),
            [buf[layout.at(5, layout.node(1, 0))], buf[layout.at(5, layout.node(2, 0))]]
        );
        let outside = layout.node(0, 3);
        assert!(std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| pulled.pull::<1>(0, outside))).is_err());
        // A node whose block end would overflow is outside too.
        assert!(std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| pulled.pull::<2>(0, usize::MAX))).is_err());
    }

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
