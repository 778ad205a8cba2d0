//! What the editor exports, as values for `io` to write: the trajectories of SPEC §9 (the
//! (conditioned) mean, the current α, the samples) and the end effector's path along them, on a
//! grid of any steps and duration.

use nalgebra::DVector;

use super::Editor;
use primos_io::{EndEffectorPaths, NamedTrajectory, Trajectories};
use primos_math::MathError;
use primos_math::trajectory::TimeGrid;
use primos_robot::mapping::robot_info;
use primos_robot::sample::task_via_report;

/// The most numbers one export holds (about 200 MB of JSON): a browser tab has a few hundred MB,
/// so the editor stops well below the command line's [`primos_math::trajectory::MAX_VALUES`].
pub const MAX_EXPORT_VALUES: usize = 10_000_000;

impl Editor {
    /// The movements an export writes: the (conditioned) mean, the current α, the samples.
    fn named_alphas(&self) -> Vec<(String, DVector<f64>)> {
        let mean_name = if self.vias.is_empty() && self.task.vias.is_empty() {
            "mean"
        } else {
            "conditioned_mean"
        };
        let mut list = vec![
            (mean_name.to_string(), self.distribution.mean.clone()),
            ("current".to_string(), self.alpha()),
        ];
        for (i, a) in self.samples.alphas.iter().enumerate() {
            list.push((format!("sample_{i}"), a.clone()));
        }
        list
    }

    /// Refuses an export too large to build in memory.
    fn check_export_size(&self, steps: usize) -> Result<(), MathError> {
        let values = steps
            .saturating_mul(2 + self.samples.alphas.len())
            .saturating_mul(self.dofs().max(3));
        if values > MAX_EXPORT_VALUES {
            return Err(MathError::ExportTooLarge {
                values,
                max: MAX_EXPORT_VALUES,
            });
        }
        Ok(())
    }

    /// The named movements on a grid of `steps` over `duration` seconds.
    fn movements(
        &self,
        steps: usize,
        duration: f64,
    ) -> Result<(TimeGrid, Vec<NamedTrajectory>), MathError> {
        self.check_export_size(steps)?;
        let grid = TimeGrid::uniform(duration, steps)?;
        let synth = self.model.synthesizer(grid.phases());
        let trajectories = self
            .named_alphas()
            .into_iter()
            .map(|(name, alpha)| {
                let q = synth.trajectory(&self.model.weights(&alpha)?)?;
                let limits = Some(primos_math::limits::check(
                    &self.limits.bounds,
                    grid.t(),
                    &q,
                ));
                Ok(NamedTrajectory {
                    name,
                    alpha: Some(alpha),
                    q,
                    limits,
                    std: None,
                })
            })
            .collect::<Result<Vec<_>, MathError>>()?;
        let mut trajectories = trajectories;
        // the co-activated mean with its σ (SPEC §13), first
        if let Some((q, std)) = self.coactivated(grid.phases())? {
            let limits = Some(primos_math::limits::check(
                &self.limits.bounds,
                grid.t(),
                &q,
            ));
            trajectories.insert(
                0,
                NamedTrajectory {
                    name: "coactivation".into(),
                    alpha: None,
                    q,
                    limits,
                    std: Some(std),
                },
            );
        }
        Ok((grid, trajectories))
    }

    /// The trajectories file of SPEC §9: mean, current α, samples (with `steps` and `duration`).
    pub fn export_trajectories(
        &self,
        steps: usize,
        duration: f64,
    ) -> Result<Trajectories, MathError> {
        let (grid, trajectories) = self.movements(steps, duration)?;
        Ok(Trajectories {
            dofs: self.dofs.clone(),
            t: grid.t().to_vec(),
            trajectories,
            robot: Some(robot_info(&self.robot, &self.mapping)),
            via_ee: self
                .task
                .vias
                .iter()
                .zip(&self.task.outcomes)
                .map(|(v, o)| task_via_report(&self.robot, v, o.position, o.distance, o.reached))
                .collect(),
            sampling: None,
            prediction: None,
        })
    }

    /// The end effector's world position along the same movements as
    /// [`Self::export_trajectories`], one point per time step, through the joint mapping.
    pub fn export_end_effector(
        &self,
        steps: usize,
        duration: f64,
    ) -> Result<EndEffectorPaths, MathError> {
        let (grid, trajectories) = self.movements(steps, duration)?;
        let paths = trajectories
            .into_iter()
            .map(|t| {
                let xyz = self.end_effector_positions(&t.q, 1);
                (t.name, xyz)
            })
            .collect();
        Ok(EndEffectorPaths {
            robot: self.robot.name.clone(),
            link: self.robot.links[self.robot.end_effector()].name.clone(),
            t: grid.t().to_vec(),
            paths,
        })
    }
}
