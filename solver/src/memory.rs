//! Heap bytes held by the run's buffers, measured from their capacities (what
//! [`crate::simulation::Simulation::memory`] reports and the scene's estimate is checked against).

/// Bytes a vector holds (its capacity, not its length).
pub(crate) fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

/// Bytes a hash map holds: one (key, value) slot and one control byte per bucket; hashbrown
/// keeps at least 8/7 as many buckets as its capacity, rounded up to a power of two.
pub(crate) fn map_bytes<K, V, S>(m: &std::collections::HashMap<K, V, S>) -> usize {
    if m.capacity() == 0 {
        return 0;
    }
    let buckets = (m.capacity() * 8 / 7).next_power_of_two();
    buckets * (std::mem::size_of::<(K, V)>() + 1)
}
