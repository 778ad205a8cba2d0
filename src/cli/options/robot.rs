//! The robot a command runs on: `URDF` with `--package-path` and `--joints` (`fk`, `render`),
//! and how a model's or a trajectory's values drive its joints (`--units`, `--root-scale`:
//! [`conversion`], shared by `sample`, `predict` and `render --trajectory`).

use std::path::PathBuf;

use clap::Args;

use crate::cli::CliError;
pub use crate::cli::args::RootScale;
use crate::io::files::Inputs;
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
    /// Loads the robot (mesh problems are printed as warnings; the files read noted in
    /// `inputs`) and the joint values.
    pub fn load(&self, inputs: &Inputs) -> Result<(Robot, Vec<f64>), CliError> {
        let (robot, warnings) = load_urdf_file(&self.urdf, &self.package_paths, inputs)?;
        for w in &warnings {
            eprintln!("primos: warning: {w}");
        }
        let named = parse_joint_list(&self.joints)?;
        let q = robot.joint_values(&named)?;
        Ok((robot, q))
    }
}

/// How the data's values drive the robot's joints: `--units`, else the units the model's data
/// were recorded in (`recorded`, said on stderr), then a skeleton's root scale (`--root-scale`;
/// by default the ground rule of `robot::ground`, said on stderr when it applies). `frames` are
/// data frames the figure should stand on the ground over.
#[allow(clippy::too_many_arguments)]
pub fn conversion(
    units: Option<&str>,
    recorded: Option<&crate::math::pro_primos::DataUnits>,
    root_scale: Option<RootScale>,
    dofs: &[String],
    robot: &Robot,
    mapping: &[Option<usize>],
    frames: &nalgebra::DMatrix<f64>,
) -> Result<crate::robot::units::Conversion, CliError> {
    use crate::robot::units::{Conversion, Unit, parse_units, units_note, where_usable};
    let mut c = match (units, recorded) {
        (Some(spec), _) => Conversion::new(&parse_units(spec, dofs)?, dofs, robot, mapping)?,
        (None, Some(recorded)) => {
            let named: Vec<Unit> = recorded
                .dofs
                .iter()
                .map(|u| Unit::parse(u).unwrap_or_default())
                .collect();
            let usable = where_usable(&named, robot, mapping);
            eprintln!(
                "primos: {} (the model's data)",
                units_note(&recorded.from, &usable, dofs)
            );
            Conversion::new(&usable, dofs, robot, mapping)?
        }
        (None, None) => Conversion::identity(dofs.len()),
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
