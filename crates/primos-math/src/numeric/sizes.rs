//! The size limits every request is checked against before anything is allocated: constants
//! only, below the errors that name them and the code that checks them.

/// The most basis functions a fit takes: n² entries per demonstration's Gram matrix (8 MB at
/// n = 1000) — far past any movement's detail (the paper uses up to 20), and short of a request
/// that would exhaust memory.
pub const MAX_BASIS: usize = 1000;

/// The most values (trajectories × steps × DoFs, or takes × frames × DoFs) one request makes:
/// 50 million, 400 MB of numbers (about 1 GB as JSON). More is a typo's zeros, refused in words
/// before anything is allocated instead of aborting the process when memory runs out.
pub const MAX_VALUES: usize = 50_000_000;
