//! `primos fk` (SPEC §8): the world position of every link of a robot posed by `--joints`.

use clap::Args;

use crate::cli::CliError;
use crate::cli::options::robot::RobotArgs;
use crate::io::files::Inputs;

#[derive(Args, Debug)]
pub struct FkArgs {
    #[command(flatten)]
    robot: RobotArgs,
}

/// Prints `{"links": {"LINK": [x, y, z], …}}` in the URDF's link order.
pub fn run(a: &FkArgs) -> Result<(), CliError> {
    let (robot, q) = a.robot.load(&Inputs::new())?;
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
    crate::cli::print_stdout(&format!(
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
