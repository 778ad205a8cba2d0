//! The demonstrations a command reads: DATA and the fit settings (`DataArgs`), the LeRobot, bag
//! and motion-capture readers' choices (`FormatArgs`), the preparation before a comparison
//! (`PrepArgs`) and `--nrmse` — and [`Data`], what they resolve to before any file is read.

use std::path::{Path, PathBuf};

use clap::Args;

use crate::cli::CliError;
use crate::cli::args;
use crate::io::files::Inputs;
use crate::math::{Dataset, FitParams};

/// `--nrmse`: how eval and experiment turn errors into an NRMSE.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NrmseArg {
    /// SPEC §7: RMSE over every entry / std of every entry of the set.
    Pooled,
    /// The mean over the DoFs that vary of RMSE_j / std_j.
    PerDof,
}

impl From<NrmseArg> for crate::math::per_dof::Normalisation {
    fn from(a: NrmseArg) -> Self {
        match a {
            NrmseArg::Pooled => Self::Pooled,
            NrmseArg::PerDof => Self::PerDof,
        }
    }
}

/// How eval and experiment prepare the demonstrations before the fits (choices a comparison may
/// make; none by default, as SPEC §7 measures).
#[derive(Args, Debug, Clone)]
pub struct PrepArgs {
    /// Resample every demonstration to T frames evenly spread over its own duration (linear in
    /// between) first, so that every take weighs alike in a pooled error however long it is.
    #[arg(long, value_name = "T")]
    resample: Option<usize>,
    /// Standardise every DoF over the whole set first ((q − mean) / std per DoF), so that fits
    /// and NRMSE weigh every DoF alike whatever its unit.
    #[arg(long)]
    standardize: bool,
}

impl PrepArgs {
    /// The preparation asked for, checked before any file is read.
    pub fn resolve(&self) -> Result<Prep, CliError> {
        if let Some(t) = self.resample.filter(|&t| t < 2) {
            return Err(CliError::Usage(format!(
                "--resample {t}: at least 2 frames are needed"
            )));
        }
        Ok(Prep {
            resample: self.resample,
            standardize: self.standardize,
        })
    }
}

/// What [`PrepArgs`] resolve to.
#[derive(Debug, Clone, Copy)]
pub struct Prep {
    resample: Option<usize>,
    standardize: bool,
}

impl Prep {
    /// The dataset resampled, then standardised, as asked.
    pub fn apply(&self, dataset: Dataset) -> Result<Dataset, CliError> {
        let dataset = match self.resample {
            Some(t) => dataset.resampled(t)?,
            None => dataset,
        };
        Ok(if self.standardize {
            dataset.standardized()?
        } else {
            dataset
        })
    }
}

/// Options shared by every command that reads demonstrations.
#[derive(Args, Debug, Clone)]
pub struct DataArgs {
    /// Demonstration files (.csv, .json, .mcap) or folders of them, LeRobot dataset folders
    /// (meta/info.json) and ROS 2 bag folders (metadata.yaml).
    #[arg(required = true, value_name = "DATA")]
    data: Vec<PathBuf>,
    /// Number of basis functions n.
    #[arg(long, value_name = "N", default_value_t = crate::math::params::DEFAULT_BASIS)]
    basis: usize,
    /// Width h of every basis function (a variance on the phase axis 0…1).
    /// Default: 1/(n·√(2n)).
    #[arg(long, value_name = "H")]
    width: Option<f64>,
    /// Ridge factor λ of the regression (Eq. 2) and of the α projection (Eq. 7).
    #[arg(long, value_name = "L", default_value_t = crate::math::params::DEFAULT_RIDGE)]
    ridge: f64,
    /// Keep only these DoF columns, in this order (comma-separated names).
    #[arg(long, value_name = "LIST", value_delimiter = ',', value_parser = args::parse_name)]
    columns: Option<Vec<String>>,
    /// Leave out these demonstrations (comma-separated names: a CSV file's stem, a JSON
    /// demonstration's name).
    #[arg(long, value_name = "NAMES", value_delimiter = ',', value_parser = args::parse_name)]
    exclude: Option<Vec<String>>,
    #[command(flatten)]
    formats: FormatArgs,
}

/// The LeRobot and ROS 2 bag readers' choices (SPEC §11).
#[derive(Args, Debug, Clone, Default)]
pub struct FormatArgs {
    /// LeRobot: the float vector feature read as the values (default observation.state; e.g.
    /// action).
    #[arg(long, value_name = "KEY", value_parser = args::parse_name)]
    lerobot_key: Option<String>,
    /// LeRobot: only these episodes (comma-separated indices or ranges: 0-9,15).
    #[arg(long, value_name = "LIST", value_parser = args::parse_episodes)]
    episodes: Option<crate::io::EpisodeSet>,
    /// LeRobot: only the episodes of this task (its text, exactly).
    #[arg(long, value_name = "TEXT")]
    task: Option<String>,
    /// ROS 2 bags: the topic of the sensor_msgs/msg/JointState messages (default: the only
    /// JointState topic).
    #[arg(long, value_name = "NAME", value_parser = args::parse_name)]
    topic: Option<String>,
    /// AMC motions: the ASF skeleton they are on (default: the ASF in the same folder).
    #[arg(long, value_name = "FILE.asf")]
    skeleton: Option<PathBuf>,
    /// AMC motions: frames per second (default 120, the CMU database's rate).
    #[arg(long, value_name = "HZ", value_parser = args::parse_fps)]
    fps: Option<f64>,
}

impl FormatArgs {
    /// The readers' options, the `--skeleton` file read (into `inputs`).
    pub fn options(&self, inputs: &Inputs) -> Result<crate::io::ReadOptions, CliError> {
        let skeleton = match &self.skeleton {
            Some(p) => Some(crate::io::amc::SkeletonText {
                file: p.display().to_string(),
                text: crate::io::files::read_text(p, inputs)?,
            }),
            None => None,
        };
        Ok(crate::io::ReadOptions {
            lerobot_key: self.lerobot_key.clone(),
            episodes: self.episodes.clone(),
            task: self.task.clone(),
            topic: self.topic.clone(),
            skeleton,
            fps: self.fps,
        })
    }
}

/// The demonstrations a command reads, resolved from [`DataArgs`] before any file is read: the
/// fit settings checked (a bad `--basis` or `--width` fails at once), the readers' choices.
#[derive(Debug, Clone)]
pub struct Data {
    /// DATA as given.
    pub paths: Vec<PathBuf>,
    /// The checked fit settings.
    pub params: FitParams,
    columns: Option<Vec<String>>,
    exclude: Option<Vec<String>>,
    formats: FormatArgs,
}

impl DataArgs {
    /// The settings these arguments make, checked.
    pub fn resolve(&self) -> Result<Data, CliError> {
        Ok(Data {
            paths: self.data.clone(),
            params: FitParams::new(self.basis, self.width, self.ridge)?,
            columns: self.columns.clone(),
            exclude: self.exclude.clone(),
            formats: self.formats.clone(),
        })
    }
}

impl Data {
    /// Reads the demonstrations (every file read noted in `inputs`), without those excluded.
    pub fn load(&self, inputs: &Inputs) -> Result<Dataset, CliError> {
        let dataset = crate::io::files::load_dataset_with(
            &self.paths,
            self.columns.as_deref(),
            &self.formats.options(inputs)?,
            inputs,
        )?;
        Ok(match &self.exclude {
            Some(names) => dataset.excluding(names)?,
            None => dataset,
        })
    }

    /// The units the data were recorded in, when a LeRobot dataset's `robot_type` fixes them
    /// (SPEC §11, [`crate::robot::units::from_robot_type`]), with the words that say so.
    pub fn recorded_units(
        &self,
        dataset: &Dataset,
        inputs: &Inputs,
    ) -> Option<(crate::math::pro_primos::DataUnits, String)> {
        let robot_type = crate::io::files::lerobot_robot_type(&self.paths, inputs)?;
        let units = crate::robot::units::from_robot_type(&robot_type, &dataset.largest_values())?;
        let from = format!("robot_type {robot_type}");
        let note = crate::robot::units::units_note(&from, &units, dataset.dofs());
        let units = crate::math::pro_primos::DataUnits {
            from,
            dofs: units.iter().map(|u| u.name().to_string()).collect(),
        };
        Some((units, note))
    }

    /// Refuses an output file that is one of the demonstrations' files (`fit d.csv -o d.csv`,
    /// or a hard link to one), before any is read.
    pub fn refuse_overwriting(&self, output: &Path) -> Result<(), CliError> {
        // a dataset folder's files are noted as they are read, and refused when written
        let files: Vec<PathBuf> = crate::io::files::expand_inputs(&self.paths)?
            .into_iter()
            .filter_map(|i| match i {
                crate::io::files::Input::File(p) => Some(p),
                crate::io::files::Input::Folder(_) => None,
            })
            .collect();
        Ok(crate::io::files::refuse_output_over(output, &files)?)
    }

    /// Refuses an output folder that is the demonstrations' folder, before any is read.
    pub fn refuse_output_folder(&self, dir: &Path) -> Result<(), CliError> {
        Ok(crate::io::files::refuse_data_folder_as_output(
            dir,
            &self.paths,
        )?)
    }
}
