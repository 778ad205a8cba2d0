//! Everything a user edits, as one value ([`EditState`]): the fit settings, which demonstrations
//! are used, the sliders, the joint and end-effector via-points, the samples (count, seed,
//! within limits), the duration and the joint mapping. Undo/redo restore it; it holds no
//! demonstrations, so a step costs a few hundred bytes.

use serde::{Deserialize, Serialize};

use super::{Editor, FitSettings};
use primos_math::MathError;
use primos_math::conditioning::ViaPoint;
use primos_robot::task::TaskVia;

/// A joint via-point: at phase z, DoF d (by index) at value v, with variance σ².
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointVia {
    pub phase: f64,
    pub values: Vec<(usize, f64)>,
    pub variance: f64,
}

/// An end-effector via-point: at phase z, the link (by name) at `target`, variance σ² (m²).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EndEffectorVia {
    pub phase: f64,
    pub link: String,
    pub target: [f64; 3],
    pub variance: f64,
}

/// The editable state of an editor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EditState {
    pub settings: FitSettings,
    /// Which demonstrations the fit uses (empty for a model alone).
    pub used: Vec<bool>,
    pub sliders: Vec<f64>,
    pub vias: Vec<JointVia>,
    pub task_vias: Vec<EndEffectorVia>,
    /// (count, seed) of the samples on show.
    pub samples: Option<(usize, u64)>,
    pub within_limits: bool,
    pub duration: f64,
    /// Per DoF, the joint it drives, by name.
    pub mapping: Vec<Option<String>>,
    /// Per DoF, the unit of its values on its joint (`rad`, `deg`, `range`; a session without
    /// them: radians).
    #[serde(default)]
    pub units: Vec<String>,
    /// A skeleton's root translation scale (SPEC §12; a session without it: 1).
    #[serde(default = "unit_scale")]
    pub root_scale: f64,
    /// The context the movement is conditioned on (the kept columns' values), or `None` when it
    /// is not (SPEC §13; a session without it: not conditioned).
    #[serde(default)]
    pub context: Option<Vec<f64>>,
    /// The context ridge ρ set over the model's leave-one-out choice.
    #[serde(default)]
    pub context_ridge: Option<f64>,
    /// The three kept context columns that are a world position (the 3D view's target).
    #[serde(default)]
    pub context_position: Option<[usize; 3]>,
    /// The robot base's position in the contexts' frame, when given (else estimated from the
    /// demonstrations; a session without it: estimated).
    #[serde(default)]
    pub context_origin: Option<[f64; 3]>,
}

fn unit_scale() -> f64 {
    1.0
}

impl Editor {
    /// The editable state now.
    pub fn edit_state(&self) -> EditState {
        EditState {
            settings: self.settings.clone(),
            used: self.used.clone(),
            sliders: self.sliders.clone(),
            vias: self
                .vias
                .iter()
                .map(|v| JointVia {
                    phase: v.phase,
                    values: v.values.clone(),
                    variance: v.variance,
                })
                .collect(),
            task_vias: self
                .task
                .vias
                .iter()
                .map(|v| EndEffectorVia {
                    phase: v.phase,
                    link: self.robot.links[v.link].name.clone(),
                    target: v.target.into(),
                    variance: v.variance,
                })
                .collect(),
            samples: self.samples.drawn,
            within_limits: self.samples.within_limits,
            duration: self.duration,
            mapping: self
                .mapping
                .iter()
                .map(|j| {
                    j.and_then(|j| self.robot.joints.get(j))
                        .map(|j| j.name.clone())
                })
                .collect(),
            units: self.units.iter().map(|u| u.name().to_string()).collect(),
            root_scale: self.root_scale,
            context: self.context_active().then(|| self.context.values.clone()),
            context_ridge: self.context.ridge,
            context_position: self.context.position,
            context_origin: self.context.origin,
        }
    }

    /// Makes `state` the editable state, redoing only what its differences need: a refit when
    /// the settings or the used demonstrations differ, conditioning when via-points or the
    /// mapping do, else new samples or just the sliders' trajectory. Names the robot does not
    /// have (links, joints) and indices the data do not have are left out. On a failed refit
    /// nothing changes.
    pub fn restore(&mut self, state: &EditState) -> Result<(), MathError> {
        let now = self.edit_state();
        if *state == now {
            return Ok(());
        }
        let refit = self.dataset.is_some()
            && (state.settings != now.settings || state.used != now.used)
            && state.used.len() == now.used.len();
        if refit {
            self.refit_with(state.settings.clone(), state.used.clone())?;
        }
        let condition = refit
            || state.mapping != now.mapping
            || state.units != now.units
            || state.root_scale != now.root_scale
            || state.vias != now.vias
            || state.task_vias != now.task_vias
            || state.context != now.context
            || state.context_ridge != now.context_ridge
            || state.context_position != now.context_position
            || state.context_origin != now.context_origin;
        if condition {
            self.restore_context(state);
            self.mapping = state
                .mapping
                .iter()
                .map(|name| name.as_deref().and_then(|n| self.robot.joint(n)))
                .chain(std::iter::repeat(None))
                .take(self.dofs.len())
                .collect();
            if state.root_scale.is_finite() && state.root_scale > 0.0 {
                self.root_scale = state.root_scale;
            }
            self.units = state
                .units
                .iter()
                .map(|u| primos_robot::units::Unit::parse(u).unwrap_or_default())
                .chain(std::iter::repeat(primos_robot::units::Unit::Rad))
                .take(self.dofs.len())
                .collect();
            self.vias = state
                .vias
                .iter()
                .filter(|v| v.values.iter().all(|(d, _)| *d < self.dofs.len()))
                .filter_map(|v| ViaPoint::new(v.phase, v.values.clone(), v.variance).ok())
                .collect();
            self.task.vias = state
                .task_vias
                .iter()
                .filter_map(|v| {
                    Some(TaskVia {
                        phase: v.phase,
                        link: self.robot.link(&v.link)?,
                        target: v.target.into(),
                        variance: v.variance,
                    })
                })
                .collect();
        }
        for (i, s) in self.sliders.iter_mut().enumerate() {
            *s = state
                .sliders
                .get(i)
                .copied()
                .filter(|v| v.is_finite())
                .unwrap_or(0.0);
        }
        let resample = state.samples != now.samples || state.within_limits != now.within_limits;
        self.samples.within_limits = state.within_limits;
        self.samples.drawn = state.samples;
        self.set_duration(state.duration);
        if condition {
            self.refresh_conversion();
            self.refresh_limits();
            if state.samples.is_none() {
                self.clear_samples();
            }
            return self.update_distribution();
        }
        if resample {
            match state.samples {
                Some((count, seed)) => self.draw_samples(count, seed)?,
                None => self.clear_samples(),
            }
        }
        self.update_trajectory()
    }
}

impl Editor {
    /// The context of `state`: on with its values when they fit the kept columns, else off; its
    /// ridge when it is one.
    fn restore_context(&mut self, state: &EditState) {
        let kept = self.model.context().map_or(0, |c| c.kept.len());
        match &state.context {
            Some(values) if values.len() == kept && values.iter().all(|v| v.is_finite()) => {
                self.context.values = values.clone();
                self.context.active = true;
            }
            _ => self.context.active = false,
        }
        self.context.ridge = state.context_ridge.filter(|r| r.is_finite() && *r > 0.0);
        self.refresh_influence();
        self.set_context_origin(state.context_origin);
        self.set_context_position(state.context_position);
    }
}
