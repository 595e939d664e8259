//! Large tables on 2 MB pages. A QBAF of 10^6 arguments has tables of 4-32 MB that are read at
//! random (the id index, the topology's counts and positions): on 4 KB pages nearly every such
//! read misses the TLB, and a page walk inside a virtual machine costs as much as the read.
//! Linux backs a range with huge pages when asked before it is first touched (transparent huge
//! pages in `madvise` mode, the usual default); elsewhere this is a no-op.

/// `vec![0; n]` on huge pages where it spans some: fresh zeroed memory, untouched until written.
pub(crate) fn zeroed(n: usize) -> Vec<u32> {
    let v = vec![0; n];
    advise(&v);
    v
}

/// A copy of `src`, on huge pages where it spans some.
pub(crate) fn copied(src: &[u32]) -> Vec<u32> {
    let mut v = zeroed(src.len());
    v.copy_from_slice(src);
    v
}

/// Asks for huge pages for the whole 2 MB pages inside `v`'s allocation (its capacity).
pub(crate) fn advise<T>(v: &Vec<T>) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let start = v.as_ptr() as usize;
        let end = start + v.capacity() * std::mem::size_of::<T>();
        let (first, last) = (start.next_multiple_of(HUGE), end / HUGE * HUGE);
        if last > first {
            // SAFETY: advice about whole pages inside this vector's own allocation; it changes
            // no byte of it (and a refusal only leaves the pages small).
            unsafe {
                libc::madvise(
                    first as *mut libc::c_void,
                    last - first,
                    libc::MADV_HUGEPAGE,
                );
            }
        }
    }
}
