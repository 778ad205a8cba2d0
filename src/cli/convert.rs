//! `primos convert`: any DATA (CSV, JSON, LeRobot, ROS 2 bags) written as a folder of CSV files,
//! one per demonstration, or as one `primos.demonstrations` JSON file (by the output's
//! extension), so that a user can take their demonstrations anywhere.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use clap::Args;

use super::CliError;
use super::options::data::DataArgs;
use crate::io::files::{Inputs, create_output_dir, write_text};

#[derive(Args, Debug)]
pub struct ConvertArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Where to write: a name ending in .json is one primos.demonstrations file (tasks kept);
    /// anything else a folder of CSV files, one per demonstration (NAME.csv).
    #[arg(short, long, value_name = "OUT")]
    output: PathBuf,
}

/// A demonstration's name as a file name: characters other than letters, digits, `-`, `_` and
/// `.` become `_`, and a name taken already gets `_2`, `_3`, ….
fn file_name(name: &str, taken: &mut HashSet<String>) -> String {
    let base: String = name
        .chars()
        .map(
            |c| match c.is_alphanumeric() || matches!(c, '-' | '_' | '.') {
                true => c,
                false => '_',
            },
        )
        .collect();
    let base = match base.trim_start_matches('.') {
        "" => "demonstration".to_string(),
        b => b.to_string(),
    };
    let mut candidate = base.clone();
    let mut n = 2;
    while !taken.insert(candidate.to_ascii_lowercase()) {
        candidate = format!("{base}_{n}");
        n += 1;
    }
    candidate
}

fn is_json(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

pub fn run(a: &ConvertArgs) -> Result<(), CliError> {
    let data = a.data.resolve()?;
    let json = is_json(&a.output);
    if json {
        data.refuse_overwriting(&a.output)?;
    } else {
        data.refuse_output_folder(&a.output)?;
    }
    let inputs = Inputs::new();
    let dataset = data.load(&inputs)?;
    if json {
        write_text(&a.output, &crate::io::demos_to_json(&dataset)?, &inputs)?;
    } else {
        let mut taken = HashSet::new();
        let paths: Vec<PathBuf> = dataset
            .demos()
            .iter()
            .map(|demo| {
                a.output
                    .join(format!("{}.csv", file_name(demo.name(), &mut taken)))
            })
            .collect();
        // every target checked before the first is written: a refusal leaves the folder as it was
        inputs.refuse_as_outputs(paths.iter().map(PathBuf::as_path))?;
        create_output_dir(&a.output)?;
        for (demo, path) in dataset.demos().iter().zip(&paths) {
            write_text(
                path,
                &crate::io::csv::demo_to_csv(dataset.dofs(), demo),
                &inputs,
            )?;
        }
    }
    eprintln!(
        "primos: {} demonstrations, {} DoFs → {}",
        dataset.len(),
        dataset.dof_count(),
        a.output.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demonstration_names_become_distinct_file_names() {
        let mut taken = HashSet::new();
        assert_eq!(file_name("episode_000001", &mut taken), "episode_000001");
        assert_eq!(file_name("a/b c", &mut taken), "a_b_c");
        assert_eq!(file_name("a?b c", &mut taken), "a_b_c_2");
        assert_eq!(file_name("..", &mut taken), "demonstration");
        assert_eq!(file_name("Episode_000001", &mut taken), "Episode_000001_2");
    }
}
