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

/// How much of its heap each thread of the pool makes ready when it starts, in each of two
/// blocks: address space only (no page of it is touched until used), just under
/// [`keep_freed_memory`]'s 32 MB above which a block is mapped on its own instead. Two make
/// 62 MB, nearly all of the 64 MB a thread's heap can span (glibc's `HEAP_MAX_SIZE`, twice
/// the largest threshold) before the arena maps another.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const THREAD_HEAP: usize = 31 << 20;

/// Starts the thread pool with each thread's heap grown once: `true` where that took.
///
/// glibc gives every thread an arena of its own and grows it a page at a time, a system call
/// (`mprotect`) each: reading 10 000 files the two threads made 15 300 of them, one per 4 KB
/// of rows kept. A block of [`THREAD_HEAP`] allocated and freed when a thread starts leaves its
/// heap that large (with [`keep_freed_memory`]'s trim threshold it is not given back), so the
/// arena grows in one call, and that heap is asked to be backed by huge pages
/// ([`grow_this_threads_heap`]). Called after [`keep_freed_memory`], before anything uses the
/// pool.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub fn start_pool_with_grown_heaps() -> bool {
    rayon::ThreadPoolBuilder::new()
        .stack_size(POOL_STACK)
        .start_handler(|_| {
            grow_this_threads_heap();
        })
        .build_global()
        .is_ok()
}

/// Grows the calling thread's heap by [`THREAD_HEAP`] at once and asks for it to be backed by
/// transparent huge pages: the range so advised, if the kernel took the advice.
///
/// The threads' heaps are faulted in as they fill: a page fault and a 4 KB clear per page,
/// 21 800 faults reading 10 000 files. Where the kernel gives huge pages to the blocks that ask
/// (`/sys/kernel/mm/transparent_hugepage/enabled` `madvise` or `always`), a fault brings in
/// 2 MB: 21 800 → 8 000 faults there, 2 700 → 1 400 for `eval mocap_walk`, whose run fell by
/// about 14 %; with the heap's next blocks moved past its first huge page (below), 1 270 →
/// 240 and 868 → 240 for 3 takes (−14 % and −19 %); with two blocks, 7 900 → 800–1 300 for
/// 10 000 files (−4 %). Address space only still: no page is touched here.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn grow_this_threads_heap() -> Option<std::ops::Range<usize>> {
    // SAFETY: blocks of the C allocator's own, freed at once and never read (through
    // `black_box`, which the compiler cannot see through: it would drop the pairs)
    unsafe {
        let first = std::hint::black_box(libc::malloc(THREAD_HEAP));
        if first.is_null() {
            return None;
        }
        let second = std::hint::black_box(libc::malloc(THREAD_HEAP));
        // the second block right after the first in the same heap (its bookkeeping in between,
        // part of the blocks held): both advised as one range. 10 000 files filled one thread's
        // heap past the first block's 31 MB in 4 KB pages (6 600 faults)
        let start = first as usize;
        let next = start + THREAD_HEAP;
        let follows = !second.is_null()
            && (second as usize)
                .checked_sub(next)
                .is_some_and(|gap| gap <= PAD_SLACK);
        let end = if follows {
            second as usize + THREAD_HEAP
        } else {
            next
        };
        let advised = huge_pages_for(start..end);
        libc::free(second);
        libc::free(first);
        // The heap's first huge page also holds the arena's own header, whose page is in use
        // already, so the kernel fills that one with 4 KB pages whatever the advice: a small
        // set's blocks all fell there (eval on 3 takes: 620 faults of 4 KB). A block up to the
        // first advised page, kept and never touched (address space only), starts the heap's
        // next blocks at it.
        if let Some(range) = &advised {
            let before = range.start - start;
            if before > PAD_SLACK {
                std::hint::black_box(libc::malloc(before - PAD_SLACK));
            }
        }
        advised
    }
}

/// What the block before the first advised huge page leaves of the room up to it: the
/// allocator's bookkeeping of that block and of the next (16 bytes each on 64-bit glibc),
/// with room to spare.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const PAD_SLACK: usize = 64;

/// The size of a transparent huge page (x86-64's and aarch64's with 4 KB pages; where it is
/// larger the advice covers no whole page and is not given).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const HUGE_PAGE: usize = 2 << 20;

/// Asks the kernel to back the whole huge pages within `block` with transparent huge pages
/// (one fault and one 2 MB clear instead of 512 of each): the range advised, if it took.
///
/// # Safety
/// `block` is a block of memory the caller owns.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
unsafe fn huge_pages_for(block: std::ops::Range<usize>) -> Option<std::ops::Range<usize>> {
    let first = block.start.next_multiple_of(HUGE_PAGE);
    let end = block.end / HUGE_PAGE * HUGE_PAGE;
    if end <= first {
        return None;
    }
    // SAFETY: advice only (it changes no byte), on whole pages of the caller's block
    let took =
        unsafe { libc::madvise(first as *mut libc::c_void, end - first, libc::MADV_HUGEPAGE) };
    (took == 0).then_some(first..end)
}

/// [`start_pool_with_grown_heaps`] where the allocator is not glibc's: the pool with its
/// threads' stacks as large, the heaps as the allocator grows them (`false`: not grown).
#[cfg(all(
    not(all(target_os = "linux", target_env = "gnu")),
    not(target_arch = "wasm32")
))]
pub fn start_pool_with_grown_heaps() -> bool {
    let _ = rayon::ThreadPoolBuilder::new()
        .stack_size(POOL_STACK)
        .build_global();
    false
}

/// [`start_pool_with_grown_heaps`] in a browser: no threads, no pool.
#[cfg(target_arch = "wasm32")]
pub fn start_pool_with_grown_heaps() -> bool {
    false
}

/// The stack of each of the pool's threads: the main thread's usual 8 MB (address space only),
/// since the command line runs its commands on them, not rayon's default 2 MB.
#[cfg(not(target_arch = "wasm32"))]
const POOL_STACK: usize = 8 << 20;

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

    /// The heap a thread grows is marked for huge pages (`hg` among its mapping's flags in
    /// `/proc/self/smaps`), wherever the kernel took the advice.
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[test]
    fn a_grown_heap_is_marked_for_huge_pages() {
        // as the command line and the editor set it first: the block is taken from the heap
        // (else it is mapped on its own, and unmapped when freed)
        assert!(super::keep_freed_memory());
        let Some(advised) = std::thread::spawn(super::grow_this_threads_heap)
            .join()
            .unwrap()
        else {
            eprintln!("skipped: this kernel gives no transparent huge pages (madvise refused)");
            return;
        };
        // all of a block at least but the huge pages it starts and ends within (both blocks in
        // a new arena: tested in a fresh process below; a finished test's arena may hold less room)
        assert!(
            advised.end - advised.start
                >= super::THREAD_HEAP / super::HUGE_PAGE * super::HUGE_PAGE - super::HUGE_PAGE,
            "{advised:x?}"
        );
        let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap();
        // each mapping: its "start-end ..." line, then its fields, VmFlags last
        let mut covered = 0;
        let mut current: Option<(usize, usize)> = None;
        for line in smaps.lines() {
            let first = line.split_whitespace().next().unwrap_or("");
            if let Some((a, b)) = first.split_once('-')
                && let (Ok(a), Ok(b)) = (usize::from_str_radix(a, 16), usize::from_str_radix(b, 16))
            {
                current = Some((a, b));
            } else if let Some(flags) = line.strip_prefix("VmFlags:")
                && let Some((a, b)) = current
            {
                let (lo, hi) = (a.max(advised.start), b.min(advised.end));
                if lo < hi {
                    assert!(
                        flags.split_whitespace().any(|f| f == "hg"),
                        "{a:x}-{b:x} within the advised heap has flags {flags}"
                    );
                    covered += hi - lo;
                }
            }
        }
        assert_eq!(
            covered,
            advised.end - advised.start,
            "the advised range is mapped whole"
        );
    }

    /// A new thread's heap is advised over both blocks, and its blocks after it is grown start
    /// at the first advised huge page, not in the heap's first one (which the arena's header
    /// shares and the kernel fills in 4 KB pages). Run in a fresh process (this test binary
    /// again, this test alone), so that the thread's arena is a new one, as the pool's
    /// threads' are, not one a finished test left.
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[test]
    fn a_grown_heaps_blocks_start_at_its_first_huge_page() {
        const NAME: &str = "allocator::tests::a_grown_heaps_blocks_start_at_its_first_huge_page";
        const CHILD: &str = "PRIMOS_TEST_FRESH_PROCESS";
        if std::env::var_os(CHILD).is_none() {
            let out = std::process::Command::new(std::env::current_exe().unwrap())
                .args(["--exact", NAME, "--test-threads=1", "--nocapture"])
                .env(CHILD, "1")
                .output()
                .unwrap();
            let said = String::from_utf8_lossy(&out.stdout);
            assert!(
                out.status.success(),
                "{said}{}",
                String::from_utf8_lossy(&out.stderr)
            );
            assert!(
                said.contains("1 passed"),
                "the fresh process ran it: {said}"
            );
            return;
        }
        assert!(super::keep_freed_memory());
        let grown = std::thread::spawn(|| {
            let advised = super::grow_this_threads_heap()?;
            // SAFETY: a block of the allocator's own, freed at once, never read
            let next = unsafe {
                let block = std::hint::black_box(libc::malloc(1000));
                libc::free(block);
                block as usize
            };
            Some((advised, next))
        })
        .join()
        .unwrap();
        let Some((advised, next)) = grown else {
            eprintln!("skipped: this kernel gives no transparent huge pages (madvise refused)");
            return;
        };
        assert!(
            next + 4096 > advised.start && next < advised.start + 4096,
            "the next block at {next:x}, the first huge page at {:x}",
            advised.start
        );
        // both blocks advised as one range, but the huge pages it starts and ends within
        assert!(
            advised.end - advised.start
                >= 2 * super::THREAD_HEAP / super::HUGE_PAGE * super::HUGE_PAGE - super::HUGE_PAGE,
            "{advised:x?}"
        );
    }
}
