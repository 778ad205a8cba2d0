//! Human motion (issue 25, SPEC §12): ASF and BVH skeletons as robots, checked against poses
//! worked out by hand and against an independent implementation of SPEC §12 written here with
//! rotation matrices (not the robot model's joint chain); AMC and BVH motions read back against
//! their files; a via-point on the right hand of the built-in CMU skeleton.

use std::collections::HashMap;

use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};
use primos::io::asf::{Axis, Channel, Skeleton, parse_asf};
use primos::io::bvh::{BvhChannel, parse_bvh};
use primos::math::rng::Rng;
use primos::math::{FitParams, ProPrimos};
use primos::robot::Robot;
use primos::robot::cmu::{CMU_ASF, builtin_cmu};

/// A rotation about an axis, as a matrix.
fn r(axis: Axis, angle: f64) -> Matrix3<f64> {
    let a = match axis {
        Axis::X => Vector3::x_axis(),
        Axis::Y => Vector3::y_axis(),
        Axis::Z => Vector3::z_axis(),
    };
    *Rotation3::from_axis_angle(&a, angle).matrix()
}

/// (x, y, z) → (x, −z, y).
fn z_up(p: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(p.x, -p.z, p.y)
}

/// SPEC §12's ASF formulas, literally: every link's world position for DoF values by name.
fn asf_positions(sk: &Skeleton, dofs: &HashMap<String, f64>) -> HashMap<String, Vector3<f64>> {
    let v = |n: String| dofs.get(&n).copied().unwrap_or(0.0);
    let metres = 0.0254 / sk.length_unit;
    let c_of = |angles: [f64; 3], order: [Axis; 3]| {
        let mut c = Matrix3::identity();
        for (a, t) in order.iter().zip(angles) {
            c = r(*a, t) * c;
        }
        c
    };
    let m_of = |rx: f64, ry: f64, rz: f64| r(Axis::Z, rz) * r(Axis::Y, ry) * r(Axis::X, rx);
    let (mut t, mut rot) = (Vector3::zeros(), [0.0; 3]);
    for (k, c) in sk.root.order.iter().enumerate() {
        match c {
            Channel::Translation(a) => t[a.index()] = v(format!("root{k}")),
            Channel::Rotation(a) => rot[a.index()] = v(format!("root{k}")),
        }
    }
    let c_root = c_of(sk.root.orientation, sk.root.axis_order);
    let r_root = c_root * m_of(rot[0], rot[1], rot[2]) * c_root.transpose();
    let mut out = HashMap::from([("root".to_string(), z_up(t))]);
    let mut frame: Vec<Option<(Matrix3<f64>, Vector3<f64>)>> = vec![None; sk.bones.len()];
    for &b in &sk.order {
        let bone = &sk.bones[b];
        let (r_p, start) = bone.parent.map_or((r_root, t), |p| frame[p].unwrap());
        let mut angles = [0.0; 3];
        for (k, a) in bone.dofs.iter().enumerate() {
            angles[a.index()] = v(format!("{}{k}", bone.name));
        }
        let c = c_of(bone.axis, bone.axis_order);
        let r_b = r_p * c * m_of(angles[0], angles[1], angles[2]) * c.transpose();
        let end = start + bone.length * metres * r_b * Vector3::from(bone.direction);
        out.insert(bone.name.clone(), z_up(start));
        out.insert(format!("{}_end", bone.name), z_up(end));
        frame[b] = Some((r_b, end));
    }
    out
}

/// The robot's link positions for DoF values by joint name.
fn robot_positions(robot: &Robot, dofs: &HashMap<String, f64>) -> HashMap<String, Vector3<f64>> {
    let named: Vec<(String, f64)> = dofs.iter().map(|(k, v)| (k.clone(), *v)).collect();
    let q = robot.joint_values(&named).unwrap();
    let poses = robot.forward(&q);
    robot
        .links
        .iter()
        .zip(poses)
        .filter(|(l, _)| !l.frame_only)
        .map(|(l, p)| (l.name.clone(), p.translation.vector))
        .collect()
}

fn close(a: &HashMap<String, Vector3<f64>>, b: &HashMap<String, Vector3<f64>>, tol: f64) {
    assert_eq!(a.len(), b.len(), "the same links");
    for (name, p) in a {
        let q = b.get(name).unwrap_or_else(|| panic!("link {name} missing"));
        assert!((p - q).norm() < tol, "{name}: {p} vs {q}");
    }
}

const ONE_BONE: &str = "\
:units
  length 0.0254
  angle deg
:root
  order TX TY TZ RX RY RZ
  axis XYZ
  position 0 0 0
  orientation 0 0 0
:bonedata
  begin
    name a
    direction 1 0 0
    length 2
    axis 0 0 0 XYZ
    dof rx ry rz
  end
  begin
    name b
    direction 1 0 0
    length 1
    axis 0 0 90 XYZ
    dof rx
    limits (-45 90)
  end
:hierarchy
  begin
    root a
    a b
  end
";

fn at(robot: &Robot, dofs: &[(&str, f64)]) -> HashMap<String, Vector3<f64>> {
    robot_positions(
        robot,
        &dofs.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
    )
}

#[test]
fn a_one_bone_chain_is_where_the_hand_puts_it() {
    let robot = Robot::from_asf("one.asf", ONE_BONE).unwrap();
    let quarter = std::f64::consts::FRAC_PI_2;
    // at rest: a along ASF x (world x), 2 m (length unit 0.0254: inches → metres 1:1)
    let p = at(&robot, &[]);
    assert!((p["a_end"] - Vector3::new(2.0, 0.0, 0.0)).norm() < 1e-12);
    assert!((p["b_end"] - Vector3::new(3.0, 0.0, 0.0)).norm() < 1e-12);
    // rz 90°: a along ASF y, which is world z (Y up turned to Z up)
    let p = at(&robot, &[("a2", quarter)]);
    assert!((p["a_end"] - Vector3::new(0.0, 0.0, 2.0)).norm() < 1e-12);
    // b's axis is turned 90° about z, so its rx turns about ASF y: x → −z (ASF), world +y
    let p = at(&robot, &[("b0", quarter)]);
    assert!(
        (p["b_end"] - Vector3::new(2.0, 1.0, 0.0)).norm() < 1e-12,
        "{}",
        p["b_end"]
    );
    // the root's rotation order: M = Rz·Ry·Rx (x first), then the translation in metres
    let p = at(
        &robot,
        &[("root3", quarter), ("root5", quarter), ("root1", 0.5)],
    );
    // Rx(90) leaves x; Rz(90) turns x to y: a along ASF y → world z, root at ASF y 0.5 → world z
    assert!((p["root"] - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-12);
    assert!(
        (p["a_end"] - Vector3::new(0.0, 0.0, 2.5)).norm() < 1e-12,
        "{}",
        p["a_end"]
    );
    let p = at(&robot, &[("root4", quarter), ("root5", quarter)]);
    // Rz(90)·Ry(90): x → (0,0,−1) → stays (0,0,−1) under Rz; world (0, 1, 0)
    assert!(
        (p["a_end"] - Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-12,
        "{}",
        p["a_end"]
    );
    // limits from the file, degrees to radians; a DoF without limits has none
    let b0 = &robot.joints[robot.joint("b0").unwrap()];
    let (lo, hi) = b0.limits.unwrap();
    assert!((lo + 45f64.to_radians()).abs() < 1e-15 && (hi - quarter).abs() < 1e-15);
    assert!(robot.joints[robot.joint("a0").unwrap()].limits.is_none());
}

#[test]
fn the_cmu_skeleton_matches_an_independent_fk_at_random_poses() {
    let sk = parse_asf("cmu.asf", CMU_ASF).unwrap();
    let robot = builtin_cmu().unwrap();
    assert_eq!(sk.bones.len(), 30);
    let names = sk.dof_names();
    assert_eq!(names.len(), 62);
    // every DoF a joint of the robot by the channel's name
    for n in &names {
        assert!(robot.joint(n).is_some(), "{n}");
    }
    let mut rng = Rng::new(7);
    for _ in 0..20 {
        let dofs: HashMap<String, f64> = names
            .iter()
            .map(|n| {
                let scale = if n.starts_with("root") && n < &"root3".to_string() {
                    1.0
                } else {
                    3.0
                };
                (n.clone(), scale * (rng.uniform() - 0.5))
            })
            .collect();
        close(
            &asf_positions(&sk, &dofs),
            &robot_positions(&robot, &dofs),
            1e-12,
        );
    }
    assert_eq!(robot.links[robot.end_effector()].name, "rhand");
}

const BVH: &str = "HIERARCHY
ROOT Hips
{
  OFFSET 1 90 2
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT LeftUpLeg
  {
    OFFSET 10 -5 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT LeftLeg
    {
      OFFSET 0 -40 0
      CHANNELS 3 Xrotation Yrotation Zrotation
      End Site
      {
        OFFSET 0 -40 5
      }
    }
  }
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 2 Yrotation Xrotation
    JOINT RightHand
    {
      OFFSET -30 40 0
      End Site
      {
        OFFSET -10 0 0
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.008333
0 0 0 0 0 0 0 0 0 0 0 0 0 0
5 1 -3 30 -20 45 10 20 30 -60 15 5 25 -35
-2 0 4 170 80 -120 -90 45 0 100 -30 60 -170 90
";

/// SPEC §12's BVH rule, literally, with 4×4 matrices: parent · T(OFFSET) · T(positions) ·
/// R(rotations in the order listed), scaled to metres, Y up turned to Z up.
fn bvh_positions(text: &str, frame: usize) -> HashMap<String, Vector3<f64>> {
    let b = parse_bvh("t.bvh", text).unwrap();
    let row = &b.frames[frame];
    let mut col = 0;
    let mut world: Vec<nalgebra::Matrix4<f64>> = Vec::new();
    let mut out = HashMap::new();
    for j in &b.joints {
        let mut m = j.parent.map_or(nalgebra::Matrix4::identity(), |p| world[p]);
        m *= nalgebra::Matrix4::new_translation(&Vector3::from(j.offset));
        for c in &j.channels {
            let v = row[col];
            col += 1;
            match c {
                BvhChannel::Position(a) => {
                    let mut t = Vector3::zeros();
                    t[a.index()] = v * b.scale;
                    m *= nalgebra::Matrix4::new_translation(&t);
                }
                BvhChannel::Rotation(a) => m *= r(*a, v.to_radians()).to_homogeneous(),
            }
        }
        let p = |m: &nalgebra::Matrix4<f64>| z_up(Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]));
        out.insert(j.name.clone(), p(&m));
        for e in &j.end_sites {
            let end = m * nalgebra::Matrix4::new_translation(&Vector3::from(*e));
            out.insert(format!("{}_end", j.name), p(&end));
        }
        world.push(m);
    }
    out
}

#[test]
fn a_bvh_skeleton_matches_an_independent_fk_on_every_frame() {
    let robot = Robot::from_bvh("t.bvh", BVH).unwrap();
    let bvh = parse_bvh("t.bvh", BVH).unwrap();
    assert_eq!(bvh.scale, 0.01, "a person 85 units tall is in centimetres");
    let demo = bvh.demonstration("t.bvh").unwrap();
    let dofs = bvh.dof_names();
    assert_eq!(
        dofs[..4],
        [
            "Hips.Xposition",
            "Hips.Yposition",
            "Hips.Zposition",
            "Hips.Zrotation"
        ]
    );
    assert_eq!(dofs[12..], ["Spine.Yrotation", "Spine.Xrotation"]);
    let text = BVH.split("Frame Time: 0.008333\n").nth(1).unwrap();
    for (f, line) in text.lines().enumerate() {
        // the motion read back: positions in metres, angles in radians
        let file: Vec<f64> = line
            .split_whitespace()
            .map(|w| w.parse().unwrap())
            .collect();
        let row: Vec<f64> = primos_demo_row(&demo, f);
        for (k, (got, raw)) in row.iter().zip(&file).enumerate() {
            let want = if dofs[k].contains("position") {
                raw * 0.01
            } else {
                raw.to_radians()
            };
            assert!((got - want).abs() < 1e-15, "{}: {got} vs {want}", dofs[k]);
        }
        let by_name: HashMap<String, f64> = dofs.iter().cloned().zip(row).collect();
        close(
            &bvh_positions(BVH, f),
            &robot_positions(&robot, &by_name),
            1e-12,
        );
    }
    assert_eq!(robot.links[robot.end_effector()].name, "RightHand");
}

fn primos_demo_row(demo: &primos::io::file_demos::FileDemos, f: usize) -> Vec<f64> {
    demo.demos()[0].q().row(f).iter().copied().collect()
}

#[test]
fn the_shared_amc_walk_reads_back_and_stands_on_the_ground() {
    let Some(data) = crate::common::datasets() else {
        return;
    };
    let dir = data.join("mocap_skeleton");
    let ds = primos::io::files::load_dataset(
        &[dir.join("walk_01.amc")],
        None,
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    assert_eq!(ds.len(), 1);
    let d = &ds.demos()[0];
    assert_eq!(d.q().nrows(), 343);
    assert!((d.t()[1] - 1.0 / 120.0).abs() < 1e-15);
    // the first frame, as the file says it: "root 10.4194 16.7048 -30.1003 …", "lfemur -28.0191 …"
    let col = |n: &str| ds.dofs().iter().position(|d| d == n).unwrap();
    let metres = 0.0254 / 0.45;
    assert!((d.q()[(0, col("root1"))] - 16.7048 * metres).abs() < 1e-12);
    assert!((d.q()[(0, col("root3"))] - (-2.48972f64).to_radians()).abs() < 1e-12);
    assert!((d.q()[(0, col("lfemur0"))] - (-28.0191f64).to_radians()).abs() < 1e-12);
    assert!((d.q()[(0, col("rthumb1"))] - (-11.4046f64).to_radians()).abs() < 1e-12);
    // the channels are those of the MoCap CSVs, in their order
    let csv = std::fs::read_to_string(data.join("mocap_walk/demo_001.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').skip(1).collect();
    assert_eq!(ds.dofs(), header);
    // in metres the walk needs no root scale: its lowest point stays near the ground
    let robot = Robot::from_asf(
        "walk.asf",
        &std::fs::read_to_string(dir.join("walk.asf")).unwrap(),
    )
    .unwrap();
    let frames = frames_on(&robot, ds.dofs(), d.q());
    let lowest = robot.lowest_over(&frames, 1.0);
    assert!(lowest.abs() < primos::robot::ground::OFF_GROUND, "{lowest}");
    // the paper's preprocessed CSVs float or sink: the scale found puts them on the ground
    let walk = primos::io::files::load_dataset(
        &[data.join("mocap_walk/demo_001.csv")],
        None,
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    let frames = frames_on(&robot, walk.dofs(), walk.demos()[0].q());
    assert!(robot.lowest_over(&frames, 1.0).abs() > 0.1);
    let s = robot.ground_scale(&frames).unwrap();
    assert!(robot.lowest_over(&frames, s).abs() < 1e-9);
}

/// Robot joint values for a T×d matrix of the DoFs named `dofs`.
fn frames_on(robot: &Robot, dofs: &[String], q: &DMatrix<f64>) -> Vec<Vec<f64>> {
    let mapping = primos::robot::mapping::map_dofs(dofs, robot);
    let rows: Vec<Vec<f64>> = q.row_iter().map(|r| r.iter().copied().collect()).collect();
    let c = primos::robot::units::Conversion::identity(dofs.len());
    primos::robot::ground::robot_frames(robot, &mapping, &c, &rows, 1000)
}

#[test]
fn a_via_point_on_the_right_hand_is_met_within_a_millimetre() {
    let dir = tempfile::tempdir().unwrap();
    let model = ProPrimos::fit(
        &crate::common::cmu_dataset(1.0),
        &FitParams::new(10, None, 1e-6).unwrap(),
        4,
    )
    .unwrap();
    let m = dir.path().join("m.json");
    std::fs::write(&m, primos::io::model_to_json(&model).unwrap()).unwrap();
    let robot = builtin_cmu().unwrap();
    let mapping = primos::robot::mapping::map_dofs(model.dofs(), &robot);
    let hand = robot.link("rhand").unwrap();
    let hand_at = |row: &[f64]| {
        let mut q = vec![0.0; robot.joints.len()];
        for (d, j) in mapping.iter().enumerate() {
            q[j.unwrap()] = row[d];
        }
        robot.forward(&q)[hand].translation.vector
    };
    // a target a random movement of the model reaches, away from the mean
    let alpha = model
        .alpha_distribution()
        .sample(&mut Rng::new(3), 1)
        .remove(0);
    let w = model.weights(&alpha.map(|a| a * 2.0)).unwrap();
    let target_row = model.synthesizer(&[0.6]).trajectory(&w).unwrap();
    let target = hand_at(&target_row.row(0).iter().copied().collect::<Vec<_>>());
    let out_file = dir.path().join("t.json");
    let spec = format!(
        "phase=0.6,x={},y={},z={},link=rhand",
        target.x, target.y, target.z
    );
    let out = crate::common::primos(&[
        "sample",
        m.to_str().unwrap(),
        "--urdf",
        "builtin:cmu",
        "--root-scale",
        "1",
        "--steps",
        "11",
        "--via-ee",
        &spec,
        "-o",
        out_file.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", crate::common::stderr(&out));
    let t = primos::io::parse_trajectories("t.json", &std::fs::read(&out_file).unwrap()).unwrap();
    let mean = &t.trajectories[0].q;
    let mean_before = model
        .synthesizer(&[0.6])
        .trajectory(model.mean_weights())
        .unwrap();
    let before = hand_at(&mean_before.row(0).iter().copied().collect::<Vec<_>>());
    assert!(
        (before - target).norm() > 0.02,
        "the target is away from the mean"
    );
    let got = hand_at(&mean.row(6).iter().copied().collect::<Vec<_>>());
    assert!((got - target).norm() < 1e-3, "{} m", (got - target).norm());
}

#[test]
fn damaged_skeletons_exit_2_naming_the_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let bad_asf = dir.path().join("bad.asf");
    std::fs::write(&bad_asf, ONE_BONE.replace("a b\n", "a c\n")).unwrap();
    let bad_bvh = dir.path().join("bad.bvh");
    std::fs::write(&bad_bvh, BVH.replace("-2 0 4 170", "-2 0 170")).unwrap();
    for (file, words) in [(&bad_asf, "line 28"), (&bad_bvh, "line 39")] {
        let out = crate::common::primos(&["fk", file.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2));
        let e = crate::common::stderr(&out);
        assert!(
            e.contains(file.to_str().unwrap()) && e.contains(words),
            "{e}"
        );
    }
    // an AMC whose bone the skeleton lacks, as DATA: the file and line named
    let takes = dir.path().join("takes");
    std::fs::create_dir(&takes).unwrap();
    std::fs::write(takes.join("s.asf"), ONE_BONE).unwrap();
    let amc = takes.join("take.amc");
    std::fs::write(
        &amc,
        ":DEGREES\n1\nroot 0 0 0 0 0 0\nzz 1\n2\nroot 0 0 0 0 0 0\n",
    )
    .unwrap();
    let out = crate::common::primos(&[
        "fit",
        amc.to_str().unwrap(),
        "-o",
        dir.path().join("m.json").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let e = crate::common::stderr(&out);
    assert!(e.contains("take.amc: line 4") && e.contains("'zz'"), "{e}");
}

/// Data on the CMU channels open on the built-in person; a root translation not in metres is
/// scaled to put the feet on the ground, said, undoable, kept in the session; a principal
/// movement shows as two ghost figures beside the mean.
#[cfg(feature = "editor")]
#[test]
fn cmu_channel_data_open_on_the_built_in_person_standing_on_the_ground() {
    use primos::app::action::Picked;
    use primos::app::{Action, PrimosApp, State};
    let mut app = PrimosApp::new(State::default()).unwrap();
    let json = primos::io::demos_to_json(&crate::common::cmu_dataset(0.3)).unwrap();
    app.apply(Action::OpenFiles(vec![Picked::from_bytes(
        "walks.json",
        json.into_bytes(),
    )]));
    let robot = app.editor().robot().clone();
    assert_eq!(robot.name, "CMU skeleton (built in)");
    assert_eq!(robot.links[robot.end_effector()].name, "rhand");
    let said = app.message().unwrap_or_default().to_string();
    assert!(
        said.contains("sinks") && said.contains("scaled by"),
        "{said}"
    );
    let scale = app.editor().root_scale();
    assert!((2.5..4.5).contains(&scale), "{scale}");
    // at that scale the lowest point over the data is on the ground
    let ds = app.editor().dataset().unwrap();
    let mut frames = Vec::new();
    for d in ds.demos() {
        frames.extend(frames_on(&robot, ds.dofs(), d.q()));
    }
    assert!(robot.lowest_over(&frames, scale).abs() < 1e-6);
    // the data stay as they are: only the figure's root moves
    let before = app.editor().robot_pose();
    app.apply(Action::SetRootScale(1.0));
    let after = app.editor().robot_pose();
    let root1 = robot.joint("root1").unwrap();
    assert!((before[root1] - scale * after[root1]).abs() < 1e-9);
    app.apply(Action::Undo);
    assert_eq!(app.editor().root_scale(), scale);
    // the session keeps it
    let state = app.editor().edit_state();
    assert_eq!(state.root_scale, scale);
    // ω̄ ± Ω_1 beside the mean: three figures' link poses
    assert_eq!(app.editor().figure_poses().len(), robot.links.len());
    app.apply(Action::ShowPrincipal(Some(0)));
    let figures = app.editor().figure_poses();
    assert_eq!(figures.len(), 3 * robot.links.len());
    let n = robot.links.len();
    let root = robot.link("root").unwrap();
    let side = figures[n + root].translation.vector - figures[root].translation.vector;
    assert!(side.y > 0.3, "the ghost stands beside the mean: {side}");
}

/// The closed form of the root scale (max over frames of −f/h) against a bisection of the
/// lowest point over the movement, which rises with the scale.
#[test]
fn the_ground_scale_is_where_the_lowest_point_meets_the_ground() {
    let robot = builtin_cmu().unwrap();
    let ds = crate::common::cmu_dataset(0.3);
    let mut frames = Vec::new();
    for d in ds.demos() {
        frames.extend(frames_on(&robot, ds.dofs(), d.q()));
    }
    let s = robot.ground_scale(&frames).unwrap();
    let (mut lo, mut hi) = (0.01, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if robot.lowest_over(&frames, mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!((s - lo).abs() < 1e-9 * s, "{s} vs {lo}");
    // a URDF has no root translation: nothing to scale
    let (panda, _) = primos::robot::panda::builtin_panda().unwrap();
    assert!(panda.root_translation_joints().is_empty());
    assert_eq!(panda.ground_scale(&[vec![0.0; panda.joints.len()]]), None);
    // the root of a skeleton: its three translations, the BVH root's position channels too
    let names = |r: &Robot| -> Vec<String> {
        r.root_translation_joints()
            .iter()
            .map(|&j| r.joints[j].name.clone())
            .collect()
    };
    assert_eq!(names(&robot), ["root0", "root1", "root2"]);
    let bvh = Robot::from_bvh("t.bvh", BVH).unwrap();
    assert_eq!(
        names(&bvh),
        ["Hips.Xposition", "Hips.Yposition", "Hips.Zposition"]
    );
}
