//! The process's allocator settings: the editor and the command line call it first thing.

/// Keeps the memory the program frees for what it allocates next (glibc's allocator; elsewhere
/// nothing to do): `true` where both settings took.
///
/// glibc maps every block above 128 KB fresh, hands it back to the system when freed and, at
/// the next such block, faults it in again, zeroed. The editor frees a few MB of vertices a
/// frame in such blocks (egui copies every mesh of a frame into its output): with 50 samples in
/// 6 plots that was about 70 % of the frame (criterion, 10.7 → 2.6 ms). The command line's
/// takes are such blocks too (a 650 × 62 take is 322 KB, its fit's matrices the same again):
/// `eval mocap_walk` 20.1 → 18.3 ms. With blocks up to 32 MB (glibc's most) taken from the
/// heap, and the heap not trimmed below 128 MB, freed memory is reused. Called before any other
/// thread exists (the editor benchmark calls it too).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn keep_freed_memory() -> bool {
    // SAFETY: mallopt only sets two of the allocator's thresholds (it takes its own lock); it
    // is called before the program's threads exist.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20) == 1
            && libc::mallopt(libc::M_TRIM_THRESHOLD, 128 << 20) == 1
    }
}

/// How much of its heap each thread of the pool makes ready when it starts: address space only
/// (no page of it is touched until used), just under [`keep_freed_memory`]'s 32 MB above which
/// a block is mapped on its own instead.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const THREAD_HEAP: usize = 31 << 20;

/// Starts the thread pool with each thread's heap grown once: `true` where that took.
///
/// glibc gives every thread an arena of its own and grows it a page at a time, a system call
/// (`mprotect`) each: reading 10 000 files the two threads made 15 300 of them, one per 4 KB
/// of rows kept. A block of [`THREAD_HEAP`] allocated and freed when a thread starts leaves its
/// heap that large (with [`keep_freed_memory`]'s trim threshold it is not given back), so the
/// arena grows in one call. Called after [`keep_freed_memory`], before anything uses the pool.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn start_pool_with_grown_heaps() -> bool {
    rayon::ThreadPoolBuilder::new()
        .start_handler(|_| {
            // SAFETY: a block of the C allocator's own, freed at once and never read (through
            // `black_box`, which the compiler cannot see through: it would drop the pair)
            unsafe {
                let block = std::hint::black_box(libc::malloc(THREAD_HEAP));
                if !block.is_null() {
                    libc::free(block);
                }
            }
        })
        .build_global()
        .is_ok()
}

/// [`start_pool_with_grown_heaps`] where the allocator is not glibc's: the pool starts as
/// rayon starts it, when first used.
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn start_pool_with_grown_heaps() -> bool {
    false
}

/// [`keep_freed_memory`] where the allocator is not glibc's: nothing to set.
#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub fn keep_freed_memory() -> bool {
    false
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_allocator_settings_take_where_glibc_is() {
        assert_eq!(
            super::keep_freed_memory(),
            cfg!(all(target_os = "linux", target_env = "gnu"))
        );
    }
}
