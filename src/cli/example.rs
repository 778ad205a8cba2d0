//! `primos example NAME -o DIR`: the built-in demonstration sets written as files, so that
//! every example of the documentation runs on a clone — `pouring` (the editor's own set) and
//! `reach` (reaches made on the built-in Panda, with each reach's target in `contexts.csv`).

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};

use super::CliError;
use crate::io::contexts::CONTEXTS_FILE;
use crate::io::files::{Inputs, create_output_dir, write_text};
use crate::math::Dataset;
use crate::math::synthetic::{POURING_DEMOS, REACH_DEMOS, pouring_dataset, reach_dataset};
use crate::robot::panda::{REACH_LINK, reach_targets};

#[derive(Args, Debug)]
pub struct ExampleArgs {
    /// Which set: `pouring` (16 pourings of the Panda's 7 joints, 4 s; the editor's built-in
    /// set) or `reach` (24 reaches of the built-in Panda from its home pose, 1.6–2.4 s, with
    /// contexts.csv: each reach's target x, y, z — where panda_hand_tcp ends, in the robot's world
    /// frame, metres).
    #[arg(value_enum, value_name = "NAME")]
    name: Example,
    /// The folder to write (made if missing): a CSV file per demonstration, and contexts.csv for
    /// `reach`. A folder that holds other .csv or .json files is refused: they would join the set
    /// when the folder is read.
    #[arg(short, long, value_name = "DIR")]
    output: PathBuf,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, ValueEnum)]
enum Example {
    Pouring,
    Reach,
}

/// The CSV text of the targets: a `demo` column and x, y, z (SPEC §13).
fn contexts_csv(dataset: &Dataset, targets: &[[f64; 3]]) -> String {
    let mut out = String::from("demo,x,y,z\n");
    for (demo, [x, y, z]) in dataset.demos().iter().zip(targets) {
        out.push_str(&format!("{},{x},{y},{z}\n", demo.name()));
    }
    out
}

/// Refuses `dir` when it holds a .csv or .json file that is not one of `ours`.
fn refuse_foreign_files(dir: &Path, ours: &[String]) -> Result<(), CliError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(()); // not there yet (or unreadable: creating it says why)
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let lower = name.to_ascii_lowercase();
        let data = lower.ends_with(".csv") || lower.ends_with(".json");
        if data && !ours.contains(&name) {
            return Err(CliError::Usage(format!(
                "{}: holds {name}, which is not part of the example; reading the folder would \
                 take it as a demonstration too: choose an empty folder",
                dir.display()
            )));
        }
    }
    Ok(())
}

pub fn run(a: &ExampleArgs) -> Result<(), CliError> {
    let (dataset, targets) = match a.name {
        Example::Pouring => (pouring_dataset(POURING_DEMOS)?, None),
        Example::Reach => {
            let set = reach_dataset(REACH_DEMOS)?;
            let targets = reach_targets(&set)?;
            (set, Some(targets))
        }
    };
    let mut files: Vec<String> = dataset
        .demos()
        .iter()
        .map(|d| format!("{}.csv", d.name()))
        .collect();
    if targets.is_some() {
        files.push(CONTEXTS_FILE.to_string());
    }
    refuse_foreign_files(&a.output, &files)?;
    create_output_dir(&a.output)?;
    let inputs = Inputs::new();
    for (demo, file) in dataset.demos().iter().zip(&files) {
        let text = crate::io::csv::demo_to_csv(dataset.dofs(), demo);
        write_text(&a.output.join(file), &text, &inputs)?;
    }
    let dir = a.output.display();
    match targets {
        None => eprintln!(
            "primos: {} pouring demonstrations of the Panda's 7 joints → {dir}\n  try: primos editor {dir}",
            dataset.len()
        ),
        Some(targets) => {
            let text = contexts_csv(&dataset, &targets);
            write_text(&a.output.join(CONTEXTS_FILE), &text, &inputs)?;
            eprintln!(
                "primos: {} reaches of the built-in Panda → {dir}, their targets (where {REACH_LINK} \
                 ends, x, y, z in metres) in {CONTEXTS_FILE}\n  try: primos editor {dir} \
                 --context-position x,y,z",
                dataset.len()
            );
        }
    }
    Ok(())
}
