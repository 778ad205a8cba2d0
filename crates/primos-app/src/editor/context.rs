//! The task's context in the editor (SPEC §13): the demonstrations' contexts (a `contexts.csv`
//! opened with them), the context model fitted on the used demonstrations' α, and the context
//! the movement is conditioned on — values for the kept columns, starting at their mean, and
//! the ridge. The conditioned N(α̂(c), Σ_α|c) is the prior every via-point, sample and slider
//! starts from.

use nalgebra::DMatrix;

use super::Editor;
use primos_math::context::ContextModel;
use primos_math::{Gaussian, MathError};

/// The contexts of the editor's demonstrations: column names and a row per demonstration (in
/// the dataset's order), and the file they came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ContextTable {
    pub file: String,
    pub names: Vec<String>,
    pub values: DMatrix<f64>,
}

/// What the user set of the context, beside the table.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct ContextState {
    pub table: Option<ContextTable>,
    /// The context of the kept columns the movement is conditioned on, and their names.
    pub values: Vec<f64>,
    pub columns: Vec<String>,
    /// Whether the movement is conditioned on it.
    pub active: bool,
    /// ρ over the model's choice.
    pub ridge: Option<f64>,
    /// Three kept columns that are a position in the robot's world (x, y, z): the target the
    /// 3D view draws and drags.
    pub position: Option<[usize; 3]>,
    /// Why the table gives no context model (too few used demonstrations, constant columns).
    pub note: Option<String>,
    /// The kept columns by how much they move the movement (see [`Editor::context_influence`]),
    /// computed when the context model or ρ changes, not every frame.
    pub influence: Vec<(usize, f64)>,
    /// The robot base's position in the contexts' frame, when given (`--context-origin`, a
    /// session); else the target's frame is estimated ([`Editor::context_origin`]).
    pub origin: Option<[f64; 3]>,
    /// The estimate of the origin from the demonstrations, computed when the target's columns,
    /// the robot, its mapping or units change.
    pub estimate: Option<ContextOrigin>,
}

/// Where the robot's base is in the contexts' frame (SPEC §13): the target the 3D view draws is
/// the context's position less this.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContextOrigin {
    pub at: [f64; 3],
    /// `None` when given; else estimated from this many demonstrations' final end-effector
    /// positions, with their mean distance left over (metres).
    pub estimated: Option<(usize, f64)>,
}

impl Editor {
    /// The demonstrations' contexts, when they came with a contexts file.
    pub fn context_table(&self) -> Option<&ContextTable> {
        self.context.table.as_ref()
    }

    /// Whether there is a context to show: a context model, or contexts that gave none.
    pub fn has_contexts(&self) -> bool {
        self.context.table.is_some() || self.model.context().is_some()
    }

    /// The contexts as a `contexts.csv` text (a session embeds it), a row per demonstration.
    pub fn contexts_csv(&self) -> Option<String> {
        let table = self.context.table.as_ref()?;
        let dataset = self.dataset.as_ref()?;
        let mut text = format!("demo,{}\n", table.names.join(","));
        for (i, demo) in dataset.demos().iter().enumerate() {
            let row: Vec<String> = table.values.row(i).iter().map(|v| v.to_string()).collect();
            text.push_str(&format!("{},{}\n", demo.name(), row.join(",")));
        }
        Some(text)
    }

    /// A model's own context model (a model file opened alone): on, at its mean.
    pub(super) fn start_model_context(&mut self) -> Result<(), MathError> {
        let Some(c) = self.model.context() else {
            return Ok(());
        };
        self.context.values = c.mean.as_slice().to_vec();
        self.context.columns = c.kept.clone();
        self.context.active = true;
        self.refresh_influence();
        self.update_distribution()
    }

    /// The context model of the fit on show.
    pub fn context_model(&self) -> Option<&ContextModel> {
        self.model.context()
    }

    /// The context (kept columns) the movement is conditioned on.
    pub fn context_values(&self) -> &[f64] {
        &self.context.values
    }

    /// Whether the movement is conditioned on the context.
    pub fn context_active(&self) -> bool {
        self.context.active && self.model.context().is_some()
    }

    /// ρ in use: the one set, else the model's.
    pub fn context_ridge(&self) -> Option<f64> {
        self.context
            .ridge
            .or_else(|| self.model.context().map(|c| c.ridge))
    }

    /// ρ set over the model's leave-one-out choice.
    pub fn context_ridge_set(&self) -> Option<f64> {
        self.context.ridge
    }

    /// Why the contexts give no context model, when they do not.
    pub fn context_note(&self) -> Option<&str> {
        self.context.note.as_deref()
    }

    /// Attaches the demonstrations' contexts (or none) and fits the context model on them; the
    /// context starts at the mean and is on.
    pub fn set_context_table(&mut self, table: Option<ContextTable>) -> Result<(), MathError> {
        self.context = super::context::ContextState {
            active: table.is_some(),
            table,
            ..Default::default()
        };
        self.fit_context_model()?;
        self.update_distribution()
    }

    /// The context model of the used demonstrations' α on their contexts (none without a table,
    /// or with a note saying why). Keeps the values when the columns are the same.
    pub(super) fn fit_context_model(&mut self) -> Result<(), MathError> {
        let fitted = match &self.context.table {
            None => None,
            Some(table) => {
                let used: Vec<usize> = (0..table.values.nrows())
                    .filter(|&i| self.used.get(i).copied().unwrap_or(true))
                    .collect();
                let alphas: Vec<_> = used
                    .iter()
                    .filter_map(|&i| self.demo_alphas.get(i).cloned())
                    .collect();
                let rows = table.values.select_rows(&used);
                match ContextModel::fit(&table.names, &rows, &alphas, None) {
                    Ok(c) => Some(c),
                    Err(e) => {
                        self.context.note = Some(format!("contexts not used: {e}"));
                        None
                    }
                }
            }
        };
        if fitted.is_some() {
            self.context.note = None;
        }
        match &fitted {
            Some(c)
                if c.kept != self.context.columns || self.context.values.len() != c.kept.len() =>
            {
                self.context.values = c.mean.as_slice().to_vec();
                self.context.columns = c.kept.clone();
            }
            Some(_) => {}
            None => {
                self.context.values.clear();
                self.context.columns.clear();
                self.context.position = None;
            }
        }
        self.model = self.model.clone().with_context(fitted)?;
        self.refresh_influence();
        Ok(())
    }

    /// The α distribution every condition starts from: N(α̂(c), Σ_α|c) while the context is
    /// on, else N(μ_α, Σ_α).
    pub(super) fn prior(&self) -> Result<Gaussian, MathError> {
        if self.context_active() {
            self.model
                .context_distribution(&self.context.values, self.context.ridge)
        } else {
            Ok(self.model.alpha_distribution().clone())
        }
    }

    /// Sets the context of kept column `column`, and conditions again.
    pub fn set_context(&mut self, column: usize, value: f64) -> Result<(), MathError> {
        match self.context.values.get_mut(column) {
            Some(v) if value.is_finite() && *v != value => *v = value,
            _ => return Ok(()),
        }
        self.update_distribution()
    }

    /// Every kept column back at its mean.
    pub fn reset_context(&mut self) -> Result<(), MathError> {
        let Some(mean) = self.model.context().map(|c| c.mean.as_slice().to_vec()) else {
            return Ok(());
        };
        self.context.values = mean;
        self.update_distribution()
    }

    /// Conditions on the context, or not.
    pub fn set_context_active(&mut self, on: bool) -> Result<(), MathError> {
        if self.context.active == on {
            return Ok(());
        }
        self.context.active = on;
        self.update_distribution()
    }

    /// ρ over the model's choice (`None`: the model's).
    pub fn set_context_ridge(&mut self, ridge: Option<f64>) -> Result<(), MathError> {
        if let Some(r) = ridge
            && !(r.is_finite() && r > 0.0)
        {
            return Err(MathError::BadContextRidge(r));
        }
        if self.context.ridge == ridge {
            return Ok(());
        }
        self.context.ridge = ridge;
        self.refresh_influence();
        self.update_distribution()
    }

    /// The kept columns by how much a change of one standard deviation moves the movement
    /// (‖Ω Σ_αc (Σ_cc + ρI)⁻¹ e_j‖ over the weights), most first: (column, that change).
    pub fn context_influence(&self) -> &[(usize, f64)] {
        &self.context.influence
    }

    /// Recomputes [`Self::context_influence`] for the context model and ρ in use.
    pub(super) fn refresh_influence(&mut self) {
        self.context.influence = self.influence_now();
    }

    fn influence_now(&self) -> Vec<(usize, f64)> {
        let Some(c) = self.model.context() else {
            return Vec::new();
        };
        let rho = self.context_ridge().unwrap_or(c.ridge);
        let p = c.kept.len();
        let mut k = c.sigma_cc.clone();
        for j in 0..p {
            k[(j, j)] += rho;
        }
        let Some(chol) = k.cholesky() else {
            return (0..p).map(|j| (j, 0.0)).collect();
        };
        // Ω Σ_αc (Σ_cc + ρI)⁻¹: one column per context column
        let per_column = self.model.components() * &c.sigma_ac * chol.inverse();
        let mut out: Vec<(usize, f64)> = (0..p).map(|j| (j, per_column.column(j).norm())).collect();
        out.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        out
    }

    /// The range a context slider covers: the used demonstrations' values of kept column
    /// `column`, widened by a quarter on each side.
    pub fn context_range(&self, column: usize) -> std::ops::RangeInclusive<f64> {
        let fallback = || {
            let c = self.model.context();
            let (m, s) = c.map_or((0.0, 1.0), |c| (c.mean[column], c.std[column]));
            (m - 3.0 * s)..=(m + 3.0 * s)
        };
        let (Some(table), Some(model)) = (&self.context.table, self.model.context()) else {
            return fallback();
        };
        let Some(j) = table.names.iter().position(|n| *n == model.kept[column]) else {
            return fallback();
        };
        let values = (0..table.values.nrows())
            .filter(|&i| self.used.get(i).copied().unwrap_or(true))
            .map(|i| table.values[(i, j)]);
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        let margin = 0.25 * (hi - lo);
        if margin.is_finite() && margin > 0.0 {
            (lo - margin)..=(hi + margin)
        } else {
            fallback()
        }
    }

    /// The context of demonstration `i` (every column of the table).
    pub fn demo_context(&self, i: usize) -> Option<Vec<f64>> {
        let table = self.context.table.as_ref()?;
        (i < table.values.nrows()).then(|| table.values.row(i).iter().copied().collect())
    }

    /// The three kept columns that are a position in the robot's world, if chosen.
    pub fn context_position(&self) -> Option<[usize; 3]> {
        self.context.position
    }

    /// Chooses the three kept columns that are a world position (or none); three distinct
    /// columns of the model, else nothing changes.
    pub fn set_context_position(&mut self, columns: Option<[usize; 3]>) {
        let kept = self.context.values.len();
        let valid = |c: &[usize; 3]| {
            c.iter().all(|&j| j < kept) && c[0] != c[1] && c[1] != c[2] && c[0] != c[2]
        };
        match columns {
            Some(c) if valid(&c) => self.context.position = Some(c),
            Some(_) => {}
            None => self.context.position = None,
        }
        self.estimate_context_origin();
    }

    /// Where the context puts the target in the robot's world, while the movement is
    /// conditioned on it: the position columns less the [`Self::context_origin`].
    pub fn context_target(&self) -> Option<nalgebra::Vector3<f64>> {
        let [x, y, z] = self.context.position.filter(|_| self.context_active())?;
        let v = &self.context.values;
        let o = self.context_origin().map_or([0.0; 3], |o| o.at);
        Some(nalgebra::Vector3::new(
            *v.get(x)? - o[0],
            *v.get(y)? - o[1],
            *v.get(z)? - o[2],
        ))
    }

    /// The robot base's position in the contexts' frame: as given, else estimated from the
    /// demonstrations (where their end effector ends against their contexts' position, by
    /// least squares: [`primos_math::context::frame_offset`]); `None` without position columns.
    pub fn context_origin(&self) -> Option<ContextOrigin> {
        self.context.position?;
        match self.context.origin {
            Some(at) => Some(ContextOrigin {
                at,
                estimated: None,
            }),
            None => self.context.estimate,
        }
    }

    /// Gives the origin (finite values), or lets it be estimated again (`None`).
    pub fn set_context_origin(&mut self, origin: Option<[f64; 3]>) {
        match origin {
            Some(o) if o.iter().all(|v| v.is_finite()) => self.context.origin = Some(o),
            Some(_) => {}
            None => self.context.origin = None,
        }
    }

    /// The estimate of [`Self::context_origin`] again (the target's columns, the robot, its
    /// mapping or its units changed).
    pub(super) fn estimate_context_origin(&mut self) {
        self.context.estimate = self.context_origin_estimate();
    }

    fn context_origin_estimate(&self) -> Option<ContextOrigin> {
        let columns = self.context.position?;
        let table = self.context.table.as_ref()?;
        let kept = &self.model.context()?.kept;
        let in_table = columns.map(|c| {
            kept.get(c)
                .and_then(|k| table.names.iter().position(|n| n == k))
        });
        let [Some(x), Some(y), Some(z)] = in_table else {
            return None;
        };
        let dataset = self.dataset()?;
        let hand = self.robot.end_effector();
        let (mut framed, mut world) = (Vec::new(), Vec::new());
        for (i, demo) in dataset
            .demos()
            .iter()
            .enumerate()
            .take(table.values.nrows())
        {
            let last = demo.q().nrows().checked_sub(1)?;
            let frame: Vec<f64> = demo.q().row(last).iter().copied().collect();
            let p = self.robot.forward(&self.pose(&frame))[hand]
                .translation
                .vector;
            framed.push([
                table.values[(i, x)],
                table.values[(i, y)],
                table.values[(i, z)],
            ]);
            world.push([p.x, p.y, p.z]);
        }
        let (at, residual) = primos_math::context::frame_offset(&framed, &world)?;
        at.iter().all(|v| v.is_finite()).then_some(ContextOrigin {
            at,
            estimated: Some((framed.len(), residual)),
        })
    }

    /// Moves the context's target (the three position columns at once, `target` in the robot's
    /// world) and conditions again.
    pub fn set_context_target(&mut self, target: [f64; 3]) -> Result<(), MathError> {
        let Some(columns) = self.context.position else {
            return Ok(());
        };
        if target.iter().any(|v| !v.is_finite()) {
            return Ok(());
        }
        let o = self.context_origin().map_or([0.0; 3], |o| o.at);
        let target = [target[0] + o[0], target[1] + o[1], target[2] + o[2]];
        for (j, v) in columns.into_iter().zip(target) {
            if let Some(slot) = self.context.values.get_mut(j) {
                *slot = v;
            }
        }
        self.update_distribution()
    }
}
