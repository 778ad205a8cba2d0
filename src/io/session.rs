//! What a session file (`primos.session`, version 1) holds for the layers below the editor: its
//! demonstrations (an embedded `primos.demonstrations` document) or, without them, its model (an
//! embedded `primos.model` document). The editor's state in it is read by the editor
//! (`app::session`); errors here point at the session file's own lines and columns.

use super::demos::{DEMOS_FORMAT, DEMOS_VERSION, demos_from_node};
use super::error::{Problem, Result};
use super::model::{MODEL_FORMAT, MODEL_VERSION, model_from_node};
use super::schema::{Node, check_header, document, text};
use crate::math::{Dataset, ProPrimos};

pub const SESSION_FORMAT: &str = "primos.session";
pub const SESSION_VERSION: u32 = 1;

/// A session's data: demonstrations or a model, and what they are called.
#[derive(Debug)]
pub struct SessionData {
    pub name: String,
    pub dataset: Option<Dataset>,
    pub model: Option<ProPrimos>,
}

/// Reads the data of a session file (checking its format and version, and those of the
/// documents it embeds).
pub fn parse_session_data(file: &str, bytes: &[u8]) -> Result<SessionData> {
    let text = text(file, bytes)?;
    let json = document(file, text, SESSION_FORMAT, SESSION_VERSION)?;
    let root = Node::new(file, &json);
    let name = root.field("name")?.string("name")?.to_string();
    if let Some(node) = root.optional("demonstrations") {
        check_header(node, DEMOS_FORMAT, DEMOS_VERSION)?;
        let (dofs, demos) = demos_from_node(file, node)?;
        let dataset = Dataset::new(dofs, demos).map_err(|e| node.error(Problem::Invalid(e)))?;
        return Ok(SessionData {
            name,
            dataset: Some(dataset),
            model: None,
        });
    }
    let node = root.field("model")?;
    check_header(node, MODEL_FORMAT, MODEL_VERSION)?;
    Ok(SessionData {
        name,
        dataset: None,
        model: Some(model_from_node(node)?),
    })
}
