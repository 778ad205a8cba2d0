//! The model file (`primos.model`, version 1, SPEC §9): everything needed to generate, sample and
//! condition movements without the demonstrations. Floats round-trip bit-exactly.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::error::{Problem, Result};
use super::schema::{Node, document, text};
use primos_math::fit::context::ContextModel;
use primos_math::fit::pro_primos::DataUnits;
use primos_math::params::FitParams;
use primos_math::pro_primos::{ModelParts, ProPrimos};

pub const MODEL_FORMAT: &str = "primos.model";
pub const MODEL_VERSION: u32 = 1;

#[derive(Serialize)]
struct BasisDoc {
    n: usize,
    width: f64,
}

#[derive(Serialize)]
struct ModelDoc<'a> {
    format: &'static str,
    version: u32,
    dofs: &'a [String],
    basis: BasisDoc,
    ridge: f64,
    noise_var: f64,
    duration: f64,
    demos: usize,
    explained_variance: f64,
    total_variance: f64,
    eigenvalues: &'a [f64],
    mean_weights: &'a [f64],
    components: Vec<&'a [f64]>,
    mu_alpha: &'a [f64],
    sigma_alpha: Vec<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    context: Option<ContextDoc<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    units: Option<UnitsDoc<'a>>,
}

/// The `"units"` member (SPEC §11): the units the data were recorded in, a name per DoF, and
/// where they came from.
#[derive(Serialize)]
struct UnitsDoc<'a> {
    from: &'a str,
    dofs: &'a [String],
}

/// The `"context"` member (SPEC §13): the columns kept and dropped, their standardisation,
/// Σ_αc (a row per component), Σ_cc, ρ, and (ρ, leave-one-out error) over the grid when ρ was
/// chosen.
#[derive(Serialize)]
struct ContextDoc<'a> {
    columns: &'a [String],
    dropped: &'a [String],
    mean: &'a [f64],
    std: &'a [f64],
    sigma_ac: Vec<Vec<f64>>,
    sigma_cc: Vec<Vec<f64>>,
    ridge: f64,
    ridge_loo: Vec<[f64; 2]>,
}

impl<'a> From<&'a ContextModel> for ContextDoc<'a> {
    fn from(c: &'a ContextModel) -> Self {
        Self {
            columns: &c.kept,
            dropped: &c.dropped,
            mean: c.mean.as_slice(),
            std: c.std.as_slice(),
            sigma_ac: super::rows(&c.sigma_ac),
            sigma_cc: super::rows(&c.sigma_cc),
            ridge: c.ridge,
            ridge_loo: c.loo.iter().map(|&(r, e)| [r, e]).collect(),
        }
    }
}

/// A matrix of `rows` × `cols` numbers from an array of arrays.
fn matrix(node: Node<'_>, field: &str, rows: usize, cols: usize) -> Result<DMatrix<f64>> {
    let mut m = DMatrix::zeros(rows, cols);
    for (r, row) in node.array_of_len(field, rows)?.iter().enumerate() {
        for (c, v) in row.numbers_of_len(field, cols)?.into_iter().enumerate() {
            m[(r, c)] = v;
        }
    }
    Ok(m)
}

/// The context model of a `"context"` member, for a model of `nc` components.
fn context_from_node(node: Node<'_>, nc: usize) -> Result<ContextModel> {
    let kept = node.field("columns")?.strings("context.columns")?;
    let p = kept.len();
    let dropped = match node.optional("dropped") {
        Some(d) => d.strings("context.dropped")?,
        None => Vec::new(),
    };
    let loo = match node.optional("ridge_loo") {
        Some(l) => l
            .array("context.ridge_loo")?
            .iter()
            .map(|pair| {
                pair.numbers_of_len("context.ridge_loo[i]", 2)
                    .map(|v| (v[0], v[1]))
            })
            .collect::<Result<Vec<_>>>()?,
        None => Vec::new(),
    };
    let model = ContextModel {
        mean: DVector::from_vec(node.field("mean")?.numbers_of_len("context.mean", p)?),
        std: DVector::from_vec(node.field("std")?.numbers_of_len("context.std", p)?),
        sigma_ac: matrix(node.field("sigma_ac")?, "context.sigma_ac", nc, p)?,
        sigma_cc: matrix(node.field("sigma_cc")?, "context.sigma_cc", p, p)?,
        ridge: node.field("ridge")?.number("context.ridge")?,
        kept,
        dropped,
        loo,
    };
    model
        .check_shape(nc)
        .map_err(|e| node.error(Problem::Invalid(e)))?;
    Ok(model)
}

/// The units of a `"units"` member: every name one `--units` takes.
fn units_from_node(node: Node<'_>) -> Result<DataUnits> {
    let from = node.field("from")?.string("units.from")?.to_string();
    let dofs_node = node.field("dofs")?;
    let dofs = dofs_node.strings("units.dofs")?;
    if let Some(bad) = dofs
        .iter()
        .find(|u| !matches!(u.as_str(), "rad" | "deg" | "range"))
    {
        return Err(dofs_node.error(Problem::Table(format!(
            "units.dofs: '{bad}' is not a unit (rad, deg or range)"
        ))));
    }
    Ok(DataUnits { from, dofs })
}

/// Serializes a model (pretty-printed, DoF-major weight vectors).
pub fn model_to_json(model: &ProPrimos) -> Result<String> {
    let omega = model.components();
    let n = omega.nrows();
    let doc = ModelDoc {
        format: MODEL_FORMAT,
        version: MODEL_VERSION,
        dofs: model.dofs(),
        basis: BasisDoc {
            n: model.params().basis(),
            width: model.params().width(),
        },
        ridge: model.params().ridge(),
        noise_var: model.noise_var(),
        duration: model.duration(),
        demos: model.demo_count(),
        explained_variance: model.explained_variance(),
        total_variance: model.total_variance(),
        eigenvalues: model.eigenvalues(),
        mean_weights: model.mean_weights().as_slice(),
        components: (0..omega.ncols())
            .map(|c| &omega.as_slice()[c * n..(c + 1) * n])
            .collect(),
        mu_alpha: model.alpha_distribution().mean.as_slice(),
        sigma_alpha: super::rows(&model.alpha_distribution().cov),
        context: model.context().map(ContextDoc::from),
        units: model.units().map(|u| UnitsDoc {
            from: &u.from,
            dofs: &u.dofs,
        }),
    };
    super::to_json("model", &doc, true)
}

/// `true` when the bytes hold the quoted format name `"primos.model"`: a model file, before it is
/// parsed (the editor's drops and `render --trajectory` tell models from other JSON by it).
pub fn looks_like_model(bytes: &[u8]) -> bool {
    bytes
        .windows(MODEL_FORMAT.len() + 2)
        .any(|w| w[0] == b'"' && &w[1..w.len() - 1] == MODEL_FORMAT.as_bytes())
}

/// Reads a model file, checking format, version and every shape.
pub fn parse_model(file: &str, bytes: &[u8]) -> Result<ProPrimos> {
    let text = text(file, bytes)?;
    let json = document(file, text, MODEL_FORMAT, MODEL_VERSION)?;
    model_from_node(Node::new(file, &json))
}

/// The model of a `primos.model` document node (its header already checked).
pub(super) fn model_from_node(root: Node<'_>) -> Result<ProPrimos> {
    let dofs = root.field("dofs")?.dof_names()?;
    let basis = root.field("basis")?;
    let n = basis.field("n")?.count("basis.n")?;
    let width = basis.field("width")?.number("basis.width")?;
    let ridge_node = root.field("ridge")?;
    let ridge = ridge_node.number("ridge")?;
    // Sizes come from the file: check them against the data actually present before
    // allocating anything of that size.
    let mean_node = root.field("mean_weights")?;
    let mean_weights = mean_node.numbers("mean_weights")?;
    let dim = mean_weights.len();
    mean_node.expect_len(
        "mean_weights (basis n × DoFs)",
        n.saturating_mul(dofs.len()),
        dim,
    )?;
    let params =
        FitParams::new(n, Some(width), ridge).map_err(|e| basis.error(Problem::Invalid(e)))?;
    let comps_node = root.field("components")?;
    let comps = comps_node.array("components")?;
    let nc = comps.len();
    let mut components = DMatrix::zeros(dim, nc);
    for (c, node) in comps.iter().enumerate() {
        let v = node.numbers_of_len("components[i]", dim)?;
        components.set_column(c, &DVector::from_vec(v));
    }
    let sigma_node = root.field("sigma_alpha")?;
    let sigma_rows = sigma_node.array_of_len("sigma_alpha", nc)?;
    let mut sigma = DMatrix::zeros(nc, nc);
    for (r, node) in sigma_rows.iter().enumerate() {
        let row = node.numbers_of_len("sigma_alpha[i]", nc)?;
        for (c, v) in row.into_iter().enumerate() {
            sigma[(r, c)] = v;
        }
    }
    // a covariance: symmetric (to round-off, relative to its largest variance: off-diagonal
    // entries of a PCA's Σ_α are round-off themselves) with variances ≥ 0 on its diagonal
    let scale = (0..nc).map(|r| sigma[(r, r)].abs()).fold(0.0, f64::max);
    for r in 0..nc {
        if sigma[(r, r)] < 0.0 {
            return Err(sigma_rows[r].error(Problem::NegativeVariance {
                field: format!("sigma_alpha[{r}][{r}]"),
                value: sigma[(r, r)],
            }));
        }
        for c in 0..r {
            let (a, b) = (sigma[(r, c)], sigma[(c, r)]);
            if (a - b).abs() > 1e-9 * scale.max(a.abs()).max(b.abs()) {
                return Err(sigma_rows[r].error(Problem::NotSymmetric {
                    field: "sigma_alpha",
                    row: r,
                    column: c,
                    a,
                    b,
                }));
            }
        }
    }
    let eigen_node = root.field("eigenvalues")?;
    let eigenvalues = eigen_node.numbers_of_len("eigenvalues", nc)?;
    if let Some((i, &value)) = eigenvalues.iter().enumerate().find(|(_, v)| **v < 0.0) {
        return Err(
            eigen_node.array("eigenvalues")?[i].error(Problem::NegativeVariance {
                field: format!("eigenvalues[{i}]"),
                value,
            }),
        );
    }
    let parts = ModelParts {
        params,
        mean_weights: DVector::from_vec(mean_weights),
        eigenvalues,
        total_variance: root.field("total_variance")?.number("total_variance")?,
        mu_alpha: DVector::from_vec(root.field("mu_alpha")?.numbers_of_len("mu_alpha", nc)?),
        sigma_alpha: sigma,
        noise_var: root
            .optional("noise_var")
            .map_or(Ok(0.0), |n| n.number("noise_var"))?,
        duration: root.field("duration")?.number("duration")?,
        demos: root.optional("demos").map_or(Ok(0), |n| n.count("demos"))?,
        context: root
            .optional("context")
            .map(|c| context_from_node(c, nc))
            .transpose()?,
        units: root.optional("units").map(units_from_node).transpose()?,
        components,
        dofs,
    };
    ProPrimos::from_parts(parts).map_err(|e| root.error(Problem::Invalid(e)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use primos_math::synthetic::wave_dataset;

    #[test]
    fn round_trip_is_bit_exact() {
        let ds = wave_dataset(7, 3, 33).unwrap();
        let m = ProPrimos::fit(&ds, &FitParams::new(9, None, 1e-6).unwrap(), 4).unwrap();
        let text = model_to_json(&m).unwrap();
        let back = parse_model("m.json", text.as_bytes()).unwrap();
        assert_eq!(back, m);
        let bits = |p: &ProPrimos| -> Vec<u64> {
            p.components()
                .iter()
                .chain(p.alpha_distribution().cov.iter())
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(&back), bits(&m));
    }

    #[test]
    fn a_context_model_round_trips_bit_exactly_and_is_checked() {
        let ds = wave_dataset(9, 2, 25).unwrap();
        let names = vec!["a".to_string(), "b".to_string(), "flat".to_string()];
        let c = DMatrix::from_fn(9, 3, |i, j| match j {
            0 => (i as f64 * 0.7).sin() / 3.0,
            1 => 1.0 + i as f64 * 0.1,
            _ => 2.0,
        });
        let params = FitParams::new(5, None, 1e-6).unwrap();
        let m = ProPrimos::fit_with_contexts(&ds, &params, 2, &names, &c, None).unwrap();
        let text = model_to_json(&m).unwrap();
        let back = parse_model("m.json", text.as_bytes()).unwrap();
        assert_eq!(back, m);
        let (a, b) = (m.context().unwrap(), back.context().unwrap());
        let bits = |x: &ContextModel| -> Vec<u64> {
            x.sigma_ac
                .iter()
                .chain(x.sigma_cc.iter())
                .chain(x.loo.iter().map(|l| &l.1))
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(a), bits(b));
        assert_eq!(b.dropped, ["flat"]);
        let e = parse_model(
            "m.json",
            text.replace("\"std\": [", "\"std\": [-1.0, ").as_bytes(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("has 3 value(s) but 2 are expected"), "{e}");
        let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
        let mut d = doc.clone();
        d["context"]["std"][0] = 0.0.into();
        let e = parse_model("m.json", d.to_string().as_bytes())
            .unwrap_err()
            .to_string();
        assert!(e.contains("the std of column 'a' is 0"), "{e}");
    }

    #[test]
    fn shape_errors_point_at_members() {
        let ds = wave_dataset(4, 1, 20).unwrap();
        let m = ProPrimos::fit(&ds, &FitParams::new(3, None, 1e-6).unwrap(), 2).unwrap();
        let text = model_to_json(&m)
            .unwrap()
            .replace("\"mu_alpha\": [", "\"mu_alpha\": [1.0, ");
        let e = parse_model("m.json", text.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("\"mu_alpha\" has 3 value(s) but 2 are expected") && e.contains("line"),
            "{e}"
        );
        let e = parse_model("m.json", br#"{"format":"primos.model","version":7}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("newer"), "{e}");
    }

    #[test]
    fn a_covariance_that_is_none_is_refused() {
        let ds = wave_dataset(6, 2, 20).unwrap();
        let m = ProPrimos::fit(&ds, &FitParams::new(4, None, 1e-6).unwrap(), 2).unwrap();
        let doc: serde_json::Value = serde_json::from_str(&model_to_json(&m).unwrap()).unwrap();
        let edited = |edit: &dyn Fn(&mut serde_json::Value)| {
            let mut d = doc.clone();
            edit(&mut d);
            parse_model("m.json", d.to_string().as_bytes())
                .unwrap_err()
                .to_string()
        };
        let s10 = doc["sigma_alpha"][1][0].as_f64().unwrap();
        let e = edited(&|d| d["sigma_alpha"][1][0] = (s10 * 2.0 + 1.0).into());
        assert!(
            e.contains("\"sigma_alpha\" is not symmetric: [1][0] is"),
            "{e}"
        );
        let e = edited(&|d| d["sigma_alpha"][0][0] = (-1.0).into());
        assert!(
            e.contains("\"sigma_alpha[0][0]\" is -1: a variance cannot be negative"),
            "{e}"
        );
        let e = edited(&|d| d["eigenvalues"][1] = (-0.5).into());
        assert!(
            e.contains("\"eigenvalues[1]\" is -0.5: a variance cannot be negative"),
            "{e}"
        );
        // round-off asymmetry is no reason to refuse a file
        // round-off asymmetry is no reason to refuse a file, measured against the largest
        // variance: an off-diagonal entry near 0 may differ from its mirror by a round-off
        let top = doc["sigma_alpha"][0][0].as_f64().unwrap();
        let mut d = doc.clone();
        d["sigma_alpha"][1][0] = (s10 + 1e-13 * top).into();
        assert!(parse_model("m.json", d.to_string().as_bytes()).is_ok());
        d["sigma_alpha"][1][0] = (1e-13 * top).into();
        d["sigma_alpha"][0][1] = (-1e-13 * top).into();
        let back = parse_model("m.json", d.to_string().as_bytes());
        assert!(back.is_ok(), "{:?}", back.err());
    }
}
