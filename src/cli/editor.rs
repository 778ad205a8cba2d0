//! `primos editor`: the editor with files from the command line, and `--screenshot` to write a
//! PNG of its window once it has drawn (how the README's picture is made).

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use super::args::parse_size;
use super::options::data::FormatArgs;
use crate::app::launch::native::Launch;
use crate::io::files::Inputs;

#[derive(Args, Debug)]
pub struct EditorArgs {
    /// Demonstration files (.csv, .json, .mcap), folders of them, LeRobot datasets, ROS 2 bag
    /// folders, or a saved model (.json).
    #[arg(value_name = "FILES")]
    files: Vec<PathBuf>,
    #[command(flatten)]
    formats: FormatArgs,
    /// A robot to show instead of the built-in Panda.
    #[arg(long, value_name = "URDF")]
    urdf: Option<PathBuf>,
    /// Folder that holds ROS packages for `package://` URIs (repeatable).
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
    /// Three context columns that are a position in the robot's world (x, y, z, metres): the
    /// 3D view draws them as a target to drag (SPEC §13).
    #[arg(long, value_name = "X,Y,Z", value_delimiter = ',', num_args = 1, value_parser = super::args::parse_name)]
    context_position: Option<Vec<String>>,
    /// The data's units on the robot's joints: one for every DoF (rad, deg, range: LeRobot's
    /// −100…100 onto the joint's limits, a gripper's 0…100) or "DOF=UNIT,…" (others radians).
    /// By default a LeRobot dataset's robot_type sets them where it fixes them (SO-100/101,
    /// Koch), and says so; radians otherwise.
    #[arg(long, value_name = "UNITS")]
    units: Option<String>,
    /// The robot base's position in the contexts' frame, X,Y,Z in metres: the target drawn is
    /// the context's position less this. By default it is estimated from the demonstrations'
    /// final end-effector positions (least squares; the Context panel says the mean residual).
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_point, allow_hyphen_values = true)]
    context_origin: Option<[f64; 3]>,
    /// Draw this many samples at start.
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Write a PNG of the window after it has drawn, then quit.
    #[arg(long, value_name = "PNG")]
    screenshot: Option<PathBuf>,
    /// Window size in logical pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "1400x860")]
    size: (u32, u32),
}

/// `X,Y,Z`: three finite numbers.
fn parse_point(text: &str) -> Result<[f64; 3], String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(|| format!("'{text}' is not three numbers X,Y,Z"))?;
    <[f64; 3]>::try_from(values).map_err(|_| format!("'{text}' is not three numbers X,Y,Z"))
}

pub fn run(a: &EditorArgs) -> Result<(), CliError> {
    let options = Launch {
        files: a.files.clone(),
        urdf: a.urdf.clone(),
        package_paths: a.package_paths.clone(),
        samples: a.samples,
        screenshot: a.screenshot.clone(),
        size: [a.size.0 as f32, a.size.1 as f32],
        // the skeleton's file: the editor keeps its own files in use, from what it opens
        read_options: a.formats.options(&Inputs::new())?,
        context_position: a.context_position.clone(),
        units: a.units.clone(),
        context_origin: a.context_origin,
    };
    launch(options)
}

/// Opens the editor window.
pub fn launch(launch: Launch) -> Result<(), CliError> {
    crate::app::launch::native::run(launch)
        .map_err(|e| CliError::Usage(format!("the editor could not start: {e}")))
}
