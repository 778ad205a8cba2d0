//! The `primos` command line (SPEC §8). `main` parses the arguments (clap), each command turns
//! its own into resolved settings before any file is read, and runs; every error is printed
//! once, in plain words, on stderr, with exit code 2.
//!
//! A file per command (`eval`, `fit`, `sample`, `predict`, `experiment`, `figures`, `convert`,
//! `example`, `fk`, `render`, `editor`); what several share — argument groups and what they resolve to —
//! is in [`options`], the small languages of single arguments in [`args`], the plots in
//! `plot*`. A command uses those and the library crates, never another command.

mod args;
mod convert;
#[cfg(feature = "editor")]
mod editor;
mod eval;
mod example;
mod experiment;
mod figures;
mod fit;
mod fk;
mod options;
mod plot;
mod plot_bands;
mod plot_fig3;
mod plot_prediction;
mod predict;
mod reference;
#[cfg(feature = "render")]
mod render;
mod sample;

use std::process::ExitCode;

use clap::{Parser, Subcommand};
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
    after_help = "Examples (from the repository's folder):\n  primos eval examples/walk --loo\n  primos example reach -o reach\n  primos fit reach --components 5 -o reach.json\n  primos sample reach.json --context \"x=0.5,y=0.2,z=0.4\" --count 10 --seed 1 -o samples.json\n  primos experiment examples/walk --out results"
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
    /// Write a built-in demonstration set as files: `pouring` (the editor's) or `reach` (on the
    /// built-in Panda, with each reach's target in contexts.csv).
    Example(example::ExampleArgs),
    /// Forward kinematics of a URDF: the world position of every link, as JSON.
    Fk(fk::FkArgs),
    /// Draw a URDF robot headless (software rendering works) and write a PNG image, or record it
    /// playing a trajectory as an animated GIF or numbered PNGs.
    #[cfg(feature = "render")]
    Render(render::RenderArgs),
    /// Open the editor (what `primos` alone does), optionally on files, a robot, or to write a
    /// screenshot.
    #[cfg(feature = "editor")]
    Editor(editor::EditorArgs),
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
        Command::Example(a) => example::run(&a),
        Command::Fk(a) => fk::run(&a),
        #[cfg(feature = "render")]
        Command::Render(a) => render::run(&a),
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
