//! `primos render` (SPEC §8): a robot drawn headless (software rendering works) into a PNG, or,
//! with `--trajectory`, recorded playing a movement ([`record`]).

mod record;

use std::path::PathBuf;

use clap::Args;

use crate::cli::CliError;
use crate::cli::args::parse_size;
use crate::cli::options::robot::{RobotArgs, RootScale};
use crate::io::files::{Inputs, write_bytes};

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    robot: RobotArgs,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size)]
    size: (u32, u32),
    /// Where to write the PNG image of the pose.
    #[arg(
        short,
        long,
        value_name = "OUT.png",
        required_unless_present = "trajectory",
        conflicts_with = "trajectory"
    )]
    output: Option<PathBuf>,
    /// Record the robot playing a trajectories file (primos.trajectories), or a model's mean
    /// movement (primos.model), instead of one pose.
    #[arg(long, value_name = "TRAJ.json", requires = "recording")]
    trajectory: Option<PathBuf>,
    /// Which trajectory of the file (default: the first).
    #[arg(long, value_name = "NAME", requires = "trajectory")]
    name: Option<String>,
    /// Write the recording as an animated GIF (looping).
    #[arg(
        long,
        value_name = "OUT.gif",
        group = "recording",
        requires = "trajectory"
    )]
    gif: Option<PathBuf>,
    /// Write the recording as numbered PNGs (frame_0000.png, …) in this folder.
    #[arg(long, value_name = "DIR", group = "recording", requires = "trajectory")]
    frames: Option<PathBuf>,
    /// Frames per second of the recording (1 to 100), at the trajectory's own time stamps.
    #[arg(long, value_name = "FPS", default_value_t = 30.0)]
    fps: f64,
    /// Draw the end effector's path along the whole movement.
    #[arg(long)]
    path: bool,
    /// The trajectory's units on the joints: one for every DoF (rad, deg, range) or
    /// "DOF=UNIT,…" (others rad); range maps LeRobot's −100…100 (0…100 for a gripper) onto the
    /// joint's lower…upper.
    #[arg(long, value_name = "UNITS", requires = "trajectory")]
    units: Option<String>,
    /// A skeleton's root translation in these units per metre: a number, or auto (the feet on
    /// the ground over the movement). Default: 1, unless the figure floats or sinks more than
    /// 5 cm — then auto, said on stderr.
    #[arg(long, value_name = "S|auto", requires = "trajectory", value_parser = crate::cli::args::parse_root_scale)]
    root_scale: Option<RootScale>,
    /// With a model file as --trajectory: draw principal movement K (1 = the first) as two
    /// ghosts, Ψ(ω̄ + Ω_K) and Ψ(ω̄ − Ω_K), beside the mean movement (the paper's Fig. 1).
    #[arg(long, value_name = "K", requires = "trajectory")]
    principal: Option<usize>,
}

/// Draws the posed robot headless and writes a PNG (`--trajectory` records instead: `record`).
pub fn run(a: &RenderArgs) -> Result<(), CliError> {
    if let Some(trajectory) = &a.trajectory {
        return record::record(a, trajectory);
    }
    let inputs = Inputs::new();
    let (robot, q) = a.robot.load(&inputs)?;
    if let Some(output) = &a.output {
        // not over the URDF or a mesh it read, checked before rendering
        inputs.refuse_as_outputs([output.as_path()])?;
    }
    let (w, h) = a.size;
    let image = crate::render::offscreen::render_robot(&robot, &q, w, h)?;
    let png = image.to_png()?;
    let output = a.output.as_ref().ok_or_else(|| {
        CliError::Usage(
            "render: name the image with -o OUT.png (or --trajectory with --gif)".into(),
        )
    })?;
    Ok(write_bytes(output, &png, &inputs)?)
}
