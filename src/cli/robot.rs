//! `primos fk` and `primos render` (SPEC §8): a URDF with its meshes, posed by `--joints`.

use std::path::PathBuf;

use clap::Args;

use super::CliError;
pub use super::args::RootScale;
#[cfg(feature = "render")]
use super::args::parse_size;
#[cfg(feature = "render")]
use crate::io::files::write_bytes;
use crate::robot::fk::parse_joint_list;
use crate::robot::{Robot, load_urdf_file};

#[derive(Args, Debug)]
pub struct RobotArgs {
    /// The robot description: a URDF, an ASF or BVH skeleton, or builtin:panda / builtin:cmu.
    #[arg(value_name = "URDF")]
    urdf: PathBuf,
    /// A folder holding ROS packages: `package://PKG/…` is looked up as DIR/PKG/…, before
    /// ROS_PACKAGE_PATH. Repeat for several folders.
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
    /// Joint values "NAME=VALUE,…" (radians or metres); joints not named are at 0.
    #[arg(
        long,
        value_name = "LIST",
        default_value = "",
        allow_hyphen_values = true
    )]
    joints: String,
}

impl RobotArgs {
    /// Loads the robot (mesh problems are printed as warnings) and the joint values.
    pub fn load(&self) -> Result<(Robot, Vec<f64>), CliError> {
        let (robot, warnings) = load_urdf_file(&self.urdf, &self.package_paths)?;
        for w in &warnings {
            eprintln!("primos: warning: {w}");
        }
        let named = parse_joint_list(&self.joints)?;
        let q = robot.joint_values(&named)?;
        Ok((robot, q))
    }
}

#[derive(Args, Debug)]
pub struct FkArgs {
    #[command(flatten)]
    robot: RobotArgs,
}

/// Prints `{"links": {"LINK": [x, y, z], …}}` in the URDF's link order.
pub fn fk(a: &FkArgs) -> Result<(), CliError> {
    let (robot, q) = a.robot.load()?;
    let poses = robot.forward(&q);
    // the given joint values may still carry a link past any number: named, never null
    if let Some((link, _)) = robot
        .links
        .iter()
        .zip(&poses)
        .find(|(_, p)| p.translation.vector.iter().any(|v| !v.is_finite()))
    {
        return Err(CliError::Usage(format!(
            "the pose of link '{}' at these joint values is not a finite number",
            link.name
        )));
    }
    // a skeleton's frames between the joints of one bone are not links of the body
    let entries: Vec<String> = robot
        .links
        .iter()
        .zip(&poses)
        .filter(|(l, _)| !l.frame_only)
        .map(|(l, p)| {
            let t = p.translation.vector;
            format!(
                "    {}: [{}, {}, {}]",
                json_string(&l.name),
                json_number(t.x),
                json_number(t.y),
                json_number(t.z)
            )
        })
        .collect();
    super::print_stdout(&format!(
        "{{\n  \"links\": {{\n{}\n  }}\n}}",
        entries.join(",\n")
    ))
}

/// A JSON number; non-finite values (not produced by FK of finite joints) as `null`.
fn json_number(x: f64) -> String {
    serde_json::Value::from(x).to_string()
}

/// A JSON string literal, escaped.
fn json_string(s: &str) -> String {
    serde_json::Value::from(s).to_string()
}

#[cfg(feature = "render")]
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
    #[arg(long, value_name = "S|auto", requires = "trajectory", value_parser = super::args::parse_root_scale)]
    root_scale: Option<RootScale>,
    /// With a model file as --trajectory: draw principal movement K (1 = the first) as two
    /// ghosts, Ψ(ω̄ + Ω_K) and Ψ(ω̄ − Ω_K), beside the mean movement (the paper's Fig. 1).
    #[arg(long, value_name = "K", requires = "trajectory")]
    principal: Option<usize>,
}

/// Draws the posed robot headless and writes a PNG (`--trajectory` records instead: `record`).
#[cfg(feature = "render")]
pub fn render(a: &RenderArgs) -> Result<(), CliError> {
    let (robot, q) = a.robot.load()?;
    if let Some(output) = &a.output {
        // not over the URDF or a mesh it read, checked before rendering
        crate::io::files::refuse_inputs_as_outputs([output.as_path()])?;
    }
    let (w, h) = a.size;
    let image = crate::render::offscreen::render_robot(&robot, &q, w, h)?;
    let png = image.to_png()?;
    let output = a.output.as_ref().ok_or_else(|| {
        CliError::Usage(
            "render: name the image with -o OUT.png (or --trajectory with --gif)".into(),
        )
    })?;
    Ok(write_bytes(output, &png)?)
}

#[cfg(feature = "render")]
impl RenderArgs {
    /// The trajectories file to record, when one is named.
    pub(super) fn trajectory(&self) -> Option<&std::path::Path> {
        self.trajectory.as_deref()
    }
    pub(super) fn robot(&self) -> &RobotArgs {
        &self.robot
    }
    pub(super) fn recording(&self) -> (Option<&PathBuf>, Option<&PathBuf>, Option<&str>) {
        (
            self.gif.as_ref(),
            self.frames.as_ref(),
            self.name.as_deref(),
        )
    }
    pub(super) fn size(&self) -> (u32, u32) {
        self.size
    }
    pub(super) fn fps(&self) -> f64 {
        self.fps
    }
    pub(super) fn draws_path(&self) -> bool {
        self.path
    }
    pub(super) fn units(&self) -> Option<&str> {
        self.units.as_deref()
    }
    pub(super) fn root_scale(&self) -> Option<RootScale> {
        self.root_scale
    }
    pub(super) fn principal(&self) -> Option<usize> {
        self.principal
    }
}

/// How the data's values drive the robot's joints: `--units`, then a skeleton's root scale
/// (`--root-scale`; by default the ground rule of `robot::ground`, said on stderr when it
/// applies). `frames` are data frames the figure should stand on the ground over.
pub fn conversion(
    units: Option<&str>,
    root_scale: Option<RootScale>,
    dofs: &[String],
    robot: &Robot,
    mapping: &[Option<usize>],
    frames: &nalgebra::DMatrix<f64>,
) -> Result<crate::robot::units::Conversion, CliError> {
    use crate::robot::units::{Conversion, parse_units};
    let mut c = match units {
        Some(spec) => Conversion::new(&parse_units(spec, dofs)?, dofs, robot, mapping)?,
        None => Conversion::identity(dofs.len()),
    };
    if robot.root_translation_joints().is_empty() {
        return Ok(c);
    }
    let rows: Vec<Vec<f64>> = frames
        .row_iter()
        .map(|r| r.iter().copied().collect())
        .collect();
    let q = crate::robot::ground::robot_frames(robot, mapping, &c, &rows, 400);
    let scale = match root_scale {
        Some(RootScale::Factor(s)) => Some(s),
        Some(RootScale::Auto) => robot.ground_scale(&q),
        None => crate::robot::ground::root_scale_note(robot, &q).map(|(s, note)| {
            eprintln!("primos: note: {note}; --root-scale 1 keeps it as given");
            s
        }),
    };
    if let Some(s) = scale {
        c.scale_root(robot, mapping, s);
    }
    Ok(c)
}
