//! The trajectories file (`primos.trajectories`, version 1, SPEC §9): one time grid, several named
//! trajectories (the mean, a chosen α, samples, conditioned ones), each with its α when it has one.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::error::{Problem, Result};
use super::schema::{Node, document, text};

pub const TRAJECTORIES_FORMAT: &str = "primos.trajectories";
pub const TRAJECTORIES_VERSION: u32 = 1;

/// A named trajectory on the shared grid: q is T×d.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedTrajectory {
    pub name: String,
    pub alpha: Option<DVector<f64>>,
    pub q: DMatrix<f64>,
}

/// Everything a trajectories file holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectories {
    pub dofs: Vec<String>,
    pub t: Vec<f64>,
    pub trajectories: Vec<NamedTrajectory>,
}

#[derive(Serialize)]
struct Doc<'a> {
    format: &'static str,
    version: u32,
    dofs: &'a [String],
    t: &'a [f64],
    trajectories: Vec<TrajDoc<'a>>,
}

#[derive(Serialize)]
struct TrajDoc<'a> {
    name: &'a str,
    alpha: Option<&'a [f64]>,
    q: Vec<Vec<f64>>,
}

/// Serializes trajectories.
pub fn trajectories_to_json(t: &Trajectories) -> Result<String> {
    let doc = Doc {
        format: TRAJECTORIES_FORMAT,
        version: TRAJECTORIES_VERSION,
        dofs: &t.dofs,
        t: &t.t,
        trajectories: t
            .trajectories
            .iter()
            .map(|tr| TrajDoc {
                name: &tr.name,
                alpha: tr.alpha.as_ref().map(|a| a.as_slice()),
                q: super::rows(&tr.q),
            })
            .collect(),
    };
    super::to_json("trajectories", &doc, false)
}

/// Reads a trajectories file back.
pub fn parse_trajectories(file: &str, bytes: &[u8]) -> Result<Trajectories> {
    let text = text(file, bytes)?;
    let json = document(file, text, TRAJECTORIES_FORMAT, TRAJECTORIES_VERSION)?;
    let root = Node::new(file, &json);
    let dofs = root.field("dofs")?.strings("dofs")?;
    let t = root.field("t")?.numbers("t")?;
    let mut trajectories = Vec::new();
    for node in root.field("trajectories")?.array("trajectories")? {
        let name = node.field("name")?.string("name")?.to_string();
        let alpha = node
            .optional("alpha")
            .map(|a| a.numbers("alpha"))
            .transpose()?
            .map(DVector::from_vec);
        let q_node = node.field("q")?;
        let rows = q_node.array("q")?;
        if rows.len() != t.len() {
            return Err(q_node.error(Problem::WrongLength {
                field: "q".into(),
                expected: t.len(),
                got: rows.len(),
            }));
        }
        let mut values = Vec::with_capacity(rows.len() * dofs.len());
        for row in rows {
            values.extend(row.numbers_of_len("q row", dofs.len())?);
        }
        trajectories.push(NamedTrajectory {
            name,
            alpha,
            q: DMatrix::from_row_slice(t.len(), dofs.len(), &values),
        });
    }
    Ok(Trajectories {
        dofs,
        t,
        trajectories,
    })
}

/// What `primos sample` (SPEC §8) draws: one α, `count` seeded samples, or the mean; on a
/// uniform grid of `steps` over `duration` (default: the model's), conditioned on `vias`.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleRequest {
    pub steps: usize,
    pub duration: Option<f64>,
    pub vias: Vec<crate::math::conditioning::ViaPoint>,
    pub alpha: Option<Vec<f64>>,
    pub count: Option<usize>,
    pub seed: u64,
}

/// The trajectories of a [`SampleRequest`]; natively and in a browser the same seed gives the
/// same bits.
pub fn sample_trajectories(
    model: &crate::math::ProPrimos,
    request: &SampleRequest,
) -> std::result::Result<Trajectories, crate::math::MathError> {
    use crate::math::rng::Rng;
    use crate::math::trajectory::TimeGrid;
    let grid = TimeGrid::uniform(request.duration.unwrap_or(model.duration()), request.steps)?;
    let dist = if request.vias.is_empty() {
        model.alpha_distribution().clone()
    } else {
        model.condition(model.alpha_distribution(), &request.vias)?
    };
    let synth = model.synthesizer(grid.phases());
    let alphas: Vec<(String, DVector<f64>)> = match (&request.alpha, request.count) {
        (Some(alpha), _) => vec![("alpha".into(), DVector::from_vec(alpha.clone()))],
        (None, Some(n)) => model
            .sample(&dist, &mut Rng::new(request.seed), n)
            .into_iter()
            .enumerate()
            .map(|(i, al)| (format!("sample_{i}"), al))
            .collect(),
        (None, None) => vec![("mean".into(), dist.mean.clone())],
    };
    let trajectories = alphas
        .into_iter()
        .map(|(name, alpha)| {
            let q = synth.trajectory(&model.weights(&alpha)?)?;
            Ok(NamedTrajectory {
                name,
                alpha: Some(alpha),
                q,
            })
        })
        .collect::<std::result::Result<Vec<_>, crate::math::MathError>>()?;
    Ok(Trajectories {
        dofs: model.dofs().to_vec(),
        t: grid.t().to_vec(),
        trajectories,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_bit_exact() {
        let t = Trajectories {
            dofs: vec!["a".into(), "b".into()],
            t: vec![0.0, 0.1, 0.2],
            trajectories: vec![
                NamedTrajectory {
                    name: "mean".into(),
                    alpha: None,
                    q: DMatrix::from_fn(3, 2, |r, c| (r as f64 + 0.1) / (c as f64 + 3.0)),
                },
                NamedTrajectory {
                    name: "sample_0".into(),
                    alpha: Some(DVector::from_vec(vec![0.1, -2.0 / 3.0])),
                    q: DMatrix::from_fn(3, 2, |r, c| (r * c) as f64 * 1e-17),
                },
            ],
        };
        let text = trajectories_to_json(&t).unwrap();
        assert!(text.contains("\"alpha\":null"));
        assert_eq!(parse_trajectories("t.json", text.as_bytes()).unwrap(), t);
    }
}
