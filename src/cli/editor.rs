//! `primos editor`: the editor with files from the command line, and `--screenshot` to write a
//! PNG of its window once it has drawn (how the README's picture is made).

use std::path::PathBuf;

use clap::Args;

use super::CliError;
use crate::app::native::Launch;

#[derive(Args, Debug)]
pub struct EditorArgs {
    /// Demonstration files (.csv, .json), folders of them, or a saved model (.json).
    #[arg(value_name = "FILES")]
    files: Vec<PathBuf>,
    /// A robot to show instead of the built-in Panda.
    #[arg(long, value_name = "URDF")]
    urdf: Option<PathBuf>,
    /// Folder that holds ROS packages for `package://` URIs (repeatable).
    #[arg(long = "package-path", value_name = "DIR")]
    package_paths: Vec<PathBuf>,
    /// Draw this many samples at start.
    #[arg(long, value_name = "N")]
    samples: Option<usize>,
    /// Write a PNG of the window after it has drawn, then quit.
    #[arg(long, value_name = "PNG")]
    screenshot: Option<PathBuf>,
    /// Window size in logical pixels, WIDTHxHEIGHT.
    #[arg(long, value_name = "WxH", value_parser = parse_size, default_value = "1400x860")]
    size: (f32, f32),
}

fn parse_size(s: &str) -> Result<(f32, f32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, got {s:?}"))?;
    let num = |v: &str| -> Result<f32, String> {
        v.trim()
            .parse::<f32>()
            .ok()
            .filter(|x| x.is_finite() && *x >= 200.0 && *x <= 8192.0)
            .ok_or_else(|| format!("{v:?} is not a size between 200 and 8192"))
    };
    Ok((num(w)?, num(h)?))
}

pub fn run(a: &EditorArgs) -> Result<(), CliError> {
    let options = Launch {
        files: a.files.clone(),
        urdf: a.urdf.clone(),
        package_paths: a.package_paths.clone(),
        samples: a.samples,
        screenshot: a.screenshot.clone(),
        size: [a.size.0, a.size.1],
    };
    launch(options)
}

/// Opens the editor window.
pub fn launch(launch: Launch) -> Result<(), CliError> {
    crate::app::native::run(launch)
        .map_err(|e| CliError::Usage(format!("the editor could not start: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("1280x720"), Ok((1280.0, 720.0)));
        assert!(parse_size("1280").unwrap_err().contains("WIDTHxHEIGHT"));
        assert!(parse_size("10x720").unwrap_err().contains("between"));
    }
}
