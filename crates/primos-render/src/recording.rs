//! Recordings of a movement: the robot playing a trajectory, rendered offscreen frame by frame
//! (the same renderer as the editor's view; its buffers built once), as numbered PNGs or an
//! animated GIF with one palette for the whole movement (NeuQuant over frames spread across
//! it, so colours do not flicker from frame to frame).

use std::borrow::Cow;

use nalgebra::DMatrix;

use super::camera::OrbitCamera;
use super::geometry::robot_bounds;
#[cfg(not(target_arch = "wasm32"))]
use super::offscreen::Offscreen;
use super::offscreen::{Image, RenderError};
#[cfg(not(target_arch = "wasm32"))]
use super::renderer::Polyline;
use primos_robot::Robot;
use primos_robot::mapping::pose_from_frame;

/// Frames whose pixels train the palette (spread evenly over the movement).
const PALETTE_FRAMES: usize = 8;
/// NeuQuant's sampling factor: 1 looks at every pixel, 30 at every 30th (faster, coarser).
const PALETTE_SAMPLING: i32 = 10;

/// The most frames one recording holds: 36 000, 20 minutes at 30 fps (every frame is kept until
/// the GIF is encoded). A longer span is a typo's zeros, refused before anything is allocated.
pub const MAX_FRAMES: usize = 36_000;
/// The most pixels of all the frames of one recording together: 2·10⁹ (8 GB as RGBA).
pub const MAX_RECORDING_PIXELS: u64 = 2_000_000_000;

/// The times of a recording at `fps` over `[t0, t1]`: t0, t0 + 1/fps, …, up to t1 (at least
/// one frame); more than [`MAX_FRAMES`] (or a span that is not a number of seconds) is refused.
pub fn frame_times(t0: f64, t1: f64, fps: f64) -> Result<Vec<f64>, RenderError> {
    let span = t1 - t0;
    let frames = span.max(0.0) * fps;
    if !(frames.is_finite() && frames < MAX_FRAMES as f64) {
        return Err(RenderError::TooManyFrames {
            seconds: span,
            fps,
            max: MAX_FRAMES,
        });
    }
    let count = (frames + 1e-9).floor() as usize + 1;
    Ok((0..count).map(|k| t0 + k as f64 / fps).collect())
}

/// Refuses a recording of `frames` frames of `width`×`height` past [`MAX_RECORDING_PIXELS`],
/// naming each factor.
pub fn check_recording_size(frames: usize, width: u32, height: u32) -> Result<(), RenderError> {
    let pixels = (frames as u64).saturating_mul(u64::from(width) * u64::from(height));
    if pixels > MAX_RECORDING_PIXELS {
        return Err(RenderError::TooManyPixels {
            frames,
            width,
            height,
            max: MAX_RECORDING_PIXELS,
        });
    }
    Ok(())
}

/// The trajectory `q` (rows at `t`, DoFs driving joints through `mapping`) at `time`, linear
/// between rows, as the robot's joint values (clamped to the limits, mimics applied).
pub fn pose_at(
    robot: &Robot,
    mapping: &[Option<usize>],
    t: &[f64],
    q: &DMatrix<f64>,
    time: f64,
) -> Vec<f64> {
    let n = t.len().min(q.nrows());
    let frame: Vec<f64> = if n == 0 {
        vec![0.0; q.ncols()]
    } else {
        let k = t[..n]
            .partition_point(|&x| x <= time)
            .clamp(1, n.max(2) - 1);
        let (a, b) = (k - 1, k.min(n - 1));
        let f = if b > a && t[b] > t[a] {
            ((time - t[a]) / (t[b] - t[a])).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (0..q.ncols())
            .map(|d| q[(a, d)] * (1.0 - f) + q[(b, d)] * f)
            .collect()
    };
    pose_from_frame(robot, mapping, &frame)
}

/// A camera that frames the robot over every pose of a movement.
pub fn framing(robot: &Robot, figures: &[Vec<nalgebra::Isometry3<f64>>]) -> OrbitCamera {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let n = robot.links.len().max(1);
    for links in figures.iter().flat_map(|f| f.chunks(n)) {
        let (l, h) = robot_bounds(robot, links);
        for k in 0..3 {
            lo[k] = lo[k].min(l[k]);
            hi[k] = hi[k].max(h[k]);
        }
    }
    if !lo[0].is_finite() {
        return OrbitCamera::default();
    }
    OrbitCamera::framing(lo, hi)
}

/// Renders the robot at each frame's link poses (several figures' one after another: ghosts
/// beside it, `robot::figures`), `progress(done, total)` after each frame.
#[cfg(not(target_arch = "wasm32"))]
pub fn record(
    off: &mut Offscreen,
    robot: &Robot,
    figures: &[Vec<nalgebra::Isometry3<f64>>],
    camera: &OrbitCamera,
    (width, height): (u32, u32),
    paths: &[Polyline],
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<Image>, RenderError> {
    off.set_robot(robot);
    let mut frames = Vec::with_capacity(figures.len());
    for (i, links) in figures.iter().enumerate() {
        frames.push(off.render(width, height, camera, links, paths)?);
        progress(i + 1, figures.len());
    }
    Ok(frames)
}

/// Hundredths of a second each frame shows at `fps`, rounded so the total stays exact (30 fps:
/// 3, 4, 3, 3, 4, 3, …).
pub fn gif_delays(frames: usize, fps: f64) -> Vec<u16> {
    let at = |k: usize| (100.0 * k as f64 / fps).round() as i64;
    (0..frames)
        .map(|k| (at(k + 1) - at(k)).clamp(1, u16::MAX as i64) as u16)
        .collect()
}

/// An animated GIF of `frames` (all of one size) at `fps`, looping.
pub fn encode_gif(frames: &[Image], fps: f64) -> Result<Vec<u8>, RenderError> {
    let bad = |e: String| RenderError::Encode(format!("GIF: {e}"));
    let Some(first) = frames.first() else {
        return Err(bad("no frames".into()));
    };
    let (w, h) = (first.width, first.height);
    if frames.iter().any(|f| f.width != w || f.height != h) {
        return Err(bad("frames of different sizes".into()));
    }
    let (w16, h16) = match (u16::try_from(w), u16::try_from(h)) {
        (Ok(a), Ok(b)) => (a, b),
        _ => return Err(bad(format!("{w}×{h} is larger than GIF allows (65535)"))),
    };
    let step = frames.len().div_ceil(PALETTE_FRAMES).max(1);
    let training: Vec<u8> = frames
        .iter()
        .step_by(step)
        .flat_map(|f| f.rgba.iter().copied())
        .collect();
    let quant = color_quant::NeuQuant::new(PALETTE_SAMPLING, 256, &training);
    let palette = quant.color_map_rgb();
    let mut out = Vec::new();
    {
        let mut enc =
            gif::Encoder::new(&mut out, w16, h16, &palette).map_err(|e| bad(e.to_string()))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|e| bad(e.to_string()))?;
        for (f, delay) in frames.iter().zip(gif_delays(frames.len(), fps)) {
            let indices: Vec<u8> = f
                .rgba
                .chunks_exact(4)
                .map(|p| quant.index_of(p) as u8)
                .collect();
            let frame = gif::Frame {
                width: w16,
                height: h16,
                delay,
                buffer: Cow::Owned(indices),
                ..gif::Frame::default()
            };
            enc.write_frame(&frame).map_err(|e| bad(e.to_string()))?;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_times_cover_the_span_at_the_rate() {
        assert_eq!(
            frame_times(0.0, 1.0, 4.0).unwrap(),
            vec![0.0, 0.25, 0.5, 0.75, 1.0]
        );
        assert_eq!(frame_times(0.0, 0.9, 2.0).unwrap(), vec![0.0, 0.5]);
        assert_eq!(frame_times(2.0, 2.0, 30.0).unwrap(), vec![2.0]);
        // a span of 10⁹ s, or of ±1e308 (inf), would have aborted on allocation
        for (t0, t1) in [(0.0, 1e9), (-1e308, 1e308), (0.0, f64::INFINITY)] {
            let e = frame_times(t0, t1, 30.0).unwrap_err().to_string();
            assert!(e.contains("36000 frames"), "{e}");
        }
        assert!(check_recording_size(1000, 640, 480).is_ok());
        let e = check_recording_size(30_000, 4096, 4096)
            .unwrap_err()
            .to_string();
        assert!(e.contains("30000 frames × 4096×4096 pixels"), "{e}");
    }

    #[test]
    fn delays_add_up_to_the_duration() {
        let d = gif_delays(30, 30.0);
        assert_eq!(d.iter().map(|&x| u32::from(x)).sum::<u32>(), 100);
        assert!(d.iter().all(|&x| x == 3 || x == 4));
        assert_eq!(gif_delays(4, 10.0), vec![10; 4]);
    }

    #[test]
    fn poses_interpolate_between_rows() {
        let (robot, _) = primos_robot::panda::builtin_panda().unwrap();
        let mapping = vec![robot.joint("panda_joint1"), robot.joint("panda_joint2")];
        let t = [0.0, 1.0, 3.0];
        let q = DMatrix::from_row_slice(3, 2, &[0.0, 0.0, 0.5, -0.2, 1.5, -0.6]);
        let j1 = mapping[0].unwrap();
        let j2 = mapping[1].unwrap();
        let at = |time| pose_at(&robot, &mapping, &t, &q, time);
        assert!((at(0.5)[j1] - 0.25).abs() < 1e-12);
        assert!((at(2.0)[j1] - 1.0).abs() < 1e-12);
        assert!((at(2.0)[j2] + 0.4).abs() < 1e-12);
        // before and after: the ends
        assert_eq!(at(-1.0)[j1], 0.0);
        assert!((at(9.0)[j1] - 1.5).abs() < 1e-12);
    }

    #[test]
    fn a_gif_decodes_with_its_frames_and_palette() {
        // two flat frames of different colours and one with both
        let flat = |c: [u8; 4]| Image {
            width: 8,
            height: 4,
            rgba: c.repeat(32),
        };
        let mut mixed = flat([200, 30, 30, 255]);
        mixed.rgba[..64].copy_from_slice(&[20, 20, 220, 255].repeat(16));
        let frames = [flat([200, 30, 30, 255]), flat([20, 20, 220, 255]), mixed];
        let bytes = encode_gif(&frames, 10.0).unwrap();
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut dec = options.read_info(bytes.as_slice()).unwrap();
        assert_eq!((dec.width(), dec.height()), (8, 4));
        let mut decoded = Vec::new();
        while let Some(f) = dec.read_next_frame().unwrap() {
            assert_eq!(f.delay, 10);
            decoded.push(f.buffer.to_vec());
        }
        assert_eq!(decoded.len(), 3);
        let close = |a: &[u8], b: &[u8]| a.iter().zip(b).all(|(x, y)| x.abs_diff(*y) <= 8);
        for (d, f) in decoded.iter().zip(&frames) {
            assert!(close(d, &f.rgba), "{:?} vs {:?}", &d[..8], &f.rgba[..8]);
        }
        assert!(encode_gif(&[], 10.0).is_err());
    }
}
