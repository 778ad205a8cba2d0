//! The editor's model, apart from any widget: the demonstrations, the fit, the α of the sliders,
//! the trajectories they give, playback and the robot pose. The UI only calls these methods, so
//! everything here is testable headless.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::io::{NamedTrajectory, Trajectories, trajectories_to_json};
use crate::math::conditioning::ViaPoint;
use crate::math::rng::Rng;
use crate::math::synthetic::{POURING_DEMOS, pouring_dataset};
use crate::math::trajectory::{Synthesizer, TimeGrid};
use crate::math::{Dataset, FitParams, Gaussian, MathError, ProMp, ProPrimos};
use crate::robot::Robot;
use crate::robot::mapping::{map_dofs, pose_from_frame};

/// Fit settings (persisted between runs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FitSettings {
    pub basis: usize,
    /// `None`: the default rule h(n).
    pub width: Option<f64>,
    pub ridge: f64,
    pub components: usize,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            basis: 20,
            width: None,
            ridge: 1e-6,
            components: 5,
        }
    }
}

/// Two T×d trajectories: (mean, σ) of a band, or (ω̄ + Ω_c, ω̄ − Ω_c) of a principal movement.
pub type Band = (DMatrix<f64>, DMatrix<f64>);

/// The most numbers one export writes (about 200 MB of JSON).
pub const MAX_EXPORT_VALUES: usize = 10_000_000;

/// Steps of the editor's time grid.
pub const STEPS: usize = 200;

/// Everything the editor shows, derived from the data, the settings, the sliders and the vias.
pub struct Editor {
    /// The demonstrations; `None` when a saved model was loaded on its own.
    pub dataset: Option<Dataset>,
    /// Where the data or the model came from.
    pub dataset_name: String,
    dofs: Vec<String>,
    pub visible: Vec<bool>,
    pub settings: FitSettings,
    pub model: ProPrimos,
    /// Explained variance of each component (fraction of the total).
    pub explained: Vec<f64>,
    /// Slider values: α = μ + L·s with LLᵀ = Σ of the active distribution (standardized).
    pub sliders: Vec<f64>,
    pub vias: Vec<ViaPoint>,
    /// N(μ_α, Σ_α), conditioned on the via-points when there are any.
    pub distribution: Gaussian,
    factor: DMatrix<f64>,
    pub duration: f64,
    synth: Synthesizer,
    grid: TimeGrid,
    /// Current trajectory (T×d) for the sliders' α.
    pub current: DMatrix<f64>,
    /// Mean and standard deviation of the active Pro-PriMos distribution.
    pub band: Band,
    /// The full ProMP's ±σ, for comparison (needs the demonstrations).
    pub promp_band: Option<Band>,
    /// α of the drawn samples and their trajectories.
    pub sample_alphas: Vec<DVector<f64>>,
    /// (count, seed) of the samples on show: they are drawn again from each new distribution
    /// (a via-point moved, a refit), so they always belong to the band they are drawn with.
    samples_drawn: Option<(usize, u64)>,
    pub samples: Vec<DMatrix<f64>>,
    /// Playback phase in [0, 1].
    pub phase: f64,
    pub robot: Robot,
    /// For each DoF, the robot joint it drives (`None`: unmapped).
    pub mapping: Vec<Option<usize>>,
    /// End-effector path of the current trajectory (world, every other grid step).
    pub ee_current: Vec<[f32; 3]>,
    /// End-effector paths of the samples.
    pub ee_samples: Vec<Vec<[f32; 3]>>,
    /// ω̄ ± Ω_c on the grid for the component c last asked for.
    principal: Option<(usize, Band)>,
}

impl Editor {
    /// The editor on the built-in pouring set and a robot.
    pub fn builtin(robot: Robot, settings: FitSettings) -> Result<Self, MathError> {
        let dataset = pouring_dataset(POURING_DEMOS)?;
        Self::new(dataset, "built-in pouring set".into(), robot, settings)
    }

    /// Fits a dataset.
    pub fn new(
        dataset: Dataset,
        dataset_name: String,
        robot: Robot,
        settings: FitSettings,
    ) -> Result<Self, MathError> {
        let (model, explained, promp_factor, promp_mean) = fit(&dataset, &settings)?;
        let visible = vec![true; dataset.len()];
        let duration = dataset.mean_duration();
        let mut editor = Self::assemble(model, explained, Some(dataset), dataset_name, robot)?;
        editor.settings = settings;
        editor.visible = visible;
        editor.duration = duration;
        editor.promp_band = Some(editor.synth.band(&promp_mean, &promp_factor, 0.0)?);
        Ok(editor)
    }

    /// The editor on a saved model alone (SPEC model file): no demonstrations, so no refit and
    /// no ProMP band; everything else works.
    pub fn from_model(model: ProPrimos, name: String, robot: Robot) -> Result<Self, MathError> {
        let total = model.total_variance();
        let explained = model
            .eigenvalues()
            .iter()
            .take(model.component_count())
            .map(|l| if total > 0.0 { l / total } else { 0.0 })
            .collect();
        let p = model.params();
        let settings = FitSettings {
            basis: p.basis(),
            width: Some(p.width()),
            ridge: p.ridge(),
            components: model.component_count(),
        };
        let mut editor = Self::assemble(model, explained, None, name, robot)?;
        editor.settings = settings;
        Ok(editor)
    }

    fn assemble(
        model: ProPrimos,
        explained: Vec<f64>,
        dataset: Option<Dataset>,
        dataset_name: String,
        robot: Robot,
    ) -> Result<Self, MathError> {
        let duration = model.duration();
        let grid = TimeGrid::uniform(duration, STEPS)?;
        let synth = model.synthesizer(grid.phases());
        let dofs = model.dofs().to_vec();
        let mapping = map_dofs(&dofs, &robot);
        let nc = model.component_count();
        let mut editor = Self {
            visible: Vec::new(),
            dataset,
            dataset_name,
            dofs,
            settings: FitSettings::default(),
            distribution: model.alpha_distribution().clone(),
            factor: DMatrix::zeros(nc, nc),
            model,
            explained,
            sliders: vec![0.0; nc],
            vias: Vec::new(),
            duration,
            current: DMatrix::zeros(0, 0),
            band: (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)),
            promp_band: None,
            sample_alphas: Vec::new(),
            samples_drawn: None,
            samples: Vec::new(),
            phase: 0.0,
            synth,
            grid,
            robot,
            mapping,
            ee_current: Vec::new(),
            ee_samples: Vec::new(),
            principal: None,
        };
        editor.update_distribution()?;
        Ok(editor)
    }

    /// Refits with new settings or data, keeping the sliders of the components that remain.
    pub fn refit(
        &mut self,
        dataset: Option<(Dataset, String)>,
        settings: FitSettings,
    ) -> Result<(), MathError> {
        let data_changed = dataset.is_some();
        let (ds, name) = match (dataset, &self.dataset) {
            (Some(d), _) => d,
            (None, Some(d)) => (d.clone(), self.dataset_name.clone()),
            (None, None) => return Err(MathError::NoDemonstrations),
        };
        let mut next = Self::new(ds, name, self.robot.clone(), settings)?;
        if !data_changed {
            // same data, other settings: the user's α, vias, playback, mapping and view stay
            for (s, o) in next.sliders.iter_mut().zip(&self.sliders) {
                *s = *o;
            }
            next.vias = self
                .vias
                .iter()
                .filter(|v| v.values.iter().all(|(d, _)| *d < next.dofs()))
                .cloned()
                .collect();
            next.phase = self.phase;
            next.duration = self.duration;
            next.visible = self.visible.clone();
            next.mapping = self.mapping.clone();
            next.samples_drawn = self.samples_drawn;
        }
        next.update_distribution()?;
        *self = next;
        Ok(())
    }

    /// Number of DoFs.
    pub fn dofs(&self) -> usize {
        self.dofs.len()
    }

    /// DoF names.
    pub fn dof_names(&self) -> &[String] {
        &self.dofs
    }

    /// The time stamps of the editor's grid.
    pub fn times(&self) -> &[f64] {
        self.grid.t()
    }

    /// Recomputes the distribution (via-points), its band and the current trajectory.
    pub fn update_distribution(&mut self) -> Result<(), MathError> {
        self.distribution = if self.vias.is_empty() {
            self.model.alpha_distribution().clone()
        } else {
            self.model
                .condition(self.model.alpha_distribution(), &self.vias)?
        };
        self.factor = self.distribution.sampling_factor();
        self.band = self.model.band(&self.distribution, &self.synth)?;
        if let Some((count, seed)) = self.samples_drawn {
            self.draw_samples(count, seed)?;
        }
        self.update_trajectory()
    }

    /// α of the current sliders: μ + L·s.
    pub fn alpha(&self) -> DVector<f64> {
        let s = DVector::from_column_slice(&self.sliders);
        &self.distribution.mean + &self.factor * s
    }

    /// Only Ψ(ω̄ + Ωα): what a slider move costs.
    pub fn update_trajectory(&mut self) -> Result<(), MathError> {
        let w = self.model.weights(&self.alpha())?;
        self.synth
            .trajectory_into(w.as_slice(), &mut self.current)?;
        self.ee_current = self.end_effector_path(&self.current);
        Ok(())
    }

    /// Moves one slider (standardized units).
    pub fn set_slider(&mut self, component: usize, value: f64) -> Result<(), MathError> {
        if let Some(s) = self.sliders.get_mut(component) {
            *s = value;
        }
        self.update_trajectory()
    }

    /// All sliders to 0: the mean of the active distribution.
    pub fn reset_sliders(&mut self) -> Result<(), MathError> {
        self.sliders.iter_mut().for_each(|s| *s = 0.0);
        self.update_trajectory()
    }

    /// Draws the sliders from N(0, I), i.e. α from the active distribution.
    pub fn sample_sliders(&mut self, rng: &mut Rng) -> Result<(), MathError> {
        self.sliders
            .iter_mut()
            .for_each(|s| *s = rng.normal().clamp(-3.0, 3.0));
        self.update_trajectory()
    }

    /// `count` samples of the active distribution (seeded).
    pub fn draw_samples(&mut self, count: usize, seed: u64) -> Result<(), MathError> {
        let mut rng = Rng::new(seed);
        let alphas = self.model.sample(&self.distribution, &mut rng, count);
        self.samples = alphas
            .iter()
            .map(|a| self.synth.trajectory(&self.model.weights(a)?))
            .collect::<Result<_, _>>()?;
        self.sample_alphas = alphas;
        self.samples_drawn = (count > 0).then_some((count, seed));
        self.refresh_sample_paths();
        Ok(())
    }

    /// Removes the samples.
    pub fn clear_samples(&mut self) {
        self.samples_drawn = None;
        self.samples.clear();
        self.sample_alphas.clear();
        self.ee_samples.clear();
    }

    fn refresh_sample_paths(&mut self) {
        self.ee_samples = self
            .samples
            .iter()
            .map(|s| self.end_effector_path(s))
            .collect();
    }

    fn refresh_paths(&mut self) {
        self.ee_current = self.end_effector_path(&self.current);
        self.refresh_sample_paths();
    }

    /// Points DoF `dof` at a robot joint (`None`: unmapped); out-of-range indices are ignored.
    pub fn set_mapping(&mut self, dof: usize, joint: Option<usize>) {
        if dof < self.mapping.len() && joint.is_none_or(|j| j < self.robot.joints.len()) {
            self.mapping[dof] = joint;
            self.refresh_paths();
        }
    }

    /// The automatic mapping again (SPEC §10).
    pub fn auto_mapping(&mut self) {
        self.mapping = map_dofs(&self.dofs, &self.robot);
        self.refresh_paths();
    }

    /// Computes principal movement c as the trajectories Ψ(ω̄ + Ω_c) and Ψ(ω̄ − Ω_c) (kept until
    /// another component is asked for).
    pub fn prepare_principal(&mut self, c: usize) {
        if c >= self.model.component_count()
            || self.principal.as_ref().is_some_and(|(k, _)| *k == c)
        {
            return;
        }
        let omega = self.model.components().column(c);
        let mean = self.model.mean_weights();
        let plus = self.synth.trajectory(&(mean + omega));
        let minus = self.synth.trajectory(&(mean - omega));
        self.principal = plus.ok().zip(minus.ok()).map(|band| (c, band));
    }

    /// The curves of component c, once [`Self::prepare_principal`] has computed them.
    pub fn principal(&self, c: usize) -> Option<&Band> {
        self.principal
            .as_ref()
            .filter(|(k, _)| *k == c)
            .map(|(_, band)| band)
    }

    /// Adds a via-point and conditions on it.
    pub fn add_via(&mut self, via: ViaPoint) -> Result<(), MathError> {
        self.vias.push(via);
        if let Err(e) = self.update_distribution() {
            self.vias.pop();
            self.update_distribution()?;
            return Err(e);
        }
        Ok(())
    }

    /// Changes a via-point (dragging it) and conditions again.
    pub fn move_via(&mut self, index: usize, phase: f64, value: f64) -> Result<(), MathError> {
        let Some(v) = self.vias.get_mut(index) else {
            return Ok(());
        };
        let old = v.clone();
        v.phase = phase.clamp(0.0, 1.0);
        if let Some(first) = v.values.first_mut() {
            first.1 = value;
        }
        if let Err(e) = self.update_distribution() {
            self.vias[index] = old;
            self.update_distribution()?;
            return Err(e);
        }
        Ok(())
    }

    /// Removes a via-point.
    pub fn remove_via(&mut self, index: usize) -> Result<(), MathError> {
        if index < self.vias.len() {
            self.vias.remove(index);
        }
        self.update_distribution()
    }

    /// Current trajectory values at a phase (linear interpolation on the grid).
    pub fn frame_at(&self, phase: f64) -> Vec<f64> {
        let t = self.current.nrows();
        if t == 0 {
            return vec![0.0; self.dofs()];
        }
        let x = phase.clamp(0.0, 1.0) * (t - 1) as f64;
        let k = (x.floor() as usize).min(t - 1);
        let k1 = (k + 1).min(t - 1);
        let f = x - k as f64;
        (0..self.dofs())
            .map(|d| self.current[(k, d)] * (1.0 - f) + self.current[(k1, d)] * f)
            .collect()
    }

    /// Joint values of the robot at the playback phase.
    pub fn robot_pose(&self) -> Vec<f64> {
        pose_from_frame(&self.robot, &self.mapping, &self.frame_at(self.phase))
    }

    /// Path of the robot's end effector along a trajectory (world positions).
    pub fn end_effector_path(&self, trajectory: &DMatrix<f64>) -> Vec<[f32; 3]> {
        let ee = self.robot.end_effector();
        let mut poses = Vec::new();
        (0..trajectory.nrows())
            .step_by(2)
            .map(|k| {
                let frame: Vec<f64> = trajectory.row(k).iter().copied().collect();
                let q = pose_from_frame(&self.robot, &self.mapping, &frame);
                self.robot.forward_into(&q, &mut poses);
                let p = poses[ee].translation.vector;
                [p.x as f32, p.y as f32, p.z as f32]
            })
            .collect()
    }

    /// Replaces the robot (keeps the data; the mapping is rebuilt).
    pub fn set_robot(&mut self, robot: Robot) {
        self.mapping = map_dofs(&self.dofs, &robot);
        self.robot = robot;
        self.refresh_paths();
    }

    /// The movements an export writes: the (conditioned) mean, the current α, the samples.
    fn named_alphas(&self) -> Vec<(String, DVector<f64>)> {
        let mean_name = if self.vias.is_empty() {
            "mean"
        } else {
            "conditioned_mean"
        };
        let mut list = vec![
            (mean_name.to_string(), self.distribution.mean.clone()),
            ("current".to_string(), self.alpha()),
        ];
        for (i, a) in self.sample_alphas.iter().enumerate() {
            list.push((format!("sample_{i}"), a.clone()));
        }
        list
    }

    /// Refuses an export too large to build in memory (a browser tab has a few hundred MB).
    fn check_export_size(&self, steps: usize) -> Result<(), MathError> {
        let values = steps
            .saturating_mul(self.named_alphas_count())
            .saturating_mul(self.dofs().max(3));
        if values > MAX_EXPORT_VALUES {
            return Err(MathError::ExportTooLarge {
                values,
                max: MAX_EXPORT_VALUES,
            });
        }
        Ok(())
    }

    fn named_alphas_count(&self) -> usize {
        2 + self.sample_alphas.len()
    }

    /// The trajectories file of SPEC §9: mean, current α, samples (with `steps` and `duration`).
    pub fn export_trajectories(&self, steps: usize, duration: f64) -> Result<String, MathError> {
        self.check_export_size(steps)?;
        let grid = TimeGrid::uniform(duration, steps)?;
        let synth = self.model.synthesizer(grid.phases());
        let trajectories = self
            .named_alphas()
            .into_iter()
            .map(|(name, alpha)| {
                let q = synth.trajectory(&self.model.weights(&alpha)?)?;
                Ok(NamedTrajectory {
                    name,
                    alpha: Some(alpha),
                    q,
                })
            })
            .collect::<Result<Vec<_>, MathError>>()?;
        Ok(trajectories_to_json(&Trajectories {
            dofs: self.dofs.clone(),
            t: grid.t().to_vec(),
            trajectories,
        }))
    }

    /// The end effector's world position along the same movements as
    /// [`Self::export_trajectories`], one `[x, y, z]` per time step, through the joint mapping.
    pub fn export_end_effector(&self, steps: usize, duration: f64) -> Result<String, MathError> {
        self.check_export_size(steps)?;
        let grid = TimeGrid::uniform(duration, steps)?;
        let synth = self.model.synthesizer(grid.phases());
        let ee = self.robot.end_effector();
        let mut poses = Vec::new();
        let mut paths = Vec::new();
        for (name, alpha) in self.named_alphas() {
            let q = synth.trajectory(&self.model.weights(&alpha)?)?;
            let xyz: Vec<[f64; 3]> = (0..q.nrows())
                .map(|k| {
                    let frame: Vec<f64> = q.row(k).iter().copied().collect();
                    let joints = pose_from_frame(&self.robot, &self.mapping, &frame);
                    self.robot.forward_into(&joints, &mut poses);
                    let p = poses[ee].translation.vector;
                    [p.x, p.y, p.z]
                })
                .collect();
            paths.push(serde_json::json!({ "name": name, "xyz": xyz }));
        }
        let doc = serde_json::json!({
            "format": "primos-end-effector",
            "version": 1,
            "robot": self.robot.name,
            "link": self.robot.links[ee].name,
            "t": grid.t(),
            "paths": paths,
        });
        // a `Value` of strings and numbers always serializes
        Ok(serde_json::to_string_pretty(&doc).unwrap_or_default())
    }
}

type Fit = (ProPrimos, Vec<f64>, DMatrix<f64>, DVector<f64>);

fn fit(dataset: &Dataset, settings: &FitSettings) -> Result<Fit, MathError> {
    let params = FitParams::new(settings.basis, settings.width, settings.ridge)?;
    let promp = ProMp::fit(dataset, &params)?;
    let pm = crate::math::PrincipalMovements::fit(&promp);
    let nc = settings.components.clamp(1, promp.weight_dim());
    let model = ProPrimos::from_fits(dataset, &promp, &pm, nc)?;
    let explained = (1..=nc)
        .map(|k| pm.explained_variance(k) - pm.explained_variance(k - 1))
        .collect();
    // factor of the full ProMP covariance: centred weights / √m
    let factor = promp.centred_weights() / (dataset.len() as f64).sqrt();
    Ok((model, explained, factor, promp.mean().clone()))
}
