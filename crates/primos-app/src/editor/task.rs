//! Task-space via-points in the editor: "the end effector here at this phase", conditioned
//! through the robot's kinematics ([`primos_robot::task`]) together with the joint via-points.
//! The 3D view's handle places them; the via list types exact coordinates.

use nalgebra::Vector3;

use super::Editor;
use primos_math::{Gaussian, MathError};
use primos_robot::task::{
    DEFAULT_TASK_VARIANCE, LatentModel, TaskConditioning, TaskError, TaskVia, condition_task,
};

/// Two task-space via-points this close in phase are one (a drag at the same playback phase
/// moves the via it made instead of adding another).
pub const SAME_PHASE: f64 = 1e-3;

/// Where the conditioned mean puts a task-space via's link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskOutcome {
    pub position: Vector3<f64>,
    /// ‖position − target‖, metres.
    pub distance: f64,
    pub reached: bool,
}

/// The task-space via-points and what conditioning on them gave.
#[derive(Debug, Clone, Default)]
pub(super) struct TaskState {
    pub vias: Vec<TaskVia>,
    /// One per via while they are applied, else empty.
    pub outcomes: Vec<TaskOutcome>,
    /// Why the task-space via-points are not applied now (e.g. no DoF drives the arm).
    pub note: Option<String>,
}

impl Editor {
    /// The prior conditioned on the joint via-points, then the task-space ones.
    pub(super) fn condition_all(&self) -> Result<(Gaussian, Vec<TaskOutcome>), TaskError> {
        let prior = &self.prior()?;
        if self.task.vias.is_empty() {
            let dist = if self.vias.is_empty() {
                prior.clone()
            } else {
                self.model.condition(prior, &self.vias)?
            };
            return Ok((dist, Vec::new()));
        }
        // the robot sees the joints' units (the latent α stays the data's)
        let (offset, map) = self.conversion.weights_to_robot(
            self.model.mean_weights(),
            self.model.components(),
            self.model.basis().len(),
        );
        let latent = LatentModel {
            basis: self.model.basis(),
            dofs: self.dofs.len(),
            offset: &offset,
            map: &map,
        };
        let joint_vias = self.conversion.vias_to_robot(&self.vias);
        let TaskConditioning {
            distribution,
            distances,
            positions,
            reached,
            ..
        } = condition_task(
            &latent,
            prior,
            &joint_vias,
            &self.task.vias,
            &self.robot,
            &self.mapping,
        )?;
        let outcomes = positions
            .into_iter()
            .zip(distances)
            .zip(reached)
            .map(|((position, distance), reached)| TaskOutcome {
                position,
                distance,
                reached,
            })
            .collect();
        Ok((distribution, outcomes))
    }

    /// The task-space via-points.
    pub fn task_vias(&self) -> &[TaskVia] {
        &self.task.vias
    }

    /// Per task-space via-point, where the conditioned mean puts its link (empty while they
    /// are not applied: see [`Self::task_note`]).
    pub fn task_outcomes(&self) -> &[TaskOutcome] {
        &self.task.outcomes
    }

    /// Why the task-space via-points are not applied, when they are not.
    pub fn task_note(&self) -> Option<&str> {
        self.task.note.as_deref()
    }

    /// Changes the task-space via-points and conditions again; on failure nothing changes.
    fn change_task(&mut self, change: impl FnOnce(&mut Vec<TaskVia>)) -> Result<(), TaskError> {
        let old = self.task.vias.clone();
        change(&mut self.task.vias);
        match self.condition_all() {
            Ok((dist, outcomes)) => {
                self.task.outcomes = outcomes;
                self.task.note = None;
                Ok(self.refresh_distribution(dist)?)
            }
            Err(e) => {
                self.task.vias = old;
                self.update_distribution()?;
                Err(e)
            }
        }
    }

    /// The end effector at `target` at `phase`: moves the task-space via-point at that phase
    /// (within [`SAME_PHASE`]) or adds one. What dragging the handle does, every frame.
    pub fn place_task_via(&mut self, phase: f64, target: Vector3<f64>) -> Result<(), TaskError> {
        if !(phase.is_finite() && target.iter().all(|x| x.is_finite())) {
            return Ok(());
        }
        let link = self.robot.end_effector();
        self.change_task(|vias| {
            match vias
                .iter_mut()
                .find(|v| v.link == link && (v.phase - phase).abs() <= SAME_PHASE)
            {
                Some(v) => v.target = target,
                None => vias.push(TaskVia {
                    phase: phase.clamp(0.0, 1.0),
                    link,
                    target,
                    variance: DEFAULT_TASK_VARIANCE,
                }),
            }
        })
    }

    /// Sets the target of task-space via-point `index` (typed coordinates).
    pub fn set_task_target(&mut self, index: usize, target: Vector3<f64>) -> Result<(), TaskError> {
        if index >= self.task.vias.len() || !target.iter().all(|x| x.is_finite()) {
            return Ok(());
        }
        self.change_task(|vias| vias[index].target = target)
    }

    /// Puts task-space via-point `index` on another link (its target stays).
    pub fn set_task_link(&mut self, index: usize, link: usize) -> Result<(), TaskError> {
        if index >= self.task.vias.len() || link >= self.robot.links.len() {
            return Ok(());
        }
        self.change_task(|vias| vias[index].link = link)
    }

    /// Removes task-space via-point `index`.
    pub fn remove_task_via(&mut self, index: usize) -> Result<(), TaskError> {
        if index >= self.task.vias.len() {
            return Ok(());
        }
        self.change_task(|vias| {
            vias.remove(index);
        })
    }

    /// The end effector's world position on the arm as drawn (the current trajectory at the
    /// playback phase): where the 3D view's handle sits. `None` while a demonstration replays.
    pub fn handle_position(&self) -> Option<Vector3<f64>> {
        if self.replaying().is_some() {
            return None;
        }
        let poses = self.robot.forward(&self.robot_pose());
        Some(poses[self.robot.end_effector()].translation.vector)
    }

    /// Keeps the task-space via-points of links the new robot also has (by name).
    pub(super) fn carry_task_vias(&mut self, old: &primos_robot::Robot) {
        let vias = std::mem::take(&mut self.task.vias);
        self.task.vias = vias
            .into_iter()
            .filter_map(|mut v| {
                let name = &old.links.get(v.link)?.name;
                v.link = self.robot.link(name)?;
                Some(v)
            })
            .collect();
    }

    /// The conditioned distribution and its outcomes, or — when the task-space via-points
    /// cannot be applied (no DoF drives the arm) — the joint via-points alone and why.
    pub(super) fn lenient_condition(&mut self) -> Result<Gaussian, MathError> {
        match self.condition_all() {
            Ok((dist, outcomes)) => {
                self.task.outcomes = outcomes;
                self.task.note = None;
                Ok(dist)
            }
            Err(TaskError::Math(e)) => Err(e),
            Err(other) => {
                self.task.outcomes.clear();
                self.task.note = Some(format!("task-space via-points not applied: {other}"));
                let prior = &self.prior()?;
                if self.vias.is_empty() {
                    Ok(prior.clone())
                } else {
                    self.model.condition(prior, &self.vias)
                }
            }
        }
    }
}
