//! The paper's comparison for the loaded data as a job: NRMSE against parameters per movement for
//! PriMos, its leave-one-out curve, CPCA and the ProMP, a step per frame ([`Analysis::step`]).

use crate::editor::Editor;
use primos_math::analysis::{Analysis, DEFAULT_CPCA_BASES};
use primos_math::{FitParams, MathError};

/// Largest n_c on the curve.
const MAX_COMPONENTS: usize = 30;

/// A running or finished analysis and what it was run on.
pub struct AnalysisRun {
    pub job: Analysis<'static>,
    /// Dataset name and settings it was started with (shown; a refit does not stop it).
    pub label: String,
    pub error: Option<String>,
}

impl AnalysisRun {
    /// The analysis of the editor's demonstrations with its fit settings; `None` without
    /// demonstrations.
    pub fn start(editor: &Editor) -> Option<Result<Self, MathError>> {
        // the demonstrations the fit uses: leaving one out in the inspector changes these too
        let dataset = editor.fitted_dataset()?;
        let s = editor.settings();
        let params = match FitParams::new(s.basis, s.width, s.ridge) {
            Ok(p) => p,
            Err(e) => return Some(Err(e)),
        };
        let label = format!(
            "{}: {} demonstrations, {} DoFs, n = {}",
            editor.dataset_name(),
            dataset.len(),
            dataset.dof_count(),
            s.basis
        );
        Some(Ok(Self {
            job: Analysis::new(
                dataset.clone(),
                params,
                MAX_COMPONENTS,
                DEFAULT_CPCA_BASES.to_vec(),
            ),
            label,
            error: None,
        }))
    }

    /// Whether steps remain (and no step failed).
    pub fn running(&self) -> bool {
        self.error.is_none() && !self.job.is_done()
    }

    /// One step; a failure ends the run and is shown in the tab.
    pub fn step(&mut self) {
        if let Err(e) = self.job.step() {
            self.error = Some(e.to_string());
        }
    }
}
