//! Offscreen rendering on whatever adapter exists (CI installs Mesa's lavapipe). Without any
//! adapter the tests say so and skip.

use crate::common;

use crate::common::offscreen;
use primos::render::geometry::robot_bounds;
use primos::render::offscreen::{BACKGROUND, Image, Offscreen};
use primos::render::{OrbitCamera, Polyline};
use primos::robot::panda::builtin_panda;
use primos::robot::{MemoryMeshes, Robot};

fn background() -> [u8; 3] {
    BACKGROUND.map(|c| (c * 255.0).round() as u8)
}

/// Pixels that are clearly not the background.
fn covered(img: &Image) -> usize {
    let bg = background();
    img.rgba
        .chunks(4)
        .filter(|p| (0..3).any(|k| (p[k] as i32 - bg[k] as i32).abs() > 40))
        .count()
}

fn draw(off: &mut Offscreen, robot: &Robot, q: &[f64], paths: &[Polyline]) -> Image {
    off.set_robot(robot);
    let poses = robot.forward(q);
    let (lo, hi) = robot_bounds(robot, &poses);
    off.render(320, 240, &OrbitCamera::framing(lo, hi), &poses, paths)
        .unwrap()
}

#[test]
fn builtin_panda_draws_and_moves() {
    let Some(mut off) = offscreen() else { return };
    let (robot, _) = builtin_panda().unwrap();
    let zero = vec![0.0; robot.joints.len()];
    let a = draw(&mut off, &robot, &zero, &[]);
    assert_eq!((a.width, a.height, a.rgba.len()), (320, 240, 320 * 240 * 4));
    let n = covered(&a);
    assert!(
        n > 320 * 240 / 50,
        "the robot covers only {n} pixels on {}",
        off.adapter_name()
    );
    // the corner is background
    let bg = background();
    let px = a.pixel(2, 2);
    assert!(
        (0..3).all(|k| (px[k] as i32 - bg[k] as i32).abs() <= 2),
        "{px:?}"
    );
    let bent = robot
        .joint_values(&[("panda_joint2".into(), 1.0), ("panda_joint4".into(), -1.0)])
        .unwrap();
    let b = draw(&mut off, &robot, &bent, &[]);
    let differing = a
        .rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .filter(|(x, y)| x != y)
        .count();
    assert!(
        differing > 1000,
        "another pose changed only {differing} pixels"
    );
    let png = a.to_png().unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn a_mesh_robot_draws() {
    let Some(mut off) = offscreen() else { return };
    // a tetrahedron in an OBJ file, picked "in memory" as the browser would
    let obj = "v 0 0 0\nv 0.5 0 0\nv 0 0.5 0\nv 0 0 0.5\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    let urdf = r#"<robot name="t"><link name="base"><visual><geometry><mesh filename="package://tet/tet.obj"/></geometry>
        <material name="red"><color rgba="0.9 0.1 0.1 1"/></material></visual></link></robot>"#;
    let mut files = MemoryMeshes::default();
    files
        .files
        .insert("tet.obj".into(), obj.as_bytes().to_vec());
    let (robot, warnings) = Robot::from_urdf("t.urdf", urdf, &files).unwrap();
    assert!(warnings.is_empty());
    let img = draw(&mut off, &robot, &[], &[]);
    let red = img
        .rgba
        .chunks(4)
        .filter(|p| p[0] > 120 && p[1] < 80 && p[2] < 80)
        .count();
    assert!(red > 500, "{red} red pixels");
}

#[test]
fn paths_draw_in_their_colour() {
    let Some(mut off) = offscreen() else { return };
    let (robot, _) = builtin_panda().unwrap();
    let zero = vec![0.0; robot.joints.len()];
    let path = Polyline {
        points: (0..50)
            .map(|i| [0.6 * (i as f32 / 49.0) - 0.3, 0.5, 0.3])
            .collect(),
        color: [0.0, 0.8, 0.0, 1.0],
    };
    let img = draw(&mut off, &robot, &zero, &[path]);
    let green = img
        .rgba
        .chunks(4)
        .filter(|p| p[1] > 150 && p[0] < 100 && p[2] < 100)
        .count();
    assert!(green > 20, "{green} green pixels");
}

#[test]
fn meshed_panda_draws() {
    let Some(datasets) = common::datasets() else {
        return;
    };
    let Some(mut off) = offscreen() else { return };
    let robots = datasets.parent().unwrap().join("robots");
    let urdf = robots.join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    let (robot, _) =
        primos::robot::load_urdf_file(&urdf, &[robots], &primos::io::files::Inputs::new()).unwrap();
    let q = vec![0.0; robot.joints.len()];
    let img = draw(&mut off, &robot, &q, &[]);
    assert!(covered(&img) > 320 * 240 / 60);
    // the DAE colours survive: there are dark pixels (the black joint covers) and light ones
    let dark = img
        .rgba
        .chunks(4)
        .filter(|p| p[0] < 60 && p[1] < 60 && p[2] < 60)
        .count();
    assert!(dark > 50, "{dark} dark pixels");
}

#[test]
fn bad_sizes_are_errors() {
    let Some(mut off) = offscreen() else { return };
    let (robot, _) = builtin_panda().unwrap();
    off.set_robot(&robot);
    let poses = robot.forward(&vec![0.0; robot.joints.len()]);
    let e = off
        .render(0, 10, &OrbitCamera::default(), &poses, &[])
        .unwrap_err();
    assert!(e.to_string().contains("not supported"));
}

/// The browser's way: a frame's pixels come back by polling alone, at a later call, and equal
/// those of a frame waited for.
#[test]
fn a_frame_read_back_by_polling_equals_one_waited_for() {
    let Some(mut off) = offscreen() else { return };
    let (robot, _) = builtin_panda().unwrap();
    let q = vec![0.3; robot.joints.len()];
    let waited = draw(&mut off, &robot, &q, &[]);
    let poses = robot.forward(&q);
    let (lo, hi) = robot_bounds(&robot, &poses);
    let camera = OrbitCamera::framing(lo, hi);
    let pending = off.start_frame(320, 240, &camera, &poses, &[]).unwrap();
    let mut polls = 0;
    let polled = loop {
        polls += 1;
        if let Some(image) = pending.try_take(off.device()) {
            break image.unwrap();
        }
        assert!(polls < 1_000_000, "the frame never came back");
        std::thread::yield_now();
    };
    assert_eq!(polled, waited);
    // taken once: nothing more comes
    assert!(pending.try_take(off.device()).is_none());
}
