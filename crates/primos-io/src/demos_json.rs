//! The `primos.demonstrations` JSON format (SPEC §1), read and written: DoF names and every
//! demonstration's time and values. Below the dataset assembly (`demos`) and sessions, which embed it.

use nalgebra::DMatrix;
use serde::Serialize;

use super::error::{Problem, Result};
use super::schema::{Node, document, text};
use primos_math::{Dataset, Demonstration};

/// The file name without its folder and extension: a demonstration's default name.
pub(crate) fn stem(file: &str) -> String {
    let base = file.rsplit(['/', '\\']).next().unwrap_or(file);
    match base.rsplit_once('.') {
        Some((s, _)) if !s.is_empty() => s.to_string(),
        _ => base.to_string(),
    }
}

/// Format name of demonstration files.
pub const DEMOS_FORMAT: &str = "primos.demonstrations";
/// Newest version of [`DEMOS_FORMAT`] this build reads and writes.
pub const DEMOS_VERSION: u32 = 1;

/// Reads a `primos.demonstrations` JSON document.
pub fn parse_demos_json(file: &str, bytes: &[u8]) -> Result<(Vec<String>, Vec<Demonstration>)> {
    let text = text(file, bytes)?;
    let json = document(file, text, DEMOS_FORMAT, DEMOS_VERSION)?;
    demos_from_node(file, Node::new(file, &json))
}

/// The DoF names and demonstrations of a `primos.demonstrations` document node (its header
/// already checked).
pub(super) fn demos_from_node(
    file: &str,
    root: Node<'_>,
) -> Result<(Vec<String>, Vec<Demonstration>)> {
    let dofs = root.field("dofs")?.dof_names()?;
    let d = dofs.len();
    let list = root.field("demonstrations")?;
    let mut demos = Vec::new();
    for (idx, node) in list.array("demonstrations")?.into_iter().enumerate() {
        let name = match node.optional("name") {
            Some(n) => n.string("name")?.to_string(),
            None => format!("{}_{idx}", stem(file)),
        };
        let q_node = node.field("q")?;
        let rows = q_node.array("q")?;
        if rows.len() < 2 {
            return Err(q_node.error(Problem::TooFewRows { rows: rows.len() }));
        }
        let mut values = Vec::with_capacity(rows.len() * d);
        for row in &rows {
            let items = row.array_of_len("q row", d)?;
            for it in items {
                values.push(it.number("q value")?);
            }
        }
        let t = match node.optional("t") {
            Some(t_node) => {
                let t = t_node.times("t")?;
                t_node.expect_len("t", rows.len(), t.len())?;
                t
            }
            // SPEC §1: t_k = k, k = 1…T
            None => (1..=rows.len()).map(|k| k as f64).collect(),
        };
        let q = DMatrix::from_row_slice(rows.len(), d, &values);
        let task = match node.optional("task") {
            Some(n) => Some(n.string("task")?.to_string()),
            None => None,
        };
        let demo = Demonstration::new(name, t, q).map_err(|e| node.error(Problem::Invalid(e)))?;
        demos.push(demo.with_task(task));
    }
    if demos.is_empty() {
        return Err(list.error(Problem::NoDemonstrations));
    }
    Ok((dofs, demos))
}
#[derive(Serialize)]
struct DemosDoc<'a> {
    format: &'static str,
    version: u32,
    dofs: &'a [String],
    demonstrations: Vec<DemoDoc<'a>>,
}

#[derive(Serialize)]
struct DemoDoc<'a> {
    name: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    task: Option<&'a str>,
    t: &'a [f64],
    q: Vec<Vec<f64>>,
}

/// Writes a dataset as a `primos.demonstrations` JSON document.
pub fn demos_to_json(dataset: &Dataset) -> Result<String> {
    let doc = DemosDoc {
        format: DEMOS_FORMAT,
        version: DEMOS_VERSION,
        dofs: dataset.dofs(),
        demonstrations: dataset
            .demos()
            .iter()
            .map(|d| DemoDoc {
                name: d.name(),
                task: d.task(),
                t: d.t(),
                q: super::rows(d.q()),
            })
            .collect(),
    };
    super::to_json("demonstrations", &doc, false)
}
