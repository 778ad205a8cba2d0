//! `docs/reproduction.md` against the code: every table marked `<!-- checked: … -->` there is
//! recomputed here with the command it names, on `../shared/datasets/mocap_143`, and must equal
//! the document (skipped with a message when the data are absent).

mod common;

use std::path::{Path, PathBuf};

const DOC: &str = include_str!("../docs/reproduction.md");

/// The checked tables: the command after `checked:` and the body rows (cells trimmed).
fn checked_tables() -> Vec<(String, Vec<Vec<String>>)> {
    let mut out = Vec::new();
    let mut lines = DOC.lines();
    while let Some(line) = lines.next() {
        let Some(command) = line
            .strip_prefix("<!-- checked: ")
            .and_then(|l| l.strip_suffix(" -->"))
        else {
            continue;
        };
        let rows: Vec<Vec<String>> = lines
            .by_ref()
            .take_while(|l| !l.starts_with("<!-- end -->"))
            .filter(|l| l.starts_with('|'))
            .skip(2) // the header and its rule
            .map(|l| {
                l.trim_matches('|')
                    .split('|')
                    .map(|c| c.trim().to_string())
                    .collect()
            })
            .collect();
        out.push((command.to_string(), rows));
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

#[test]
fn the_document_has_its_checked_tables() {
    let tables = checked_tables();
    assert_eq!(tables.len(), 4, "{tables:?}");
    assert_eq!(tables[0].1.len(), 8);
    assert!(tables[1].1.len() >= 5);
}

#[test]
fn the_reproduction_document_matches_the_code() {
    let Some(data) = mocap_143() else { return };
    for (command, rows) in checked_tables() {
        let args = words(&command, &data);
        match args[0].as_str() {
            "experiment" => {
                let doc = run_out(&args, "experiment.json");
                let got: Vec<Vec<String>> = doc["reference"]["rows"]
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
                    .collect();
                assert_eq!(got, rows, "the table after \"checked: {command}\"");
            }
            "eval" => {
                for row in &rows {
                    let extra = row[1].trim_matches('`');
                    let mut args = args.clone();
                    args.retain(|a| a != "ARGS");
                    for w in extra.split_whitespace() {
                        args.push(if w == "$COLS" {
                            cols(&data)
                        } else {
                            w.to_string()
                        });
                    }
                    let v = run_json(&args);
                    let mut got = vec![format!("{:.4}", v["promp"]["nrmse"].as_f64().unwrap())];
                    for r in v["primos"].as_array().unwrap() {
                        got.push(format!("{:.4}", r["nrmse"].as_f64().unwrap()));
                    }
                    assert_eq!(got, row[2..], "the row \"{}\" ({extra})", row[0]);
                }
            }
            "figures" => {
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
                let got: Vec<Vec<String>> = doc["methods"]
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
                assert_eq!(got, rows, "the table after \"checked: {command}\"");
            }
            other => panic!("no check for the command {other}"),
        }
    }
}
