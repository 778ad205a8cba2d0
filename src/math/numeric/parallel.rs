//! One map over independent items and one join of two jobs: rayon natively, plain loops in
//! wasm (no threads there).

/// Maps `f` over `items`, in parallel where threads exist, keeping the order.
#[cfg(not(target_arch = "wasm32"))]
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    use rayon::prelude::*;
    // one item has nothing to share (two already halve a pair of large files' time)
    if items.len() < 2 {
        return items.iter().map(f).collect();
    }
    items.par_iter().map(f).collect()
}

/// Maps `f` over `items`, in parallel where threads exist, keeping the order.
#[cfg(target_arch = "wasm32")]
pub fn map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync + Send) -> Vec<R> {
    items.iter().map(f).collect()
}

/// Runs `a` and `b`, on two threads where threads exist (`a` on this one), and returns both.
#[cfg(not(target_arch = "wasm32"))]
pub fn join<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    rayon::join(a, b)
}

/// Runs `a` and `b`, on two threads where threads exist (`a` on this one), and returns both.
#[cfg(target_arch = "wasm32")]
pub fn join<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    (a(), b())
}

/// Runs `f` on one of the pool's threads where threads exist, this one waiting until it is
/// done, and returns what it returns.
///
/// A map or join called from outside the pool hands its jobs to the pool and puts the calling
/// thread to sleep until they are done: a sleep and a wake-up of that thread at every call.
/// Called from within the pool, the calling thread takes a share of the work itself and only
/// the other threads are woken. `eval` makes many such calls, so the command line runs its
/// commands through this.
#[cfg(not(target_arch = "wasm32"))]
pub fn on_a_worker<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| f())
}

/// Runs `f` (no threads in wasm).
#[cfg(target_arch = "wasm32")]
pub fn on_a_worker<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    f()
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    #[test]
    fn on_a_worker_runs_on_a_thread_of_the_pool_and_returns_its_result() {
        assert_eq!(rayon::current_thread_index(), None);
        let (index, sum) = super::on_a_worker(|| {
            let sums = super::map(&[1u64, 2, 3, 4], |&x| x * x);
            (rayon::current_thread_index(), sums.iter().sum::<u64>())
        });
        assert!(index.is_some(), "ran on the calling thread");
        assert_eq!(sum, 30);
    }
}
