//! Population buffers backed by transparent huge pages where Linux offers them.
//!
//! A step streams nine read and nine write planes at once. With 4 KiB pages each stream's
//! hardware prefetcher stops at every page boundary (prefetchers do not cross pages) and the TLB
//! misses every 512 f64 values; 2 MiB pages remove both. Linux backs a mapping with huge pages
//! only when asked (`madvise(MADV_HUGEPAGE)`) where `transparent_hugepage/enabled` is "madvise",
//! the common default; numpy asks for every large array, which is how the lbmpy competitor gets
//! them. Elsewhere this is a plain zeroed `Vec`.

use crate::real::Real;

/// Bytes of a transparent huge page on x86-64 and aarch64 Linux.
const HUGE_PAGE: usize = 2 << 20;

/// A buffer of `len` zeros whose whole 2 MiB-aligned stretches are advised onto huge pages
/// before anything touches them (the zeros come from `calloc`, so pages are only faulted in by
/// the first write).
pub fn zeroed<T: Real>(len: usize) -> Vec<T> {
    let buffer = vec![T::ZERO; len];
    advise_huge_pages(&buffer);
    buffer
}

/// [`zeroed`] for 16-bit storage ([`super::half_storage`]).
pub fn zeroed_u16(len: usize) -> Vec<u16> {
    let buffer = vec![0u16; len];
    advise_huge_pages(&buffer);
    buffer
}

/// A copy of `values` in a buffer from [`zeroed`].
pub fn copied<T: Real>(values: &[T]) -> Vec<T> {
    let mut buffer = zeroed(values.len());
    buffer.copy_from_slice(values);
    buffer
}

#[cfg(target_os = "linux")]
fn advise_huge_pages<T>(buffer: &[T]) {
    let start = buffer.as_ptr() as usize;
    let end = start + std::mem::size_of_val(buffer);
    let (lo, hi) = (start.next_multiple_of(HUGE_PAGE), end / HUGE_PAGE * HUGE_PAGE);
    if hi > lo {
        // SAFETY: [lo, hi) lies inside `buffer`'s allocation. MADV_HUGEPAGE changes how the
        // kernel backs those pages, never their contents; if it fails (huge pages disabled) the
        // pages stay as they were, so the result is ignored.
        unsafe {
            libc::madvise(lo as *mut libc::c_void, hi - lo, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages<T>(_buffer: &[T]) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_hold_zeros_and_copies() {
        let z: Vec<f64> = zeroed(3 * HUGE_PAGE / 8 + 5);
        assert!(z.iter().all(|&v| v == 0.0));
        let values: Vec<f32> = (0..HUGE_PAGE).map(|k| k as f32).collect();
        assert_eq!(copied(&values), values);
    }
}
