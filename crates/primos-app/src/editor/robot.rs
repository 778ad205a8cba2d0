//! The editor's robot side: the robot on show, which joint each DoF drives and in which unit
//! (SPEC §10, §11), and what follows from them — the arm's pose, the end-effector paths, a new
//! robot.

use std::sync::Arc;

use nalgebra::DMatrix;

use super::Editor;
use primos_math::MathError;
use primos_robot::Robot;
use primos_robot::mapping::{map_dofs, pose_from_frame};

impl Editor {
    pub fn robot(&self) -> &Arc<Robot> {
        &self.robot
    }

    /// For each DoF, the robot joint it drives.
    pub fn mapping(&self) -> &[Option<usize>] {
        &self.mapping
    }

    /// For each DoF, the unit of its values on its joint.
    pub fn units(&self) -> &[primos_robot::units::Unit] {
        &self.units
    }

    /// For each DoF, its affine map onto its joint (identity: radians).
    pub fn conversion(&self) -> &primos_robot::units::Conversion {
        &self.conversion
    }

    /// End-effector path of the current trajectory (world).
    pub fn ee_current(&self) -> &[[f32; 3]] {
        &self.ee_current
    }

    /// End-effector paths of the samples.
    pub fn ee_samples(&self) -> &[Vec<[f32; 3]>] {
        &self.samples.paths
    }

    /// Points DoF `dof` at a robot joint (`None`: unmapped); out-of-range indices are ignored.
    pub fn set_mapping(&mut self, dof: usize, joint: Option<usize>) -> Result<(), MathError> {
        if dof < self.mapping.len() && joint.is_none_or(|j| j < self.robot.joints.len()) {
            self.mapping[dof] = joint;
            self.mapping_changed()?;
        }
        Ok(())
    }

    /// Sets the unit of DoF `dof`'s values on its joint (out-of-range indices are ignored); a
    /// range on a joint without limits is refused and nothing changes.
    pub fn set_unit(
        &mut self,
        dof: usize,
        unit: primos_robot::units::Unit,
    ) -> Result<(), crate::error::AppError> {
        if dof >= self.units.len() {
            return Ok(());
        }
        let mut units = self.units.clone();
        units[dof] = unit;
        primos_robot::units::Conversion::new(&units, &self.dofs, &self.robot, &self.mapping)?;
        self.units = units;
        Ok(self.mapping_changed()?)
    }

    /// Sets every DoF's unit at once (the units a dataset's recorder fixes, or `--units`): a
    /// range on a joint without limits stays radians. Nothing changes for a list of another
    /// length.
    pub fn set_units(
        &mut self,
        units: &[primos_robot::units::Unit],
    ) -> Result<(), crate::error::AppError> {
        if units.len() != self.units.len() {
            return Ok(());
        }
        self.units = primos_robot::units::where_usable(units, &self.robot, &self.mapping);
        Ok(self.mapping_changed()?)
    }

    /// The conversion again from the units, for a new mapping or robot: a DoF in range units
    /// whose joint now has no limits goes back to radians.
    pub(super) fn refresh_conversion(&mut self) {
        use primos_robot::units::{Conversion, Unit};
        for d in 0..self.units.len() {
            let limited = self.mapping[d]
                .and_then(|j| self.robot.joints.get(j))
                .is_some_and(|j| j.limits.is_some());
            if self.units[d] == Unit::Range && !limited {
                self.units[d] = Unit::Rad;
            }
        }
        self.conversion = Conversion::new(&self.units, &self.dofs, &self.robot, &self.mapping)
            .unwrap_or_else(|_| Conversion::identity(self.dofs.len()));
        self.conversion
            .scale_root(&self.robot, &self.mapping, self.root_scale);
    }

    /// A skeleton's root translation scale (SPEC §12; 1: the data as given).
    pub fn root_scale(&self) -> f64 {
        self.root_scale
    }

    /// Sets the root scale (finite and above 0; anything else is ignored).
    pub fn set_root_scale(&mut self, scale: f64) -> Result<(), MathError> {
        if scale.is_finite() && scale > 0.0 && scale != self.root_scale {
            self.root_scale = scale;
            self.mapping_changed()?;
        }
        Ok(())
    }

    /// The robot's joint values, at root scale 1, over the frames the figure should stand on:
    /// the demonstrations' (at most 400 picked evenly), else the trajectory on show.
    fn ground_frames(&self) -> Vec<Vec<f64>> {
        const MOST: usize = 400;
        let matrices: Vec<&DMatrix<f64>> = match &self.dataset {
            Some(ds) => ds.demos().iter().map(|d| d.q()).collect(),
            None => vec![&self.current],
        };
        // only the rows picked are copied (mocap_143 holds ~40 000 frames)
        let total: usize = matrices.iter().map(|q| q.nrows()).sum();
        let rows: Vec<Vec<f64>> = matrices
            .iter()
            .flat_map(|q| q.row_iter())
            .step_by(total.div_ceil(MOST).max(1))
            .map(|r| r.iter().copied().collect())
            .collect();
        let mut unscaled = self.conversion.clone();
        unscaled.scale_root(&self.robot, &self.mapping, 1.0 / self.root_scale);
        primos_robot::ground::robot_frames(&self.robot, &self.mapping, &unscaled, &rows, MOST)
    }

    /// The root scale that puts the feet on the ground over the movement, for a skeleton.
    pub fn ground_scale(&self) -> Option<f64> {
        self.robot.ground_scale(&self.ground_frames())
    }

    /// For a figure off the ground with its root translation as given (scale 1), the scale that
    /// puts its feet on the ground, applied; the note that says so.
    pub fn fit_root_to_ground(&mut self) -> Option<String> {
        if self.root_scale != 1.0 || self.robot.root_translation_joints().is_empty() {
            return None;
        }
        let (scale, note) =
            primos_robot::ground::root_scale_note(&self.robot, &self.ground_frames())?;
        self.set_root_scale(scale).ok()?;
        Some(format!(
            "{note} (the Joint mapping panel's root scale; 1 keeps it as given)"
        ))
    }

    /// The robot's joint values for a frame of the data's values: through the units, then the
    /// mapping (clamped to the limits, mimics applied).
    pub(super) fn pose(&self, frame: &[f64]) -> Vec<f64> {
        pose_from_frame(
            &self.robot,
            &self.mapping,
            &self.conversion.frame_to_robot(frame),
        )
    }

    /// The automatic mapping again (SPEC §10).
    pub fn auto_mapping(&mut self) -> Result<(), MathError> {
        self.mapping = map_dofs(&self.dofs, &self.robot);
        self.mapping_changed()
    }

    /// What depends on the mapping: the paths, the limits, the task-space conditioning.
    pub(super) fn mapping_changed(&mut self) -> Result<(), MathError> {
        self.refresh_conversion();
        self.refresh_limits();
        self.estimate_context_origin();
        if self.task.vias.is_empty() {
            self.refresh_paths();
            Ok(())
        } else {
            self.update_distribution()
        }
    }

    /// Joint values of the robot at the playback phase.
    pub fn robot_pose(&self) -> Vec<f64> {
        self.replay_pose()
            .unwrap_or_else(|| self.pose(&self.frame_at(self.phase)))
    }

    /// Path of the robot's end effector along a trajectory (world positions, every other step).
    pub(super) fn end_effector_path(&self, trajectory: &DMatrix<f64>) -> Vec<[f32; 3]> {
        self.end_effector_positions(trajectory, 2)
            .into_iter()
            .map(|p| p.map(|c| c as f32))
            .collect()
    }

    /// World position of the end effector at every `stride`-th row of a trajectory.
    pub(super) fn end_effector_positions(
        &self,
        trajectory: &DMatrix<f64>,
        stride: usize,
    ) -> Vec<[f64; 3]> {
        let ee = self.robot.end_effector();
        let mut poses = Vec::new();
        let mut frame = vec![0.0; trajectory.ncols()];
        (0..trajectory.nrows())
            .step_by(stride.max(1))
            .map(|k| {
                frame
                    .iter_mut()
                    .zip(trajectory.row(k).iter())
                    .for_each(|(f, v)| *f = *v);
                let q = self.pose(&frame);
                self.robot.forward_into(&q, &mut poses);
                let p = poses[ee].translation.vector;
                [p.x, p.y, p.z]
            })
            .collect()
    }

    /// Replaces the robot (keeps the data and the task-space via-points of links it also has;
    /// the mapping is rebuilt).
    pub fn set_robot(&mut self, robot: Arc<Robot>) -> Result<(), MathError> {
        self.mapping = map_dofs(&self.dofs, &robot);
        let old = std::mem::replace(&mut self.robot, robot);
        self.carry_task_vias(&old);
        self.mapping_changed()
    }
}
