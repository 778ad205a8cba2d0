//! The editor's model, apart from any widget: the demonstrations, the fit, the α of the sliders,
//! the trajectories they give, the via-points, samples, playback and the robot pose. Fields are
//! private: every change goes through a method that also updates what depends on it (the current
//! trajectory, the band, the samples, the end-effector paths), so they never disagree. Testable
//! without a UI (`tests.rs`).

mod coactivation;
mod context;
mod demos;
mod edit;
mod export;
mod fit;
mod limits;
mod prediction;
mod robot;
mod state;
mod task;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_robot;

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

pub use fit::FitSettings;
use fit::fit;
use limits::LimitState;
use primos_math::conditioning::ViaPoint;
use primos_math::inspect::Inspection;
use primos_math::synthetic::{POURING_DEMOS, pouring_dataset};
use primos_math::trajectory::{Synthesizer, TimeGrid};
use primos_math::{Dataset, Gaussian, MathError, ProPrimos};
use primos_robot::Robot;
use primos_robot::mapping::map_dofs;
use task::TaskState;

pub use state::{EditState, EndEffectorVia, JointVia};
pub use task::{SAME_PHASE, TaskOutcome};

pub use coactivation::Activation;
pub use context::{ContextOrigin, ContextTable};
pub use export::MAX_EXPORT_VALUES;
pub use prediction::PredictionView;

/// Two T×d trajectories: (mean, σ) of a band, or (ω̄ + Ω_c, ω̄ − Ω_c) of a principal movement.
pub type Band = (DMatrix<f64>, DMatrix<f64>);

/// Steps of the editor's time grid.
pub const STEPS: usize = 200;

/// Shortest and longest duration of the movement (time modulation), seconds.
pub const DURATION_RANGE: std::ops::RangeInclusive<f64> = 0.1..=600.0;

/// The steps of a duration the editor picks by itself (seconds).
pub const DURATION_STEP: f64 = 0.5;

/// A number no other state of any editor has had: what caches key on to know that the
/// demonstrations or the samples they drew have changed.
pub(crate) fn fresh_revision() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// Seeded samples of the active distribution, with their trajectories and end-effector paths.
#[derive(Default)]
struct Samples {
    /// (count, seed): drawn again from each new distribution (a via-point moved, a refit), so
    /// they always belong to the band they are drawn with.
    drawn: Option<(usize, u64)>,
    alphas: Vec<DVector<f64>>,
    trajectories: Vec<DMatrix<f64>>,
    paths: Vec<Vec<[f32; 3]>>,
    /// Changes with every draw (see [`fresh_revision`]).
    revision: u64,
    /// Only movements within the robot's limits (kept across draws).
    within_limits: bool,
    /// Draws made for the samples within the limits.
    attempts: Option<usize>,
}

/// Everything the editor shows, derived from the data, the settings, the sliders and the vias.
pub struct Editor {
    /// The demonstrations; `None` when a saved model was loaded on its own.
    dataset: Option<Dataset>,
    /// Where the data or the model came from.
    dataset_name: String,
    dofs: Vec<String>,
    visible: Vec<bool>,
    /// Changes whenever the demonstrations or their visibility do.
    demos_revision: u64,
    settings: FitSettings,
    model: ProPrimos,
    /// Explained variance of each component (fraction of the total).
    explained: Vec<f64>,
    /// Slider values: α = μ + L·s with LLᵀ = Σ of the active distribution (standardized).
    sliders: Vec<f64>,
    vias: Vec<ViaPoint>,
    task: TaskState,
    limits: LimitState,
    /// N(μ_α, Σ_α), conditioned on the via-points when there are any, and its factor L.
    distribution: Gaussian,
    factor: DMatrix<f64>,
    duration: f64,
    synth: Synthesizer,
    grid: TimeGrid,
    /// Current trajectory (T×d) for the sliders' α.
    current: DMatrix<f64>,
    /// Mean and standard deviation of the active Pro-PriMos distribution.
    band: Band,
    /// The full ProMP's ±σ, for comparison (needs the demonstrations).
    promp_band: Option<Band>,
    samples: Samples,
    /// Playback phase in [0, 1].
    phase: f64,
    robot: Arc<Robot>,
    /// For each DoF, the robot joint it drives (`None`: unmapped).
    mapping: Vec<Option<usize>>,
    /// For each DoF, the unit its values are in on its joint (SPEC §11: `--units`).
    units: Vec<primos_robot::units::Unit>,
    /// The affine map of each DoF onto its joint, from the units, the mapping and the robot.
    conversion: primos_robot::units::Conversion,
    /// A skeleton's root translation scale on top of the units (SPEC §12; 1: as given).
    root_scale: f64,
    /// End-effector path of the current trajectory (world, every other grid step).
    ee_current: Vec<[f32; 3]>,
    /// The principal movement drawn in the plots: component c and Ψ(ω̄ ± Ω_c).
    principal: Option<(usize, Band)>,
    /// Which demonstrations the fit uses (the others are shown, not fitted).
    used: Vec<bool>,
    /// α (Eq. 7, the model's n_c) of every demonstration, used or not.
    demo_alphas: Vec<DVector<f64>>,
    /// The per-demonstration errors of the used ones, a held-out step at a time.
    inspection: Option<Inspection>,
    /// Why the held-out errors stopped, when one failed.
    inspection_error: Option<String>,
    /// The demonstration picked in the table or the α map, and its reconstruction on the grid.
    selected: Option<(usize, DMatrix<f64>)>,
    /// The demonstration whose recorded joints the arm plays instead of the sliders' trajectory.
    replay: Option<usize>,
    /// The demonstrations' contexts and the context the movement is conditioned on.
    context: context::ContextState,
    coactivation: Option<coactivation::Coactivation>,
    /// The selected demonstration completed from its beginning (SPEC §13).
    prediction: Option<PredictionView>,
}

impl Editor {
    /// The editor on the built-in pouring set and a robot, at a duration the mean movement
    /// can keep: the recorded pourings tilt the wrist quickly (at their own 4 s, the mean
    /// moves panda_joint7 at 1.35× its velocity limit), and the first movement a user sees
    /// should be one the robot can play.
    pub fn builtin(robot: Arc<Robot>, settings: FitSettings) -> Result<Self, MathError> {
        let dataset = pouring_dataset(POURING_DEMOS)?;
        let mut editor = Self::new(dataset, "built-in pouring set".into(), robot, settings)?;
        editor.set_duration(editor.feasible_duration());
        Ok(editor)
    }

    /// The shortest duration, from the current one up in steps of [`DURATION_STEP`], at which
    /// the current movement keeps within every velocity limit of the robot (its velocities
    /// scale with 1/duration); the current duration when it already does, or when it leaves a
    /// position range (no duration mends that).
    pub fn feasible_duration(&self) -> f64 {
        let report = self.current_limits();
        let Some(fastest) = report.fastest() else {
            return self.duration;
        };
        if !report.position.is_empty() {
            return self.duration;
        }
        let needed = self.duration * fastest.ratio();
        let stepped = (needed / DURATION_STEP).ceil() * DURATION_STEP;
        stepped.clamp(self.duration, *DURATION_RANGE.end())
    }

    /// Fits a dataset.
    pub fn new(
        dataset: Dataset,
        dataset_name: String,
        robot: Arc<Robot>,
        settings: FitSettings,
    ) -> Result<Self, MathError> {
        let used = vec![true; dataset.len()];
        Self::fitted(dataset, used, dataset_name, robot, settings)
    }

    /// Fits the demonstrations marked in `used` (all when `used` does not match them).
    pub(crate) fn fitted(
        dataset: Dataset,
        used: Vec<bool>,
        dataset_name: String,
        robot: Arc<Robot>,
        settings: FitSettings,
    ) -> Result<Self, MathError> {
        let used = if used.len() == dataset.len() {
            used
        } else {
            vec![true; dataset.len()]
        };
        let f = fit(&dataset, &used, &settings)?;
        let visible = vec![true; dataset.len()];
        let duration = dataset.mean_duration();
        let mut editor = Self::assemble(f.model, f.explained, Some(dataset), dataset_name, robot)?;
        editor.settings = settings;
        editor.visible = visible;
        editor.duration = duration;
        editor.used = used;
        editor.demo_alphas = f.demo_alphas;
        editor.inspection = Some(f.inspection);
        editor.promp_band = Some(editor.synth.band(&f.promp_mean, &f.promp_factor, 0.0)?);
        Ok(editor)
    }

    /// The editor on a saved model alone (SPEC model file): no demonstrations, so no refit and
    /// no ProMP band; everything else works.
    pub fn from_model(
        model: ProPrimos,
        name: String,
        robot: Arc<Robot>,
    ) -> Result<Self, MathError> {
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
        editor.start_model_context()?;
        Ok(editor)
    }

    fn assemble(
        model: ProPrimos,
        explained: Vec<f64>,
        dataset: Option<Dataset>,
        dataset_name: String,
        robot: Arc<Robot>,
    ) -> Result<Self, MathError> {
        let duration = model.duration();
        let grid = TimeGrid::uniform(duration, STEPS)?;
        let synth = model.synthesizer(grid.phases());
        let dofs = model.dofs().to_vec();
        let mapping = map_dofs(&dofs, &robot);
        let nc = model.component_count();
        let mut editor = Self {
            visible: Vec::new(),
            demos_revision: fresh_revision(),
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
            task: TaskState::default(),
            limits: LimitState::default(),
            duration,
            current: DMatrix::zeros(0, 0),
            band: (DMatrix::zeros(0, 0), DMatrix::zeros(0, 0)),
            promp_band: None,
            samples: Samples {
                revision: fresh_revision(),
                ..Samples::default()
            },
            phase: 0.0,
            synth,
            grid,
            units: vec![primos_robot::units::Unit::Rad; mapping.len()],
            conversion: primos_robot::units::Conversion::identity(mapping.len()),
            root_scale: 1.0,
            robot,
            mapping,
            ee_current: Vec::new(),
            principal: None,
            used: Vec::new(),
            demo_alphas: Vec::new(),
            inspection: None,
            inspection_error: None,
            selected: None,
            replay: None,
            context: context::ContextState::default(),
            coactivation: None,
            prediction: None,
        };
        editor.limits.bounds = primos_robot::limits::dof_bounds(&editor.robot, &editor.mapping);
        editor.update_distribution()?;
        Ok(editor)
    }

    /// Number of DoFs.
    pub fn dofs(&self) -> usize {
        self.dofs.len()
    }

    /// DoF names.
    pub fn dof_names(&self) -> &[String] {
        &self.dofs
    }

    /// The demonstrations, unless a model was loaded alone.
    pub fn dataset(&self) -> Option<&Dataset> {
        self.dataset.as_ref()
    }

    /// What the data or the model is called (a file, "3 files", the built-in set).
    pub fn dataset_name(&self) -> &str {
        &self.dataset_name
    }

    /// Which demonstrations the plots show.
    pub fn visible(&self) -> &[bool] {
        &self.visible
    }

    /// Shows or hides demonstration `i` in the plots.
    pub fn set_visible(&mut self, i: usize, shown: bool) {
        if let Some(v) = self.visible.get_mut(i)
            && *v != shown
        {
            *v = shown;
            self.demos_revision = fresh_revision();
        }
    }

    /// Changes whenever the demonstrations or their visibility change.
    pub fn demos_revision(&self) -> u64 {
        self.demos_revision
    }

    /// Changes whenever the samples on show change.
    pub fn samples_revision(&self) -> u64 {
        self.samples.revision
    }

    /// The settings of the fit on show (those of the model file in a model-only session).
    pub fn settings(&self) -> &FitSettings {
        &self.settings
    }

    pub fn model(&self) -> &ProPrimos {
        &self.model
    }

    /// Explained variance of each component (fraction of the total).
    pub fn explained(&self) -> &[f64] {
        &self.explained
    }

    /// Slider values (standardized within the active distribution).
    pub fn sliders(&self) -> &[f64] {
        &self.sliders
    }

    pub fn vias(&self) -> &[ViaPoint] {
        &self.vias
    }

    /// N(μ_α, Σ_α), conditioned on the via-points when there are any.
    pub fn distribution(&self) -> &Gaussian {
        &self.distribution
    }

    /// The movement's duration in seconds (time modulation: plots, playback, exports).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Sets the duration, kept within [`DURATION_RANGE`].
    pub fn set_duration(&mut self, seconds: f64) {
        if seconds.is_finite() {
            self.duration = seconds.clamp(*DURATION_RANGE.start(), *DURATION_RANGE.end());
            // velocities scale with 1/duration
            self.check_current_limits();
            self.check_sample_limits();
        }
    }

    /// Playback phase in [0, 1].
    pub fn phase(&self) -> f64 {
        self.phase
    }

    /// Sets the playback phase (clamped to [0, 1]).
    pub fn set_phase(&mut self, phase: f64) {
        if phase.is_finite() {
            self.phase = phase.clamp(0.0, 1.0);
        }
    }

    /// The time stamps of the editor's grid (over the model's duration).
    pub fn times(&self) -> &[f64] {
        self.grid.t()
    }

    /// The current trajectory (T×d) for the sliders' α.
    pub fn current(&self) -> &DMatrix<f64> {
        &self.current
    }

    /// Mean and σ of the active Pro-PriMos distribution on the grid.
    pub fn band(&self) -> &Band {
        &self.band
    }

    /// Mean and σ of the full ProMP (with demonstrations only).
    pub fn promp_band(&self) -> Option<&Band> {
        self.promp_band.as_ref()
    }

    /// α of the samples on show.
    pub fn sample_alphas(&self) -> &[DVector<f64>] {
        &self.samples.alphas
    }

    /// The samples' trajectories (T×d each).
    pub fn samples(&self) -> &[DMatrix<f64>] {
        &self.samples.trajectories
    }
}
