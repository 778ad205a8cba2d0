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

/// The most DoFs a dataset has: a humanoid has a few hundred; a file that claims more (a
/// LeRobot feature of shape [10¹²]) is refused before its names are made.
pub const MAX_DOFS: usize = 100_000;

/// The most values a search over draws computes (draws × steps × DoFs, each draw a trajectory
/// checked against the limits): about five seconds here. A million draws of a 62-DoF person took
/// 35 s.
pub const MAX_DRAW_VALUES: usize = 1_000_000_000;

/// The most durations a prediction's grid tries (`--durations LO:HI:N`): each is a conditioning
/// on every frame seen.
pub const MAX_DURATIONS: usize = 10_000;
