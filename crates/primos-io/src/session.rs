//! What a session file (`primos.session`, version 1) holds for the layers below the editor: its
//! demonstrations (an embedded `primos.demonstrations` document) or, without them, its model (an
//! embedded `primos.model` document). The editor's state in it is read by the editor
//! (`app::apply::session`); errors here point at the session file's own lines and columns.

use super::demos_json::{DEMOS_FORMAT, DEMOS_VERSION, demos_from_node};
use super::error::{Problem, Result};
use super::model::{MODEL_FORMAT, MODEL_VERSION, model_from_node};
use super::schema::{Node, check_header, document, text};
use primos_math::{Dataset, ProPrimos};

pub const SESSION_FORMAT: &str = "primos.session";
pub const SESSION_VERSION: u32 = 1;

/// A session's data: demonstrations or a model, what they are called, and the fit the editor
/// had (its settings and which demonstrations it used).
#[derive(Debug)]
pub struct SessionData {
    /// The session file.
    pub file: String,
    pub name: String,
    pub dataset: Option<Dataset>,
    pub model: Option<ProPrimos>,
    /// Basis functions n, width h (`None`: the default rule), ridge λ, components n_c.
    pub fit: (usize, Option<f64>, f64, usize),
    /// Per demonstration, whether the fit used it (all `true` for a model session).
    pub used: Vec<bool>,
    /// The demonstrations' contexts (SPEC §13), embedded as a `contexts.csv` text.
    pub contexts: Option<super::contexts::Contexts>,
}

impl SessionData {
    /// The demonstrations the session's fit used.
    pub fn used_dataset(&self) -> Option<Result<Dataset>> {
        let dataset = self.dataset.as_ref()?;
        let demos = dataset
            .demos()
            .iter()
            .zip(self.used.iter().chain(std::iter::repeat(&true)))
            .filter(|(_, u)| **u)
            .map(|(d, _)| d.clone())
            .collect();
        Some(Dataset::new(dataset.dofs().to_vec(), demos).map_err(|e| {
            super::IoError::content(&self.file, Default::default(), Problem::Invalid(e))
        }))
    }

    /// The model the session stands for: its data fitted with its settings (only the used
    /// demonstrations), or its model.
    pub fn fitted_model(&self) -> std::result::Result<ProPrimos, primos_math::MathError> {
        if let Some(model) = &self.model {
            return Ok(model.clone());
        }
        let (basis, width, ridge, nc) = self.fit;
        let params = primos_math::FitParams::new(basis, width, ridge)?;
        let dataset = match self.used_dataset() {
            Some(Ok(d)) => d,
            _ => return Err(primos_math::MathError::NoDemonstrations),
        };
        let Some(contexts) = &self.contexts else {
            return ProPrimos::fit(&dataset, &params, nc);
        };
        // with its contexts, as `fit` on the data beside them
        let names: Vec<&str> = dataset.demos().iter().map(|d| d.name()).collect();
        let (columns, values) = contexts
            .for_demos(&names, None)
            .map_err(|e| primos_math::MathError::ContextShape(e.to_string()))?;
        ProPrimos::fit_with_contexts(&dataset, &params, nc, &columns, &values, None)
    }
}

/// Whether `bytes` look like a session file.
pub fn is_session(bytes: &[u8]) -> bool {
    let tag = format!("\"{SESSION_FORMAT}\"");
    bytes.windows(tag.len()).any(|w| w == tag.as_bytes())
}

/// Reads the data of a session file (checking its format and version, and those of the
/// documents it embeds).
pub fn parse_session_data(file: &str, bytes: &[u8]) -> Result<SessionData> {
    let text = text(file, bytes)?;
    let json = document(file, text, SESSION_FORMAT, SESSION_VERSION)?;
    let root = Node::new(file, &json);
    let name = root.field("name")?.string("name")?.to_string();
    let state = root.field("state")?;
    let settings = state.field("settings")?;
    let width = settings
        .optional("width")
        .map(|w| w.number("settings.width"))
        .transpose()?;
    let fit = (
        settings.field("basis")?.count("settings.basis")?,
        width,
        settings.field("ridge")?.number("settings.ridge")?,
        settings.field("components")?.count("settings.components")?,
    );
    // the settings must be a fit's: said of the settings, in the session's file
    primos_math::FitParams::new(fit.0, fit.1, fit.2)
        .map_err(|e| settings.error(Problem::Invalid(e)))?;
    let used_node = state.field("used")?;
    let used = used_node
        .array("used")?
        .iter()
        .map(|u| u.boolean("used"))
        .collect::<Result<Vec<_>>>()?;
    let contexts = match root.optional("contexts") {
        Some(node) => {
            let text = node.string("contexts")?;
            Some(super::contexts::parse_contexts(file, text.as_bytes())?)
        }
        None => None,
    };
    if let Some(node) = root.optional("demonstrations") {
        check_header(node, DEMOS_FORMAT, DEMOS_VERSION)?;
        let (dofs, demos) = demos_from_node(file, node)?;
        let dataset = Dataset::new(dofs, demos).map_err(|e| node.error(Problem::Invalid(e)))?;
        // one flag per demonstration
        used_node.expect_len(
            "state.used (one per demonstration)",
            dataset.len(),
            used.len(),
        )?;
        return Ok(SessionData {
            file: file.to_string(),
            name,
            dataset: Some(dataset),
            model: None,
            fit,
            used,
            contexts,
        });
    }
    let node = root.field("model")?;
    check_header(node, MODEL_FORMAT, MODEL_VERSION)?;
    Ok(SessionData {
        file: file.to_string(),
        name,
        dataset: None,
        model: Some(model_from_node(node)?),
        fit,
        used,
        contexts,
    })
}
