//! Task-space via-points: "at phase z, the origin of link L is at x* (world) with variance σ²·I".
//! The joints are linear in the model's latent x — q_d(x) = Φ(z)ᵀ(o_d + B_d x), with o = ω̄ and
//! B = Ω for Pro-PriMos (x = α), o = 0 and B = I for the full ProMP (x = ω) — but the link's
//! position is not: it goes through the forward kinematics. So the observation is linearised at the
//! current mean μ_i, x_L(q(x)) ≈ x_L(q(μ_i)) + A_i (x − μ_i) with A_i = J_L(q(μ_i)) · ∂q/∂x (J from
//! the joint axes, [`Robot::position_jacobian_at`]), and the prior is conditioned with A_i (SPEC §5's
//! update, joint via-points stacked in as the linear rows they are). Each iteration relinearises at
//! the new mean and conditions the *prior* again — the iterated-linearisation (Gauss–Newton) step
//! on the MAP objective ‖x − μ₀‖²_Σ₀⁺ + Σ‖residual‖²/variance; a step that does not lower the
//! objective is halved — until every target's achieved distance is within [`TOLERANCE`], the
//! objective stops falling, or [`MAX_ITERATIONS`] pass. Joints
//! follow the model unclamped (limits are checked separately, [`super::limits`]).

use nalgebra::{DMatrix, DVector, Vector3};

use super::model::Robot;
use primos_math::basis::RbfBasis;
use primos_math::conditioning::{ViaPoint, observe};
use primos_math::{Gaussian, MathError};

/// Default variance of a task-space via-point: 1e-6 m² (σ = 1 mm per axis).
pub const DEFAULT_TASK_VARIANCE: f64 = 1e-6;
/// The iteration stops once the conditioned mean's link is this close to every target, metres.
pub const TOLERANCE: f64 = 1e-4;
/// Relinearisations at most.
pub const MAX_ITERATIONS: usize = 20;
/// Halvings of a step that overshoots, at most.
pub(super) const BACKTRACKS: usize = 12;
/// A variance of 0 (an exact via-point) weighs as this in the objective the steps must lower.
const MIN_VARIANCE: f64 = 1e-18;

/// One task-space via-point.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskVia {
    pub phase: f64,
    /// The link whose origin is placed.
    pub link: usize,
    /// World position, metres.
    pub target: Vector3<f64>,
    /// Isotropic variance σ², m².
    pub variance: f64,
}

impl TaskVia {
    /// A target counts as reached when the conditioned mean's link is within 2σ of it (the
    /// conditioning trades the target against the prior at the via's own precision), or within
    /// [`TOLERANCE`] for a very precise via.
    pub fn tolerance(&self) -> f64 {
        (2.0 * self.variance.sqrt()).max(TOLERANCE)
    }
}

/// Why task-space conditioning could not run.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    #[error("no DoF drives a joint that moves {link}: map a DoF to one of its joints")]
    NotDriven { link: String },
    #[error("the task-space via-point at phase {0} is outside 0…1")]
    BadPhase(f64),
    #[error("the task-space via-point's variance must be a finite number ≥ 0 (got {0})")]
    BadVariance(f64),
    #[error("unknown link {index}")]
    UnknownLink { index: usize },
    #[error(transparent)]
    Math(#[from] MathError),
}

/// ‖x − μ₀‖² in the prior's metric, (x − μ₀)ᵀ(Σ₀ + δI)⁻¹(x − μ₀) with δ = 1e-12 of Σ₀'s largest
/// diagonal entry: every iterate lies in μ₀ + range(Σ₀), where this is the pseudo-inverse's
/// metric to round-off, at the cost of a Cholesky factorisation (not an eigen-decomposition).
pub(super) struct PriorMetric {
    mean: DVector<f64>,
    factor: nalgebra::Cholesky<f64, nalgebra::Dyn>,
}

impl PriorMetric {
    pub(super) fn new(prior: &Gaussian) -> Result<Self, MathError> {
        let top = prior.cov.diagonal().max().max(f64::MIN_POSITIVE);
        let regular = &prior.cov + DMatrix::identity(prior.dim(), prior.dim()) * (1e-12 * top);
        let factor = regular.cholesky().ok_or(MathError::Singular {
            what: "the prior covariance of a task-space via-point",
        })?;
        Ok(Self {
            mean: prior.mean.clone(),
            factor,
        })
    }

    pub(super) fn squared(&self, x: &DVector<f64>) -> f64 {
        let c = x - &self.mean;
        let mut w = c.clone();
        self.factor.l_dirty().solve_lower_triangular_mut(&mut w);
        w.norm_squared()
    }
}

/// The model a task-space via-point conditions: ω = offset + B x over `dofs` DoFs on `basis`.
pub struct LatentModel<'a> {
    pub basis: &'a RbfBasis,
    pub dofs: usize,
    pub offset: &'a DVector<f64>,
    pub map: &'a DMatrix<f64>,
}

/// The conditioned distribution and how close its mean comes to each target.
#[derive(Debug, Clone)]
pub struct TaskConditioning {
    pub distribution: Gaussian,
    /// Per task via-point, ‖x_L(q(μ)) − x*‖ of the conditioned mean, metres.
    pub distances: Vec<f64>,
    /// Per task via-point, x_L(q(μ)): where the conditioned mean puts the link, world.
    pub positions: Vec<Vector3<f64>>,
    /// Per task via-point, whether the distance is within [`TaskVia::tolerance`].
    pub reached: Vec<bool>,
    pub iterations: usize,
}

impl TaskConditioning {
    /// Whether every target is reached.
    pub fn all_reached(&self) -> bool {
        self.reached.iter().all(|&r| r)
    }
}

impl LatentModel<'_> {
    /// The joint values (one per robot joint, mimics applied, unclamped) at phase z for latent x.
    pub(super) fn joints(
        &self,
        robot: &Robot,
        mapping: &[Option<usize>],
        phi: &[f64],
        x: &DVector<f64>,
    ) -> Vec<f64> {
        let w = self.offset + self.map * x;
        let n = phi.len();
        let mut q = vec![0.0; robot.joints.len()];
        for (d, j) in mapping.iter().enumerate().take(self.dofs) {
            if let Some(j) = j.filter(|&j| j < q.len()) {
                q[j] = (0..n).map(|i| phi[i] * w[d * n + i]).sum();
            }
        }
        robot.apply_mimics(&mut q);
        q
    }

    /// ∂q_d/∂x = Φ(z)ᵀ B_d for each DoF d (a row each, d × k).
    pub(super) fn joint_rows(&self, phi: &[f64]) -> DMatrix<f64> {
        let n = phi.len();
        DMatrix::from_fn(self.dofs, self.map.ncols(), |d, c| {
            (0..n).map(|i| phi[i] * self.map[(d * n + i, c)]).sum()
        })
    }
}

/// ∂x_L/∂x = Σ_d J[:, j_d] ∂q_d/∂x: the link Jacobian through the DoF → joint mapping (3 × k).
pub(super) fn chain(
    jac: &nalgebra::Matrix3xX<f64>,
    dq: &DMatrix<f64>,
    mapping: &[Option<usize>],
) -> DMatrix<f64> {
    let mut a = DMatrix::zeros(3, dq.ncols());
    for (d, j) in mapping.iter().enumerate().take(dq.nrows()) {
        if let Some(j) = j.filter(|&j| j < jac.ncols()) {
            a += jac.column(j) * dq.row(d);
        }
    }
    a
}

/// The link's position and its linearisation A (3 × k) at one latent, per task via-point.
type Linearisation = Vec<(Vector3<f64>, DMatrix<f64>)>;

/// One task-space conditioning: the prior, the joint via-points' rows (linear, the same every
/// iteration) and the task via-points with their basis rows; what an iteration needs — the
/// linearisation, the MAP objective, the stacked observation — as methods.
struct TaskProblem<'a> {
    model: &'a LatentModel<'a>,
    prior: &'a Gaussian,
    task_vias: &'a [TaskVia],
    robot: &'a Robot,
    mapping: &'a [Option<usize>],
    /// The joint via-points' rows: A x + offset observes y with `joint_noise`.
    joint_a: DMatrix<f64>,
    joint_offset: DVector<f64>,
    joint_y: DVector<f64>,
    joint_noise: DMatrix<f64>,
    /// Φ(z) and ∂q/∂x of each task via-point.
    phis: Vec<Vec<f64>>,
    rows: Vec<DMatrix<f64>>,
    metric: PriorMetric,
}

impl<'a> TaskProblem<'a> {
    fn new(
        model: &'a LatentModel<'a>,
        prior: &'a Gaussian,
        joint_vias: &[ViaPoint],
        task_vias: &'a [TaskVia],
        robot: &'a Robot,
        mapping: &'a [Option<usize>],
    ) -> Result<Self, TaskError> {
        for v in task_vias {
            if !(0.0..=1.0).contains(&v.phase) {
                return Err(TaskError::BadPhase(v.phase));
            }
            if !(v.variance.is_finite() && v.variance >= 0.0) {
                return Err(TaskError::BadVariance(v.variance));
            }
            if v.link >= robot.links.len() {
                return Err(TaskError::UnknownLink { index: v.link });
            }
        }
        let joint_obs = observe(model.basis, model.dofs, joint_vias)?;
        let phis: Vec<Vec<f64>> = task_vias
            .iter()
            .map(|v| model.basis.eval(v.phase))
            .collect();
        let rows = phis.iter().map(|p| model.joint_rows(p)).collect();
        Ok(Self {
            joint_a: &joint_obs.psi * model.map,
            joint_offset: &joint_obs.psi * model.offset,
            joint_y: joint_obs.y,
            joint_noise: joint_obs.noise,
            phis,
            rows,
            metric: PriorMetric::new(prior)?,
            model,
            prior,
            task_vias,
            robot,
            mapping,
        })
    }

    /// The link positions and their linearisations at `x`.
    fn linearise(
        &self,
        x: &DVector<f64>,
        poses: &mut Vec<nalgebra::Isometry3<f64>>,
    ) -> Linearisation {
        let mut lin = Vec::with_capacity(self.task_vias.len());
        for ((v, phi), dq) in self.task_vias.iter().zip(&self.phis).zip(&self.rows) {
            let q = self.model.joints(self.robot, self.mapping, phi, x);
            self.robot.forward_into(&q, poses);
            let (pos, jac) = self.robot.position_jacobian_at(poses, v.link);
            lin.push((pos, chain(&jac, dq, self.mapping)));
        }
        lin
    }

    /// Each target's distance from its link.
    fn distances(&self, lin: &Linearisation) -> Vec<f64> {
        lin.iter()
            .zip(self.task_vias)
            .map(|((p, _), v)| (p - v.target).norm())
            .collect()
    }

    /// The MAP objective: the prior's metric, the joint vias' and the targets' squared
    /// residuals over their variances.
    fn objective(&self, x: &DVector<f64>, lin: &Linearisation) -> f64 {
        let weight = |variance: f64| 1.0 / variance.max(MIN_VARIANCE);
        let joints = &self.joint_a * x + &self.joint_offset - &self.joint_y;
        let joint_cost: f64 = (0..joints.len())
            .map(|r| joints[r] * joints[r] * weight(self.joint_noise[(r, r)]))
            .sum();
        let task_cost: f64 = lin
            .iter()
            .zip(self.task_vias)
            .map(|((p, _), v)| (p - v.target).norm_squared() * weight(v.variance))
            .sum();
        self.metric.squared(x) + joint_cost + task_cost
    }

    /// The stacked observation linearised at `mean`: the joint rows, then x* = pos + A(x − μ)
    /// per task via-point — (A, offset, y, noise).
    fn stacked(
        &self,
        lin: &Linearisation,
        mean: &DVector<f64>,
    ) -> (DMatrix<f64>, DVector<f64>, DVector<f64>, DMatrix<f64>) {
        let (jr, tr, k) = (
            self.joint_a.nrows(),
            3 * self.task_vias.len(),
            self.prior.dim(),
        );
        let mut a = DMatrix::zeros(jr + tr, k);
        let mut offset = DVector::zeros(jr + tr);
        let mut y = DVector::zeros(jr + tr);
        let mut noise = DMatrix::zeros(jr + tr, jr + tr);
        a.rows_mut(0, jr).copy_from(&self.joint_a);
        offset.rows_mut(0, jr).copy_from(&self.joint_offset);
        y.rows_mut(0, jr).copy_from(&self.joint_y);
        noise
            .view_mut((0, 0), (jr, jr))
            .copy_from(&self.joint_noise);
        for (t, (v, (pos, at))) in self.task_vias.iter().zip(lin).enumerate() {
            let r = jr + 3 * t;
            a.rows_mut(r, 3).copy_from(at);
            let o = pos - at * mean;
            for i in 0..3 {
                offset[r + i] = o[i];
                y[r + i] = v.target[i];
                noise[(r + i, r + i)] = v.variance;
            }
        }
        (a, offset, y, noise)
    }
}

/// Where an iteration stands: the estimate, its linearisation, distances and objective.
struct Iterate {
    estimate: Gaussian,
    lin: Linearisation,
    distances: Vec<f64>,
    cost: f64,
}

/// What a line search found.
enum Step {
    /// A lower objective: iterate on.
    Better(Iterate),
    /// Lower by no more than round-off: kept, and the last step.
    Last(Iterate),
    /// No step along the way lowers it.
    None,
}

impl TaskProblem<'_> {
    /// The Gauss–Newton step `next` from `at`, halved until the objective falls.
    fn line_search(
        &self,
        at: &Iterate,
        next: &Gaussian,
        poses: &mut Vec<nalgebra::Isometry3<f64>>,
    ) -> Result<Step, TaskError> {
        let mut step = 1.0;
        for _ in 0..BACKTRACKS {
            let mean = &at.estimate.mean + (&next.mean - &at.estimate.mean) * step;
            let lin = self.linearise(&mean, poses);
            let cost = self.objective(&mean, &lin);
            if cost < at.cost {
                let relative = (at.cost - cost) / at.cost.max(f64::MIN_POSITIVE);
                let better = Iterate {
                    distances: self.distances(&lin),
                    estimate: Gaussian::new(mean, next.cov.clone())?,
                    lin,
                    cost,
                };
                return Ok(match relative > 1e-12 {
                    true => Step::Better(better),
                    false => Step::Last(better),
                });
            }
            step *= 0.5;
        }
        Ok(Step::None)
    }
}

/// Conditions `prior` (over the latent x of `model`) on joint via-points and task-space ones.
pub fn condition_task(
    model: &LatentModel<'_>,
    prior: &Gaussian,
    joint_vias: &[ViaPoint],
    task_vias: &[TaskVia],
    robot: &Robot,
    mapping: &[Option<usize>],
) -> Result<TaskConditioning, TaskError> {
    let problem = TaskProblem::new(model, prior, joint_vias, task_vias, robot, mapping)?;
    let mut poses = Vec::new();
    let estimate = prior.condition(
        &problem.joint_a,
        &problem.joint_offset,
        &problem.joint_y,
        &problem.joint_noise,
    )?;
    let lin = problem.linearise(&estimate.mean, &mut poses);
    for (v, (_, a)) in task_vias.iter().zip(&lin) {
        if a.iter().all(|&x| x == 0.0) {
            return Err(TaskError::NotDriven {
                link: robot.links[v.link].name.clone(),
            });
        }
    }
    let mut at = Iterate {
        distances: problem.distances(&lin),
        cost: problem.objective(&estimate.mean, &lin),
        estimate,
        lin,
    };
    let mut iterations = 0;
    if task_vias.is_empty() {
        return Ok(TaskConditioning {
            distribution: at.estimate,
            distances: at.distances,
            positions: Vec::new(),
            reached: Vec::new(),
            iterations,
        });
    }
    while iterations < MAX_ITERATIONS && at.distances.iter().any(|&d| d > TOLERANCE) {
        let (a, offset, y, noise) = problem.stacked(&at.lin, &at.estimate.mean);
        let next = prior.condition(&a, &offset, &y, &noise)?;
        iterations += 1;
        // next.mean is the Gauss–Newton step on the MAP objective; far from the linearisation
        // the full step can overshoot: the line search halves it until the objective falls
        match problem.line_search(&at, &next, &mut poses)? {
            Step::Better(better) => at = better,
            Step::Last(last) => {
                at = last;
                break;
            }
            Step::None => break,
        }
    }
    Ok(TaskConditioning {
        distribution: at.estimate,
        reached: at
            .distances
            .iter()
            .zip(task_vias)
            .map(|(&d, v)| d <= v.tolerance())
            .collect(),
        distances: at.distances,
        positions: at.lin.into_iter().map(|(p, _)| p).collect(),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mapping::map_dofs;
    use crate::panda::builtin_panda;
    use primos_math::synthetic::{POURING_DEMOS, pouring_dataset};
    use primos_math::{FitParams, ProPrimos};

    struct Setup {
        robot: Robot,
        model: ProPrimos,
        mapping: Vec<Option<usize>>,
        ee: usize,
    }

    fn setup(basis: usize, nc: usize) -> Setup {
        let (robot, _) = builtin_panda().unwrap();
        let ds = pouring_dataset(POURING_DEMOS).unwrap();
        let params = FitParams::new(basis, None, 1e-6).unwrap();
        let model = ProPrimos::fit(&ds, &params, nc).unwrap();
        let mapping = map_dofs(model.dofs(), &robot);
        let ee = robot.end_effector();
        Setup {
            robot,
            model,
            mapping,
            ee,
        }
    }

    impl Setup {
        fn latent(&self) -> LatentModel<'_> {
            LatentModel {
                basis: self.model.basis(),
                dofs: self.model.dofs().len(),
                offset: self.model.mean_weights(),
                map: self.model.components(),
            }
        }

        /// The link position of the mean of `g` at `phase`.
        fn position(&self, g: &Gaussian, phase: f64, link: usize) -> Vector3<f64> {
            let m = self.latent();
            let q = m.joints(
                &self.robot,
                &self.mapping,
                &self.model.basis().eval(phase),
                &g.mean,
            );
            self.robot.forward(&q)[link].translation.vector
        }

        fn via(&self, phase: f64, shift: Vector3<f64>) -> TaskVia {
            let prior = self.model.alpha_distribution();
            TaskVia {
                phase,
                link: self.ee,
                target: self.position(prior, phase, self.ee) + shift,
                variance: DEFAULT_TASK_VARIANCE,
            }
        }
    }

    #[test]
    fn a_reachable_target_is_met_within_a_millimetre_and_its_spread_shrinks() {
        let s = setup(20, 5);
        let prior = s.model.alpha_distribution();
        let via = s.via(0.6, Vector3::new(0.05, -0.03, 0.04));
        let out = condition_task(
            &s.latent(),
            prior,
            &[],
            std::slice::from_ref(&via),
            &s.robot,
            &s.mapping,
        )
        .unwrap();
        assert!(out.all_reached(), "{:?}", out.distances);
        let got = s.position(&out.distribution, 0.6, s.ee);
        assert!(
            (got - via.target).norm() < 1e-3,
            "{}",
            (got - via.target).norm()
        );
        assert!((out.distances[0] - (got - via.target).norm()).abs() < 1e-12);
        assert!((out.positions[0] - got).norm() < 1e-12);
        assert!(out.iterations >= 1 && out.iterations <= MAX_ITERATIONS);
        // the position's spread at the via, through the linearisation there, shrinks
        let spread = |g: &Gaussian| {
            let m = s.latent();
            let phi = s.model.basis().eval(0.6);
            let q = m.joints(&s.robot, &s.mapping, &phi, &g.mean);
            let (_, jac) = s.robot.position_jacobian(&q, s.ee);
            let a = chain(&jac, &m.joint_rows(&phi), &s.mapping);
            (&a * &g.cov * a.transpose()).trace()
        };
        assert!(spread(&out.distribution) < 0.01 * spread(prior));
    }

    #[test]
    fn two_targets_and_a_joint_via_together() {
        // seven observed values: more principal movements than that
        let s = setup(20, 12);
        let prior = s.model.alpha_distribution();
        // targets a movement of the model can meet: a sample's end effector at 0.3 and 0.8 and
        // its joint 4 at 0.5
        let mut rng = primos_math::rng::Rng::new(3);
        let sample = Gaussian::new(prior.sample(&mut rng, 1).remove(0), prior.cov.clone()).unwrap();
        let m = s.latent();
        let vias = [0.3, 0.8].map(|phase| TaskVia {
            phase,
            link: s.ee,
            target: s.position(&sample, phase, s.ee),
            variance: DEFAULT_TASK_VARIANCE,
        });
        let j4 = s.mapping[3].unwrap();
        let q4 = m.joints(
            &s.robot,
            &s.mapping,
            &s.model.basis().eval(0.5),
            &sample.mean,
        )[j4];
        let joint = ViaPoint::new(0.5, vec![(3, q4)], 1e-6).unwrap();
        let before: Vec<f64> = vias
            .iter()
            .map(|v| (s.position(prior, v.phase, s.ee) - v.target).norm())
            .collect();
        assert!(
            before.iter().all(|&d| d > 5e-3),
            "the targets are away from the mean: {before:?}"
        );
        let out = condition_task(
            &m,
            prior,
            std::slice::from_ref(&joint),
            &vias,
            &s.robot,
            &s.mapping,
        )
        .unwrap();
        assert!(out.all_reached(), "{:?} (from {before:?})", out.distances);
        for v in &vias {
            assert!((s.position(&out.distribution, v.phase, s.ee) - v.target).norm() < 1e-3);
        }
        let q = m.joints(
            &s.robot,
            &s.mapping,
            &s.model.basis().eval(0.5),
            &out.distribution.mean,
        );
        assert!((q[j4] - q4).abs() < 2e-3, "{} vs {q4}", q[j4]);
    }

    #[test]
    fn an_unreachable_target_ends_at_the_closest_point_found() {
        let s = setup(20, 5);
        let prior = s.model.alpha_distribution();
        let via = s.via(0.5, Vector3::new(5.0, 0.0, 0.0));
        let before = (s.position(prior, 0.5, s.ee) - via.target).norm();
        let out = condition_task(
            &s.latent(),
            prior,
            &[],
            std::slice::from_ref(&via),
            &s.robot,
            &s.mapping,
        )
        .unwrap();
        assert!(!out.all_reached());
        let d = out.distances[0];
        assert!(
            d.is_finite() && d < before && d > 1.0,
            "{d} (from {before})"
        );
        assert!(out.distribution.mean.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn a_link_no_dof_moves_is_an_error() {
        let s = setup(20, 5);
        let mut via = s.via(0.5, Vector3::zeros());
        via.link = s.robot.root;
        let e = condition_task(
            &s.latent(),
            s.model.alpha_distribution(),
            &[],
            &[via],
            &s.robot,
            &s.mapping,
        )
        .unwrap_err();
        assert!(e.to_string().contains("no DoF drives a joint"), "{e}");
    }

    /// With Ω of full rank the α-space and ω-space conditionings are the same Gaussian.
    #[test]
    fn alpha_space_and_weight_space_agree_on_a_full_rank_case() {
        // n = 2 basis functions × 7 DoFs = 14 < 16 demonstrations: Ω spans ω space
        let s = setup(2, 14);
        let prior = s.model.alpha_distribution();
        let omega_prior = s.model.to_promp(prior).unwrap();
        let via = s.via(0.6, Vector3::new(0.02, 0.01, -0.02));
        let a = condition_task(
            &s.latent(),
            prior,
            &[],
            std::slice::from_ref(&via),
            &s.robot,
            &s.mapping,
        )
        .unwrap();
        let zero = DVector::zeros(omega_prior.dim());
        let identity = DMatrix::identity(omega_prior.dim(), omega_prior.dim());
        let w_model = LatentModel {
            basis: s.model.basis(),
            dofs: s.model.dofs().len(),
            offset: &zero,
            map: &identity,
        };
        let w = condition_task(
            &w_model,
            &omega_prior,
            &[],
            std::slice::from_ref(&via),
            &s.robot,
            &s.mapping,
        )
        .unwrap();
        let from_alpha = s.model.weights(&a.distribution.mean).unwrap();
        let scale = w.distribution.mean.abs().max();
        assert!((from_alpha - &w.distribution.mean).abs().max() < 1e-6 * scale);
        assert!((a.distances[0] - w.distances[0]).abs() < 1e-6);
    }
}
