//! `primos render URDF --trajectory TRAJ.json --gif OUT.gif | --frames DIR`: the robot playing a
//! trajectory, rendered offscreen at `--fps` over the trajectory's own time stamps, with a
//! progress bar.

use std::path::Path;

use super::RenderArgs;
use crate::cli::CliError;
use crate::cli::options::robot::conversion;
use crate::io::files::{Inputs, read_source, write_bytes};
use crate::io::{NamedTrajectory, Trajectories, parse_trajectories};
use crate::math::generate::trajectory::Synthesizer;
use crate::render::Polyline;
use crate::render::offscreen::Offscreen;
use crate::render::recording::{encode_gif, frame_times, framing, pose_at, record as render_all};
use crate::robot::mapping::map_dofs;

/// The trajectories a recording plays: a trajectories file as it is, or a model's mean movement
/// over its duration (and with `--principal K`, Ψ(ω̄ ± Ω_K) to draw beside it).
fn movement(src: &crate::io::Source, principal: Option<usize>) -> Result<Trajectories, CliError> {
    if !crate::io::model::looks_like_model(&src.bytes) {
        if principal.is_some() {
            return Err(CliError::Usage(format!(
                "--principal needs a model file (primos.model) as --trajectory; {} is not one",
                src.file
            )));
        }
        return Ok(parse_trajectories(&src.file, &src.bytes)?);
    }
    let model = crate::io::parse_model(&src.file, &src.bytes)?;
    let steps = 200;
    let t: Vec<f64> = (0..steps)
        .map(|k| model.duration() * k as f64 / (steps - 1) as f64)
        .collect();
    let phases: Vec<f64> = (0..steps).map(|k| k as f64 / (steps - 1) as f64).collect();
    let synth = Synthesizer::new(model.basis(), &phases, model.dofs().len());
    let mean = model.mean_weights();
    let mut weights = vec![("mean".to_string(), mean.clone())];
    if let Some(k) = principal {
        let count = model.component_count();
        if k == 0 || k > count {
            return Err(CliError::Usage(format!(
                "--principal {k}: the model has principal movements 1 to {count}"
            )));
        }
        let omega = model.components().column(k - 1).into_owned();
        weights.push((format!("mean + principal {k}"), mean + &omega));
        weights.push((format!("mean - principal {k}"), mean - &omega));
    }
    let trajectories = weights
        .into_iter()
        .map(|(name, w)| {
            Ok(NamedTrajectory {
                name,
                alpha: None,
                q: synth.trajectory(&w)?,
                limits: None,
                std: None,
            })
        })
        .collect::<Result<Vec<_>, crate::math::MathError>>()?;
    Ok(Trajectories {
        dofs: model.dofs().to_vec(),
        t,
        trajectories,
        ..Default::default()
    })
}

/// The link poses of every frame: the robot at `q`, and beside it the ghosts (`[plus, minus]`)
/// when there are two (SPEC §12: a principal movement).
fn figure_poses(
    robot: &crate::robot::Robot,
    mapping: &[Option<usize>],
    t: &[f64],
    q: &nalgebra::DMatrix<f64>,
    ghosts: &[nalgebra::DMatrix<f64>],
    times: Vec<f64>,
) -> Vec<Vec<nalgebra::Isometry3<f64>>> {
    let start = pose_at(robot, mapping, t, q, t.first().copied().unwrap_or(0.0));
    let spacing = crate::robot::figures::spacing(robot, &robot.forward(&start));
    times
        .into_iter()
        .map(|time| {
            let mean = pose_at(robot, mapping, t, q, time);
            match ghosts {
                [plus, minus] => crate::robot::figures::beside(
                    robot,
                    &mean,
                    [
                        &pose_at(robot, mapping, t, plus, time),
                        &pose_at(robot, mapping, t, minus, time),
                    ],
                    spacing,
                ),
                _ => robot.forward(&mean),
            }
        })
        .collect()
}

/// Records `a`'s robot playing the trajectory in `file` (a trajectories file, or a model's mean
/// movement with `--principal K` as ghosts beside it).
pub fn record(a: &RenderArgs, file: &Path) -> Result<(), CliError> {
    let fps = a.fps;
    if !(fps.is_finite() && (1.0..=100.0).contains(&fps)) {
        return Err(CliError::Usage(format!(
            "--fps {fps}: a recording has 1 to 100 frames per second"
        )));
    }
    let inputs = Inputs::new();
    let (robot, _) = a.robot.load(&inputs)?;
    let src = read_source(file, &inputs)?;
    let trajectories = movement(&src, a.principal)?;
    let (gif, frames_dir, name) = (a.gif.as_ref(), a.frames.as_ref(), a.name.as_deref());
    let chosen = match name {
        Some(n) => trajectories.trajectories.iter().find(|t| t.name == n),
        None => trajectories.trajectories.first(),
    }
    .ok_or_else(|| {
        let names: Vec<&str> = trajectories
            .trajectories
            .iter()
            .map(|t| t.name.as_str())
            .collect();
        CliError::Usage(format!(
            "{}: no trajectory {} (it has: {})",
            src.file,
            name.map_or("at all".to_string(), |n| format!("named '{n}'")),
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        ))
    })?;
    let t = &trajectories.t;
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    let mapping = map_dofs(&trajectories.dofs, &robot);
    // the data's units onto the joints (--units), a skeleton's root scale
    // a model's data may have said their units (a trajectories file keeps the model's values)
    let recorded = crate::io::model::looks_like_model(&src.bytes)
        .then(|| crate::io::parse_model(&src.file, &src.bytes).ok())
        .flatten()
        .and_then(|m| m.units().cloned());
    let conversion = conversion(
        a.units.as_deref(),
        recorded.as_ref(),
        a.root_scale,
        &trajectories.dofs,
        &robot,
        &mapping,
        &chosen.q,
    )?;
    let q = conversion.matrix_to_robot(&chosen.q);
    let ghosts: Vec<_> = match a.principal {
        Some(_) => trajectories.trajectories[1..]
            .iter()
            .map(|g| conversion.matrix_to_robot(&g.q))
            .collect(),
        None => Vec::new(),
    };
    let times = frame_times(t0, t1, fps)?;
    let (w, h) = a.size;
    crate::render::recording::check_recording_size(times.len(), w, h)?;
    // none of the files it will write may be one it read (before the long rendering)
    if let Some(gif) = gif {
        inputs.refuse_as_outputs([gif.as_path()])?;
    }
    let poses = figure_poses(&robot, &mapping, t, &q, &ghosts, times);
    let paths = if a.path {
        let ee = robot.end_effector();
        let points = (0..q.nrows())
            .map(|k| {
                let q = pose_at(&robot, &mapping, t, &q, t[k.min(t.len() - 1)]);
                robot.forward(&q)[ee]
                    .translation
                    .vector
                    .map(|x| x as f32)
                    .into()
            })
            .collect();
        vec![Polyline {
            points,
            color: crate::theme::CURRENT.to_f32(),
        }]
    } else {
        Vec::new()
    };
    let camera = framing(&robot, &poses);
    let mut off = Offscreen::new()?;
    let bar = indicatif::ProgressBar::new(poses.len() as u64).with_style(
        indicatif::ProgressStyle::with_template("rendering {bar:30} {pos}/{len} frames {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let images = render_all(
        &mut off,
        &robot,
        &poses,
        &camera,
        a.size,
        &paths,
        |done, _| bar.set_position(done as u64),
    )?;
    bar.finish_and_clear();
    if let Some(gif) = gif {
        write_bytes(gif, &encode_gif(&images, fps)?, &inputs)?;
    }
    if let Some(dir) = frames_dir {
        write_frames(dir, &images, &inputs)?;
    }
    eprintln!(
        "primos: {} frames at {fps} fps ({:.2} s of '{}')",
        images.len(),
        t1 - t0,
        chosen.name
    );
    Ok(())
}

/// Writes the frames as `frame_0000.png`, … into `dir`: every one encoded first, none over an
/// input, all written into a folder of their own beside them first and moved into place only
/// when every one is written — a run that fails midway (a full disk) leaves the frames of an
/// earlier run as they were.
fn write_frames(
    dir: &Path,
    images: &[crate::render::offscreen::Image],
    inputs: &Inputs,
) -> Result<(), CliError> {
    let name = |k: usize| format!("frame_{k:04}.png");
    let files: Vec<std::path::PathBuf> = (0..images.len()).map(|k| dir.join(name(k))).collect();
    inputs.refuse_as_outputs(files.iter().map(|f| f.as_path()))?;
    let pngs = images
        .iter()
        .map(|image| image.to_png())
        .collect::<Result<Vec<_>, _>>()?;
    let staging = dir.join(format!(".primos-frames-{}", std::process::id()));
    crate::io::files::create_output_dir(&staging)?;
    let written = (|| -> Result<(), CliError> {
        for (k, png) in pngs.iter().enumerate() {
            write_bytes(&staging.join(name(k)), png, inputs)?;
        }
        for (k, file) in files.iter().enumerate() {
            std::fs::rename(staging.join(name(k)), file).map_err(|source| {
                crate::io::IoError::Write {
                    file: file.display().to_string(),
                    source,
                }
            })?;
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&staging);
    written
}
