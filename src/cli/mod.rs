//! The `primos` command line (SPEC §8): `eval`, `fit`, `sample`, `experiment`.
//! Every error is printed once, in plain words, on stderr, with exit code 2.

mod args;
mod context;
mod convert;
#[cfg(feature = "editor")]
mod editor;
mod eval;
mod experiment;
mod figures;
mod fit;
mod plot;
mod plot_bands;
mod plot_fig3;
mod plot_prediction;
mod predict;
#[cfg(feature = "render")]
mod record;
mod reference;
mod robot;
mod sample;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use thiserror::Error;

use crate::io::IoError;
use crate::math::MathError;

/// Everything a command can fail with.
#[derive(Debug, Error)]
pub enum CliError {
    #[error(transparent)]
    Io(#[from] IoError),
    #[error(transparent)]
    Math(#[from] MathError),
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
    #[error(transparent)]
    Sample(#[from] crate::robot::sample::SampleError),
    #[error(transparent)]
    Units(#[from] crate::robot::units::UnitsError),
    #[cfg(feature = "render")]
    #[error(transparent)]
    Render(#[from] crate::render::offscreen::RenderError),
    #[error("{0}")]
    Usage(String),
    #[error("cannot draw the plot {file}: {reason}")]
    Plot { file: String, reason: String },
}

/// Writes `text` and a newline to standard output. A reader that went away (`primos eval … |
/// head`) ends the output quietly, as Unix tools do; any other failure is an error.
pub(crate) fn print_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match writeln!(out, "{text}").and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(IoError::Write {
            file: "standard output".into(),
            source: e,
        }
        .into()),
        _ => Ok(()),
    }
}

#[derive(Parser, Debug)]
#[command(
    name = "primos",
    version,
    about = "Principal movements: compact, probabilistic movement primitives from demonstrations",
    long_about = "Principal movements (Tosatto, Stadtmüller, Peters): fit a ProMP to demonstrations, reduce its \
                  weights to a few principal movements by PCA, and generate, sample and condition movements with a \
                  handful of numbers α.\n\nDemonstrations are CSV files (a header row; a column `t` or `time` in \
                  seconds, every other column a degree of freedom), primos JSON files, LeRobot datasets (v2.1, v3.0: \
                  a folder with meta/info.json; each episode a demonstration) or ROS 2 bags (a rosbag2 folder or \
                  an .mcap file: the sensor_msgs/msg/JointState messages of one topic). A folder means every \
                  .csv, .json and .mcap file and every bag folder in it, sorted by name (a contexts.csv, in a \
                  folder or a list, is skipped).\n\nRun `primos` without a command to \
                  open the interactive editor.",
    after_help = "Examples:\n  primos eval ../shared/datasets/mocap_walk --loo\n  primos fit demos/ --components 5 -o model.json\n  primos sample model.json --count 10 --seed 1 -o samples.json\n  primos experiment demos/ --out results/"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Reconstruction error (NRMSE) of ProMP, PriMos and CPCA on a dataset, printed as JSON.
    Eval(eval::EvalArgs),
    /// Fit a Pro-PriMos model and write it as JSON.
    Fit(fit::FitArgs),
    /// Generate trajectories from a model: the mean, a given α, or random samples; optionally
    /// through via-points.
    Sample(sample::SampleArgs),
    /// Complete a movement from its beginning: the duration estimated, the rest predicted with
    /// its band, from the frames seen (SPEC §13).
    Predict(predict::PredictArgs),
    /// The paper's comparison: parameters against NRMSE for PriMos and a full CPCA grid, plus the
    /// leave-one-out curve, written as JSON and SVG/PNG plots.
    Experiment(experiment::ExperimentArgs),
    /// The paper's other figures: mean ± 2σ of chosen DoFs for Pro-PriMos against the ProMP,
    /// and their samples beside each other against the demonstrations' envelope (JSON, SVG, PNG).
    Figures(figures::FiguresArgs),
    /// Write any demonstrations (CSV, JSON, LeRobot, ROS 2 bags) as a folder of CSV files, one per
    /// demonstration, or as one primos.demonstrations JSON file.
    Convert(convert::ConvertArgs),
    /// Forward kinematics of a URDF: the world position of every link, as JSON.
    Fk(robot::FkArgs),
    /// Draw a URDF robot headless (software rendering works) and write a PNG image, or record it
    /// playing a trajectory as an animated GIF or numbered PNGs.
    #[cfg(feature = "render")]
    Render(robot::RenderArgs),
    /// Open the editor (what `primos` alone does), optionally on files, a robot, or to write a
    /// screenshot.
    #[cfg(feature = "editor")]
    Editor(editor::EditorArgs),
}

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
    /// The dataset resampled, then standardised, as asked.
    fn apply(&self, dataset: crate::math::Dataset) -> Result<crate::math::Dataset, CliError> {
        let dataset = match self.resample {
            Some(t) if t < 2 => {
                return Err(CliError::Usage(format!(
                    "--resample {t}: at least 2 frames are needed"
                )));
            }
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
    skeleton: Option<std::path::PathBuf>,
    /// AMC motions: frames per second (default 120, the CMU database's rate).
    #[arg(long, value_name = "HZ", value_parser = args::parse_fps)]
    fps: Option<f64>,
}

impl FormatArgs {
    pub(crate) fn options(&self) -> Result<crate::io::ReadOptions, CliError> {
        let skeleton = match &self.skeleton {
            Some(p) => Some(crate::io::amc::SkeletonText {
                file: p.display().to_string(),
                text: crate::io::files::read_text(p)?,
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

impl DataArgs {
    fn params(&self) -> Result<crate::math::FitParams, CliError> {
        Ok(crate::math::FitParams::new(
            self.basis, self.width, self.ridge,
        )?)
    }

    fn load(&self) -> Result<crate::math::Dataset, CliError> {
        let dataset = crate::io::files::load_dataset_with(
            &self.data,
            self.columns.as_deref(),
            &self.formats.options()?,
        )?;
        Ok(match &self.exclude {
            Some(names) => dataset.excluding(names)?,
            None => dataset,
        })
    }

    /// Refuses an output file that is one of the demonstrations' files (`fit d.csv -o d.csv`,
    /// or a hard link to one), before any is read.
    fn refuse_overwriting(&self, output: &std::path::Path) -> Result<(), CliError> {
        // a dataset folder's files are noted as they are read, and refused when written
        let inputs: Vec<PathBuf> = crate::io::files::expand_inputs(&self.data)?
            .into_iter()
            .filter_map(|i| match i {
                crate::io::files::Input::File(p) => Some(p),
                crate::io::files::Input::Folder(_) => None,
            })
            .collect();
        Ok(crate::io::files::refuse_output_over(output, &inputs)?)
    }

    /// Refuses an output folder that is the demonstrations' folder, before any is read.
    fn refuse_output_folder(&self, dir: &std::path::Path) -> Result<(), CliError> {
        Ok(crate::io::files::refuse_data_folder_as_output(
            dir, &self.data,
        )?)
    }
}

/// The stack of each of the pool's threads: the main thread's usual size, as the commands run
/// on one of them ([`on_a_worker`]).
const POOL_STACK: usize = 8 << 20;

/// Starts the thread pool with [`POOL_STACK`]-sized stacks (once; a pool already started is
/// kept).
fn start_pool() {
    let _ = rayon::ThreadPoolBuilder::new()
        .stack_size(POOL_STACK)
        .build_global();
}

/// Runs the command line; returns the process exit code.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    // after the arguments are read: `--help` and `--version` start no threads
    start_pool();
    let result = match cli.command {
        #[cfg(feature = "editor")]
        None => editor::launch(crate::app::launch::native::Launch::default()),
        #[cfg(not(feature = "editor"))]
        None => Err(CliError::Usage(
            "this primos was built without the editor: name a command (see --help)".into(),
        )),
        // the editor keeps this thread (its windows need it)
        #[cfg(feature = "editor")]
        Some(command @ Command::Editor(_)) => run(command),
        // the rest on one of the pool's threads: its parallel maps then split from there, this
        // thread waits once instead of at every map (a sleep and a wake-up each)
        Some(command) => on_a_worker(move || run(command)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("primos: error: {e}");
            ExitCode::from(2)
        }
    }
}

/// Runs a command ([`main`] runs it on one of the pool's threads, the editor excepted: that
/// keeps the main thread, which its windows need).
fn run(command: Command) -> Result<(), CliError> {
    match command {
        #[cfg(feature = "editor")]
        Command::Editor(a) => editor::run(&a),
        Command::Eval(a) => eval::run(&a),
        Command::Fit(a) => fit::run(&a),
        Command::Sample(a) => sample::run(&a),
        Command::Predict(a) => predict::run(&a),
        Command::Experiment(a) => experiment::run(&a),
        Command::Figures(a) => figures::run(&a),
        Command::Convert(a) => convert::run(&a),
        Command::Fk(a) => robot::fk(&a),
        #[cfg(feature = "render")]
        Command::Render(a) => match a.trajectory() {
            Some(trajectory) => record::record(&a, trajectory),
            None => robot::render(&a),
        },
    }
}

/// Runs `f` on one of the pool's threads, this one waiting until it is done, and returns what
/// it returns.
///
/// A map or join called from outside the pool hands its jobs to the pool and puts the calling
/// thread to sleep until they are done: a sleep and a wake-up of that thread at every call.
/// Called from within the pool, the calling thread takes a share of the work itself and only
/// the other threads are woken. `eval` makes many such calls (reading, the checks, the fits,
/// the errors): on 3 takes 48 context switches became 13.
fn on_a_worker<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| f())
}

#[cfg(test)]
mod tests {
    #[test]
    fn on_a_worker_runs_on_a_thread_of_the_pool_and_returns_its_result() {
        assert_eq!(rayon::current_thread_index(), None);
        let (index, sum) = super::on_a_worker(|| {
            let sums = crate::math::numeric::parallel::map(&[1u64, 2, 3, 4], |&x| x * x);
            (rayon::current_thread_index(), sums.iter().sum::<u64>())
        });
        assert!(index.is_some(), "ran on the calling thread");
        assert_eq!(sum, 30);
    }
}
