//! Memory layout of the populations: nine planes (structure of arrays), each holding the
//! `nx × ny` interior nodes plus a one-node halo ring that boundary rules fill before a step.

/// Extra elements after each plane, so that the 18 streams of a step do not share L1 sets when
/// the plane size is a power of two (4K aliasing: addresses a multiple of 4 KiB apart fall in
/// the same L1 set).
const PLANE_PAD: usize = 48;

/// Geometry of one population buffer. The fields are private and only [`Layout::new`] makes
/// one, so `sx`, `plane` and [`Layout::len`] always agree with `nx × ny`: the raw kernels
/// trust them after checking a buffer against `len()` alone.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    nx: usize,
    ny: usize,
    sx: usize,
    plane: usize,
}

impl Layout {
    /// The layout of an `nx × ny` interior.
    ///
    /// # Panics
    /// If the buffer length `9 × plane` does not fit in `isize` (the kernels offset pointers
    /// by signed plane distances).
    pub fn new(nx: usize, ny: usize) -> Self {
        let sizes = || -> Option<(usize, usize)> {
            let sx = nx.checked_add(2)?;
            let nodes = sx.checked_mul(ny.checked_add(2)?)?;
            let plane = nodes.checked_next_multiple_of(16)?.checked_add(PLANE_PAD)?;
            let len = plane.checked_mul(9)?;
            (len <= isize::MAX as usize).then_some((sx, plane))
        };
        let (sx, plane) = sizes().unwrap_or_else(|| panic!("a {nx} × {ny} lattice does not fit in memory"));
        Self { nx, ny, sx, plane }
    }

    /// As [`Layout::new`] with a chosen plane distance (for experiments with the planes'
    /// cache alignment); `None` unless a plane holds the `(nx + 2)(ny + 2)` nodes and the
    /// buffer fits in `isize`.
    pub fn with_plane(nx: usize, ny: usize, plane: usize) -> Option<Self> {
        let l = Self::new(nx, ny);
        let nodes = l.sx * (ny + 2);
        (plane >= nodes && plane.checked_mul(9).is_some_and(|len| len <= isize::MAX as usize))
            .then_some(Self { plane, ..l })
    }

    /// Interior nodes along x.
    #[inline(always)]
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Interior nodes along y.
    #[inline(always)]
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Row stride, `nx + 2` (halo on both sides).
    #[inline(always)]
    pub fn sx(&self) -> usize {
        self.sx
    }

    /// Distance in elements between consecutive population planes.
    #[inline(always)]
    pub fn plane(&self) -> usize {
        self.plane
    }

    /// Index within a plane of node (x, y); the interior is 0 ≤ x < nx, 0 ≤ y < ny and the halo
    /// is x = −1, nx or y = −1, ny.
    #[inline(always)]
    pub fn node(&self, x: isize, y: isize) -> usize {
        ((y + 1) as usize) * self.sx + (x + 1) as usize
    }

    /// Index in the buffer of population `i` at plane index `node`.
    #[inline(always)]
    pub fn at(&self, i: usize, node: usize) -> usize {
        i * self.plane + node
    }

    /// Elements in one buffer (nine planes).
    pub fn len(&self) -> usize {
        9 * self.plane
    }

    /// True when the layout has no interior nodes.
    pub fn is_empty(&self) -> bool {
        self.nx == 0 || self.ny == 0
    }

    /// Interior node count.
    pub fn interior(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether (x, y) is an interior node.
    #[inline(always)]
    pub fn contains(&self, x: isize, y: isize) -> bool {
        x >= 0 && y >= 0 && (x as usize) < self.nx && (y as usize) < self.ny
    }
}
