//! A counting allocator for the fuzz targets of the readers of hostile files: each run's peak of
//! live heap bytes must stay within 64 times the input's size plus a constant, so that a small
//! file that claims a large size (a count, a length, an unpacked size) is caught even where the
//! allocation would have succeeded. The only `unsafe` here is `GlobalAlloc`'s own contract,
//! passed through to the system allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The allowance past 64 bytes per input byte: fixed tables, a reader's buffers, the
/// fuzzer's own bookkeeping. Compressed chunks may unpack to 1024 times their size
/// (`MAX_RATIO`): at libFuzzer's default `-max_len` (4096 bytes) that is 4 MiB, inside it.
const CONSTANT: usize = 16 << 20;

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed to `System` unchanged; only counters are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            let old = layout.size();
            if new_size >= old {
                let live = LIVE.fetch_add(new_size - old, Ordering::Relaxed) + new_size - old;
                PEAK.fetch_max(live, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(old - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

/// Runs `f` on an input of `len` bytes and panics (a finding) when the heap it used at its
/// peak passes 64 × `len` + [`CONSTANT`].
pub fn bounded(len: usize, f: impl FnOnce()) {
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    f();
    let used = PEAK.load(Ordering::Relaxed).saturating_sub(before);
    let most = len.saturating_mul(64).saturating_add(CONSTANT);
    assert!(
        used <= most,
        "{used} bytes of heap for {len} bytes of input (at most {most})"
    );
}
