//! Figures side by side (SPEC §12, the paper's Fig. 1): a principal movement's Ψ(ω̄ + Ω_c) and
//! Ψ(ω̄ − Ω_c) drawn as two ghosts beside the mean, as the renderer takes them — the link poses
//! of every figure one after another, the mean first.

use nalgebra::{Isometry3, Translation3, Vector3};

use super::model::Robot;

/// How far apart figures stand: the mean figure's larger horizontal extent and a fifth more,
/// at least 0.4 m.
pub fn spacing(robot: &Robot, poses: &[Isometry3<f64>]) -> f64 {
    let (lo, hi) = bounds(robot, poses);
    let extent = (hi.x - lo.x).max(hi.y - lo.y);
    (extent * 1.2).max(0.4)
}

fn bounds(robot: &Robot, poses: &[Isometry3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for (l, p) in robot.links.iter().zip(poses) {
        if !l.frame_only {
            lo = lo.inf(&p.translation.vector);
            hi = hi.sup(&p.translation.vector);
        }
    }
    if lo.x.is_finite() {
        (lo, hi)
    } else {
        (Vector3::zeros(), Vector3::zeros())
    }
}

/// The mean at `mean` and, `spacing` metres to either side along y, the ghosts at `plus`
/// (left, +y) and `minus` (right): the three figures' link poses one after another.
pub fn beside(
    robot: &Robot,
    mean: &[f64],
    ghosts: [&[f64]; 2],
    spacing: f64,
) -> Vec<Isometry3<f64>> {
    let mut out = robot.forward(mean);
    for (g, side) in ghosts.iter().zip([1.0, -1.0]) {
        let shift = Translation3::new(0.0, side * spacing, 0.0);
        out.extend(robot.forward(g).into_iter().map(|p| shift * p));
    }
    out
}
