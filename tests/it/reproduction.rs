//! `docs/reproduction.md` against the code: every table marked `<!-- checked: … -->` there is
//! recomputed here with the command it names, on `../shared/datasets/mocap_143`, and must equal
//! the document (skipped with a message when the data are absent).

use crate::common;

use std::path::{Path, PathBuf};

const DOC: &str = include_str!("../../docs/reproduction.md");

/// A checked table: the command after `checked:`, the header's cells and the body rows (cells
/// trimmed).
struct Table {
    command: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn cells(line: &str) -> Vec<String> {
    line.trim_matches('|')
        .split('|')
        .map(|c| c.trim().to_string())
        .collect()
}

fn checked_tables() -> Vec<Table> {
    let mut out = Vec::new();
    let mut lines = DOC.lines();
    while let Some(line) = lines.next() {
        let Some(command) = line
            .strip_prefix("<!-- checked: ")
            .and_then(|l| l.strip_suffix(" -->"))
        else {
            continue;
        };
        let table: Vec<Vec<String>> = lines
            .by_ref()
            .take_while(|l| !l.starts_with("<!-- end -->"))
            .filter(|l| l.starts_with('|'))
            .map(cells)
            .collect();
        out.push(Table {
            command: command.to_string(),
            header: table.first().cloned().unwrap_or_default(),
            rows: table.into_iter().skip(2).collect(), // the header and its rule
        });
    }
    out
}

fn mocap_143() -> Option<PathBuf> {
    let dir = common::datasets()?.join("mocap_143");
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipped: no {} (the reproduction needs it)", dir.display());
        None
    }
}

/// The command's words with the data folder where the document writes `../shared/datasets/…`.
fn words(command: &str, data: &Path) -> Vec<String> {
    command
        .split_whitespace()
        .map(|w| {
            if w == "../shared/datasets/mocap_143" {
                data.display().to_string()
            } else {
                w.to_string()
            }
        })
        .collect()
}

/// `$COLS` of the document: every channel but the root's six (the header after `t` and them).
fn cols(data: &Path) -> String {
    let text = std::fs::read_to_string(data.join("demo_000.csv")).unwrap();
    let header = text.lines().next().unwrap().trim_end_matches('\r');
    header.split(',').skip(7).collect::<Vec<_>>().join(",")
}

fn run_json(args: &[String]) -> serde_json::Value {
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = common::primos(&refs);
    assert!(out.status.success(), "{refs:?}: {}", common::stderr(&out));
    serde_json::from_str(&common::stdout(&out)).unwrap()
}

/// Runs a command that writes into `--out DIR` and reads `file` of it as JSON.
fn run_out(args: &[String], file: &str) -> serde_json::Value {
    let out = tempfile::tempdir().unwrap();
    let mut args = args.to_vec();
    args.extend(["--out".into(), out.path().display().to_string()]);
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = common::primos(&refs);
    assert!(o.status.success(), "{refs:?}: {}", common::stderr(&o));
    serde_json::from_str(&std::fs::read_to_string(out.path().join(file)).unwrap()).unwrap()
}

/// A count as the document writes it: a number, or – for none.
fn count(v: &serde_json::Value) -> String {
    v.as_u64().map_or("–".to_string(), |n| n.to_string())
}

/// A step table of the paper: (NRMSE, parameters) rows of the pgfplots source, `nan` rows left out.
type Curve = Vec<(f64, f64)>;

/// The two step tables of the paper's Fig. 3(b): PriMos, CPCA.
fn paper_curves(tex: &str) -> (Curve, Curve) {
    let start = tex
        .find("title={(b) MoCap Dataset}")
        .expect("the paper's Fig. 3(b)");
    let mut tables = tex[start..].split("table {%").skip(1).map(|t| {
        let body = t.split("};").next().unwrap_or("");
        body.lines()
            .filter_map(|l| {
                let mut it = l.split_whitespace();
                let x = it.next()?.parse::<f64>().ok()?;
                let y = it.next()?.parse::<f64>().ok()?;
                y.is_finite().then_some((x, y))
            })
            .collect::<Vec<_>>()
    });
    let primos = tables.next().expect("the PriMos table");
    let cpca = tables.next().expect("the CPCA table");
    (primos, cpca)
}

/// The NRMSE a curve of the paper reaches with `params` parameters: the smallest NRMSE of its
/// table that needs no more.
fn reading(curve: &[(f64, f64)], params: usize) -> f64 {
    curve
        .iter()
        .filter(|(_, y)| *y <= params as f64)
        .map(|(x, _)| *x)
        .fold(f64::INFINITY, f64::min)
}

fn paper() -> Option<(Curve, Curve)> {
    let file = common::datasets()?.join("../paper/paper.tex");
    match std::fs::read_to_string(&file) {
        Ok(tex) => Some(paper_curves(&tex)),
        Err(_) => {
            eprintln!(
                "skipped: no paper at {} (its curves are read from it)",
                file.display()
            );
            None
        }
    }
}

/// The command's arguments with a row's `ARGS` cell in place of the word `ARGS`.
fn with_row_args(args: &[String], extra: &str, data: &Path) -> Vec<String> {
    let mut out: Vec<String> = args.iter().filter(|a| *a != "ARGS").cloned().collect();
    for w in extra.trim_matches('`').split_whitespace() {
        out.push(if w == "$COLS" {
            cols(data)
        } else {
            w.to_string()
        });
    }
    out
}

/// One PriMos row of an evaluation by its component count.
fn primos_row(v: &serde_json::Value, k: usize) -> &serde_json::Value {
    v["primos"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["components"].as_u64() == Some(k as u64))
        .unwrap_or_else(|| panic!("no PriMos row with {k} components"))
}

/// A cell of a variant table from its header: "ProMP", "n_c = K" or "bound, n_c = K".
fn variant_cell(v: &serde_json::Value, column: &str) -> String {
    let f = |x: &serde_json::Value| format!("{:.4}", x.as_f64().unwrap());
    if column == "ProMP" {
        return f(&v["promp"]["nrmse"]);
    }
    let (key, k) = match column.strip_prefix("bound, n_c = ") {
        Some(k) => ("bound", k),
        None => ("nrmse", column.strip_prefix("n_c = ").expect(column)),
    };
    f(&primos_row(v, k.parse().unwrap())[key])
}

fn ratio(a: f64, b: f64) -> String {
    format!("{:.2}", a / b)
}

#[test]
fn the_document_has_its_checked_tables() {
    let tables = checked_tables();
    assert_eq!(tables.len(), 9);
    assert_eq!(tables[0].header[0], "NRMSE");
    assert_eq!(tables[0].rows.len(), 8);
    assert_eq!(tables[2].header[0], "n_c");
    assert_eq!(tables[2].rows.len(), 18);
    assert!(tables.iter().all(|t| t.rows.len() >= 3));
}

#[test]
fn the_paper_is_read_as_the_shipped_reference() {
    // the per-count readings come from the same tables as assets/reference/paper_fig3b.csv
    let Some((primos, cpca)) = paper() else {
        return;
    };
    let reference = include_str!("../../assets/reference/paper_fig3b.csv");
    // a threshold's count is the one at the first grid NRMSE at or above it
    let needed = |curve: &[(f64, f64)], x: f64| {
        curve
            .iter()
            .filter(|(g, _)| *g >= x)
            .fold((f64::INFINITY, f64::NAN), |best, &p| {
                if p.0 < best.0 { p } else { best }
            })
            .1
    };
    let lines: Vec<&str> = reference
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("nrmse"))
        .collect();
    assert_eq!(lines.len(), 8);
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|c| c.trim().parse().unwrap()).collect();
        assert_eq!(needed(&primos, v[0]), v[1], "PriMos at {}", v[0]);
        assert_eq!(needed(&cpca, v[0]), v[2], "CPCA at {}", v[0]);
    }
}

#[test]
fn the_reproduction_document_matches_the_code() {
    let Some(data) = mocap_143() else { return };
    let Some((paper_primos, paper_cpca)) = paper() else {
        return;
    };
    let mut experiments = std::collections::HashMap::new();
    for Table {
        command,
        header,
        rows,
    } in checked_tables()
    {
        let args = words(&command, &data);
        let at = format!("the table after \"checked: {command}\"");
        match (args[0].as_str(), header[0].as_str()) {
            ("experiment", "CPCA width") => {
                for row in &rows {
                    let doc = run_out(&with_row_args(&args, &row[1], &data), "experiment.json");
                    let reference = doc["reference"]["rows"].as_array().unwrap();
                    let thresholds: Vec<String> = reference
                        .iter()
                        .map(|r| r["nrmse"].as_f64().unwrap().to_string())
                        .collect();
                    assert_eq!(thresholds, header[2..], "the columns of {at}");
                    let got: Vec<String> = reference.iter().map(|r| count(&r["cpca"])).collect();
                    assert_eq!(got, row[2..], "the row \"{}\" of {at}", row[0]);
                }
            }
            ("experiment", first) => {
                let doc = experiments
                    .entry(command.clone())
                    .or_insert_with(|| run_out(&args, "experiment.json"));
                let got: Vec<Vec<String>> = if first == "NRMSE" {
                    doc["reference"]["rows"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|r| {
                            vec![
                                r["nrmse"].as_f64().unwrap().to_string(),
                                count(&r["primos_reference"]),
                                count(&r["primos"]),
                                count(&r["cpca_reference"]),
                                count(&r["cpca"]),
                            ]
                        })
                        .collect()
                } else {
                    assert_eq!(first, "parameters", "{at}");
                    rows.iter()
                        .map(|row| {
                            let p: usize = row[0].parse().unwrap();
                            let theirs = reading(&paper_cpca, p);
                            let ours = doc["cpca_front"]
                                .as_array()
                                .unwrap()
                                .iter()
                                .filter(|f| f["params"].as_u64().unwrap() <= p as u64)
                                .map(|f| f["nrmse"].as_f64().unwrap())
                                .fold(f64::INFINITY, f64::min);
                            let bound = doc["evaluation"]["primos"]
                                .as_array()
                                .unwrap()
                                .iter()
                                .find(|r| r["components"].as_u64() == Some(p as u64))
                                .map(|r| r["bound"].as_f64().unwrap());
                            let mut out = vec![
                                row[0].clone(),
                                format!("{theirs:.3}"),
                                format!("{ours:.3}"),
                                ratio(theirs, ours),
                            ];
                            match bound {
                                Some(b) => out.extend([format!("{b:.3}"), ratio(theirs, b)]),
                                None => out.extend(["–".into(), "–".into()]),
                            }
                            out
                        })
                        .collect()
                };
                assert_eq!(got, rows, "{at}");
            }
            ("eval", "n_c") => {
                let v = run_json(&args);
                let got: Vec<Vec<String>> = v["primos"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|r| {
                        let k = r["components"].as_u64().unwrap() as usize;
                        let theirs = reading(&paper_primos, k);
                        let (ours, bound) =
                            (r["nrmse"].as_f64().unwrap(), r["bound"].as_f64().unwrap());
                        vec![
                            k.to_string(),
                            format!("{theirs:.3}"),
                            format!("{ours:.3}"),
                            ratio(theirs, ours),
                            format!("{bound:.3}"),
                            ratio(theirs, bound),
                        ]
                    })
                    .collect();
                assert_eq!(got, rows, "{at}");
            }
            ("eval", _) if args.iter().any(|a| a == "ARGS") => {
                for row in &rows {
                    let v = run_json(&with_row_args(&args, &row[1], &data));
                    let got: Vec<String> =
                        header[2..].iter().map(|c| variant_cell(&v, c)).collect();
                    assert_eq!(got, row[2..], "the row \"{}\" ({}) of {at}", row[0], row[1]);
                }
            }
            ("figures", _) => {
                let doc = run_out(&args, "samples.json");
                let all: Vec<&str> = doc["all_dofs"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| v.as_str().unwrap())
                    .collect();
                let drawn: Vec<usize> = doc["dofs"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|v| all.iter().position(|a| *a == v.as_str().unwrap()).unwrap())
                    .collect();
                let f = |v: &serde_json::Value| v.as_f64().unwrap();
                let mut got: Vec<Vec<String>> = doc["methods"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|m| {
                        let mut row = vec![
                            m["name"].as_str().unwrap().to_string(),
                            format!("{:.3}", f(&m["outside_any"])),
                        ];
                        for &j in &drawn {
                            row.push(format!("{:.2}", f(&m["range"][j])));
                            row.push(format!("{:.3}", f(&m["outside"][j])));
                        }
                        row
                    })
                    .collect();
                let mut demos = vec!["demonstrations".to_string(), "–".to_string()];
                for &j in &drawn {
                    demos.push(format!("{:.2}", f(&doc["demonstrations_range"][j])));
                    demos.push("–".to_string());
                }
                got.push(demos);
                assert_eq!(got, rows, "{at}");
            }
            (verb, first) => panic!("no check for the command {verb} with a table of {first}"),
        }
    }
}
