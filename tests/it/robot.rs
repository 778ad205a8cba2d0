//! Robots from URDF: forward kinematics against independent numbers, and bad robot files.

use crate::common;

use std::path::PathBuf;

use nalgebra::{Matrix4, Vector3};
use primos::math::rng::Rng;
use primos::robot::packages::PackageSearch;
use primos::robot::panda::builtin_panda;
use primos::robot::{FileMeshes, MeshSource, NoMeshes, Robot, RobotError, Shape};

fn pos(robot: &Robot, q: &[f64], link: &str) -> Vector3<f64> {
    robot.forward(q)[robot.link(link).unwrap()]
        .translation
        .vector
}

fn close(a: Vector3<f64>, b: [f64; 3]) -> bool {
    (a - Vector3::from(b)).norm() < 1e-9
}

#[test]
fn builtin_panda_matches_published_facts() {
    let (robot, warnings) = builtin_panda().unwrap();
    assert!(warnings.is_empty());
    let q = vec![0.0; robot.joints.len()];
    assert!(close(pos(&robot, &q, "panda_link8"), [0.088, 0.0, 0.926]));
    assert!(close(
        pos(&robot, &q, "panda_hand_tcp"),
        [0.088, 0.0, 0.8226]
    ));
    let names: Vec<&str> = robot
        .active_joints()
        .iter()
        .map(|&j| robot.joints[j].name.as_str())
        .collect();
    assert_eq!(
        names[..7],
        [
            "panda_joint1",
            "panda_joint2",
            "panda_joint3",
            "panda_joint4",
            "panda_joint5",
            "panda_joint6",
            "panda_joint7"
        ]
    );
    assert_eq!(
        robot.joints[robot.joint("panda_joint4").unwrap()].limits,
        Some((-3.0718, -0.0698))
    );
}

#[test]
fn real_panda_with_meshes_agrees_with_builtin() {
    let Some(datasets) = common::datasets() else {
        return;
    };
    let robots = datasets.parent().unwrap().join("robots");
    let urdf = robots.join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    let (real, warnings) = primos::robot::load_urdf_file(
        &urdf,
        std::slice::from_ref(&robots),
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    let meshes = real
        .links
        .iter()
        .flat_map(|l| &l.visuals)
        .filter(|v| matches!(&v.shape, Shape::Mesh { mesh: Some(_), .. }))
        .count();
    assert!(meshes >= 10, "{meshes} meshes loaded");
    let (ours, _) = builtin_panda().unwrap();
    let mut rng = Rng::new(4);
    for _ in 0..20 {
        let named: Vec<(String, f64)> = (1..=7)
            .map(|i| (format!("panda_joint{i}"), rng.uniform() * 4.0 - 2.0))
            .collect();
        let qa = real.joint_values(&named).unwrap();
        let qb = ours.joint_values(&named).unwrap();
        for link in [
            "panda_link1",
            "panda_link4",
            "panda_link7",
            "panda_link8",
            "panda_hand_tcp",
        ] {
            assert!(
                (pos(&real, &qa, link) - pos(&ours, &qb, link)).norm() < 1e-12,
                "{link}"
            );
        }
    }
    // without package paths too: example-robot-data is a folder above the URDF's
    let (alone, warnings) =
        primos::robot::load_urdf_file(&urdf, &[], &primos::io::files::Inputs::new()).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(mesh_count(&alone), meshes);
}

const PLANAR: &str = r#"<robot name="planar">
  <link name="base"/><link name="upper"/><link name="lower"/><link name="tip"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="elbow" type="continuous"><origin xyz="0.7 0 0"/><parent link="upper"/><child link="lower"/><axis xyz="0 0 1"/></joint>
  <joint name="end" type="fixed"><origin xyz="0.4 0 0"/><parent link="lower"/><child link="tip"/></joint>
</robot>"#;

#[test]
fn two_link_planar_arm_in_closed_form() {
    let (robot, _) = Robot::from_urdf("planar.urdf", PLANAR, &NoMeshes).unwrap();
    for (a, b) in [(0.0, 0.0), (0.3, -1.1), (2.0, 0.5), (-1.0, 3.0)] {
        let q = robot
            .joint_values(&[("shoulder".into(), a), ("elbow".into(), b)])
            .unwrap();
        let x = 0.7 * f64::cos(a) + 0.4 * f64::cos(a + b);
        let y = 0.7 * f64::sin(a) + 0.4 * f64::sin(a + b);
        assert!(close(pos(&robot, &q, "tip"), [x, y, 0.0]));
    }
    assert_eq!(
        robot.link_path(robot.end_effector(), &[vec![0.0; 3]])[0].x,
        1.1
    );
}

#[test]
fn prismatic_and_mimic_joints() {
    let urdf = r#"<robot name="slide">
      <link name="base"/><link name="carriage"/><link name="twin"/>
      <joint name="slide" type="prismatic"><origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/><parent link="base"/><child link="carriage"/>
        <axis xyz="1 0 0"/><limit lower="0" upper="2" effort="1" velocity="1"/></joint>
      <joint name="follow" type="prismatic"><parent link="base"/><child link="twin"/><axis xyz="0 0 1"/>
        <limit lower="-5" upper="5" effort="1" velocity="1"/><mimic joint="slide" multiplier="-2" offset="0.5"/></joint>
    </robot>"#;
    let (robot, _) = Robot::from_urdf("slide.urdf", urdf, &NoMeshes).unwrap();
    let q = robot.joint_values(&[("slide".into(), 0.3)]).unwrap();
    // the x axis of the rotated joint frame points along world y
    assert!(close(pos(&robot, &q, "carriage"), [0.0, 0.3, 1.0]));
    assert!(close(pos(&robot, &q, "twin"), [0.0, 0.0, -2.0 * 0.3 + 0.5]));
}

/// A straightforward reference: 4×4 matrices, R = Rz(yaw)·Ry(pitch)·Rx(roll), Rodrigues for the axis.
fn reference_fk(robot: &Robot, q: &[f64]) -> Vec<Matrix4<f64>> {
    let rot = |axis: Vector3<f64>, a: f64| {
        let k = axis.normalize();
        let kx = nalgebra::Matrix3::new(0.0, -k.z, k.y, k.z, 0.0, -k.x, -k.y, k.x, 0.0);
        nalgebra::Matrix3::identity() + kx * a.sin() + kx * kx * (1.0 - a.cos())
    };
    let homog = |r: nalgebra::Matrix3<f64>, t: Vector3<f64>| {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&t);
        m
    };
    let mut out = vec![Matrix4::identity(); robot.links.len()];
    for &ji in &robot.order {
        let j = &robot.joints[ji];
        let origin = j.parent_from_joint.to_homogeneous();
        let motion = match j.kind {
            primos::robot::JointKind::Revolute | primos::robot::JointKind::Continuous => {
                homog(rot(j.axis.into_inner(), q[ji]), Vector3::zeros())
            }
            primos::robot::JointKind::Prismatic => {
                homog(nalgebra::Matrix3::identity(), j.axis.into_inner() * q[ji])
            }
            primos::robot::JointKind::Fixed => Matrix4::identity(),
        };
        out[j.child] = out[j.parent] * origin * motion;
    }
    out
}

#[test]
fn random_configurations_match_matrix_reference() {
    let (robot, _) = builtin_panda().unwrap();
    let mut rng = Rng::new(12);
    for _ in 0..50 {
        let mut q: Vec<f64> = (0..robot.joints.len())
            .map(|_| rng.uniform() * 6.0 - 3.0)
            .collect();
        robot.apply_mimics(&mut q);
        let got = robot.forward(&q);
        let want = reference_fk(&robot, &q);
        for (g, w) in got.iter().zip(&want) {
            assert!((g.to_homogeneous() - w).abs().max() < 1e-12);
        }
    }
    // the origin rotation itself, checked against explicit Rz·Ry·Rx
    let iso = primos::robot::model::pose([0.0; 3], [0.3, -0.2, 1.1]);
    let (r, p, y) = (0.3f64, -0.2f64, 1.1f64);
    let rx = nalgebra::Matrix3::new(1.0, 0.0, 0.0, 0.0, r.cos(), -r.sin(), 0.0, r.sin(), r.cos());
    let ry = nalgebra::Matrix3::new(p.cos(), 0.0, p.sin(), 0.0, 1.0, 0.0, -p.sin(), 0.0, p.cos());
    let rz = nalgebra::Matrix3::new(y.cos(), -y.sin(), 0.0, y.sin(), y.cos(), 0.0, 0.0, 0.0, 1.0);
    assert!(
        (iso.rotation.to_rotation_matrix().into_inner() - rz * ry * rx)
            .abs()
            .max()
            < 1e-15
    );
}

fn load(text: &str) -> Result<Robot, RobotError> {
    Robot::from_urdf("bad.urdf", text, &NoMeshes).map(|(r, _)| r)
}

#[test]
fn bad_robot_files_are_clear_errors() {
    let msg = |t: &str| load(t).unwrap_err().to_string();
    assert!(msg("<robot name='x'><link name='a'>").contains("bad.urdf: not a valid URDF"));
    assert!(msg("<robot name='x'><link name='a'/><joint name='j' type='fixed'><parent link='a'/><child link='zz'/></joint></robot>")
        .contains("joint 'j' names the child link 'zz', which does not exist"));
    assert!(
        msg("<robot name='x'><link name='a'/><link name='b'/></robot>")
            .contains("2 root links (a, b)")
    );
    let cycle = "<robot name='x'><link name='a'/><link name='b'/>
        <joint name='j1' type='fixed'><parent link='a'/><child link='b'/></joint>
        <joint name='j2' type='fixed'><parent link='b'/><child link='a'/></joint></robot>";
    assert!(msg(cycle).contains("cycle"));
    let unknown = "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='weird'><parent link='a'/><child link='b'/></joint></robot>";
    assert!(
        msg(unknown).contains("not a valid URDF"),
        "{}",
        msg(unknown)
    );
    let mimic = "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/><limit lower='0' upper='1' effort='1' velocity='1'/><mimic joint='nope'/></joint></robot>";
    assert!(msg(mimic).contains("mimics 'nope'"));
    let nan = "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='fixed'><parent link='a'/><child link='b'/><origin xyz='1 NaN 2'/></joint></robot>";
    assert_eq!(
        msg(nan),
        "bad.urdf: joint 'j' has <origin xyz> \"1 NaN 2\": every value must be a finite number"
    );
    assert!(msg(&nan.replace("xyz='1 NaN 2'", "rpy='0 inf 0'")).contains("<origin rpy>"));
    let nan_mimic = mimic
        .replace("<mimic joint='nope'/>", "")
        .replace(
            "</joint></robot>",
            "</joint><link name='c'/><joint name='k' type='revolute'><parent link='b'/><child link='c'/><axis xyz='0 0 1'/><limit lower='0' upper='1' effort='1' velocity='1'/><mimic joint='j' multiplier='NaN'/></joint></robot>",
        );
    assert!(
        msg(&nan_mimic).contains("joint 'k' has <mimic multiplier offset> \"NaN 0\""),
        "{}",
        msg(&nan_mimic)
    );
    // a limit that is no number, or upside down, or a negative velocity: refused, not ignored
    let limited = mimic.replace("<mimic joint='nope'/>", "");
    for (limit, words) in [
        (
            "lower='nan' upper='1' effort='1' velocity='1'",
            "<limit lower upper> \"NaN 1\"",
        ),
        (
            "lower='1' upper='0' effort='1' velocity='1'",
            "<limit lower upper> \"1 0\"",
        ),
        (
            "lower='0' upper='1' effort='1' velocity='-1'",
            "<limit velocity> \"-1\"",
        ),
        (
            "lower='0' upper='1' effort='1' velocity='inf'",
            "<limit velocity> \"inf\"",
        ),
    ] {
        let text = limited.replace("lower='0' upper='1' effort='1' velocity='1'", limit);
        assert!(
            msg(&text).contains(&format!("joint 'j' has {words}")),
            "{}",
            msg(&text)
        );
    }
    let err = primos::robot::load_urdf_file(
        std::path::Path::new("/nonexistent/robot.urdf"),
        &[],
        &primos::io::files::Inputs::new(),
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .contains("/nonexistent/robot.urdf: cannot read it")
    );
    let (robot, _) = builtin_panda().unwrap();
    assert!(
        robot
            .joint_values(&[("elbow".into(), 1.0)])
            .unwrap_err()
            .to_string()
            .contains("'elbow' is not a joint")
    );
}

#[test]
fn missing_and_corrupt_meshes_leave_the_robot_loadable() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("pkg/meshes")).unwrap();
    std::fs::write(
        dir.path().join("pkg/meshes/broken.stl"),
        b"solid x\nfacet normal 0 0",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("pkg/meshes/good.stl"),
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n",
    )
    .unwrap();
    let urdf = r#"<robot name="m"><link name="a">
        <visual><geometry><mesh filename="package://pkg/meshes/good.stl" scale="2 2 2"/></geometry></visual>
        <visual><geometry><mesh filename="package://pkg/meshes/broken.stl"/></geometry></visual>
        <visual><geometry><mesh filename="package://elsewhere/m.dae"/></geometry></visual>
      </link></robot>"#;
    let meshes = FileMeshes {
        base_dir: dir.path().to_path_buf(),
        packages: PackageSearch {
            package_paths: vec![dir.path().to_path_buf()],
            ..Default::default()
        },
        ..Default::default()
    };
    let (robot, warnings) = Robot::from_urdf("m.urdf", urdf, &meshes).unwrap();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].0.contains("broken.stl"));
    assert!(
        warnings[1].0.contains("package://elsewhere/m.dae") && warnings[1].0.contains("looked in")
    );
    let Shape::Mesh { mesh: Some(m), .. } = &robot.links[0].visuals[0].shape else {
        panic!()
    };
    assert_eq!(m.bounds().unwrap().1, [2.0, 2.0, 0.0]);
}

#[test]
fn dof_names_map_to_joints() {
    use primos::robot::mapping::{map_dofs, pose_from_frame};
    let (robot, _) = builtin_panda().unwrap();
    let names = |m: &[Option<usize>]| {
        m.iter()
            .map(|j| j.map(|j| robot.joints[j].name.clone()))
            .collect::<Vec<_>>()
    };
    // panda_reach_target: d0…d6 by order of the movable joints
    let dofs: Vec<String> = (0..7).map(|i| format!("d{i}")).collect();
    let m = map_dofs(&dofs, &robot);
    assert_eq!(names(&m)[6].as_deref(), Some("panda_joint7"));
    assert_eq!(names(&m)[0].as_deref(), Some("panda_joint1"));
    // exact and case-insensitive names win; unmatched DoFs stay unmapped then
    let dofs = vec![
        "PANDA_JOINT2".to_string(),
        "panda_joint1".to_string(),
        "time_of_day".to_string(),
    ];
    let m = map_dofs(&dofs, &robot);
    assert_eq!(
        names(&m),
        vec![
            Some("panda_joint2".into()),
            Some("panda_joint1".into()),
            None
        ]
    );
    // LeRobot's names: a `.pos` suffix dropped, after the exact names
    let dofs = vec![
        "panda_joint3.pos".to_string(),
        "Panda_Joint5.POS".to_string(),
        "panda_joint3".to_string(),
    ];
    let m = map_dofs(&dofs, &robot);
    assert_eq!(
        names(&m),
        vec![
            None,
            Some("panda_joint5".into()),
            Some("panda_joint3".into())
        ]
    );
    // display poses are clamped to the limits, mimics follow
    let dofs = vec![
        "panda_joint4".to_string(),
        "panda_finger_joint1".to_string(),
    ];
    let m = map_dofs(&dofs, &robot);
    let q = pose_from_frame(&robot, &m, &[1.0, 0.5]);
    assert_eq!(q[robot.joint("panda_joint4").unwrap()], -0.0698);
    assert_eq!(q[robot.joint("panda_finger_joint2").unwrap()], 0.04);
}

/// A UR5-like arm: six revolute joints, offsets along every axis, a tool frame.
const UR_LIKE: &str = r#"<robot name="ur_like">
  <link name="base_link"/><link name="shoulder"/><link name="upper_arm"/><link name="forearm"/>
  <link name="wrist_1"/><link name="wrist_2"/><link name="wrist_3"/><link name="tool0"/>
  <joint name="shoulder_pan" type="revolute"><parent link="base_link"/><child link="shoulder"/>
    <origin xyz="0 0 0.089" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-6.28" upper="6.28" effort="150" velocity="3.15"/></joint>
  <joint name="shoulder_lift" type="revolute"><parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0 0.136 0" rpy="0 1.5708 0"/><axis xyz="0 1 0"/><limit lower="-6.28" upper="6.28" effort="150" velocity="3.15"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0 -0.120 0.425" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-3.14" upper="3.14" effort="150" velocity="3.15"/></joint>
  <joint name="wrist_1_joint" type="revolute"><parent link="forearm"/><child link="wrist_1"/>
    <origin xyz="0 0 0.392" rpy="0 1.5708 0"/><axis xyz="0 1 0"/><limit lower="-6.28" upper="6.28" effort="28" velocity="3.2"/></joint>
  <joint name="wrist_2_joint" type="revolute"><parent link="wrist_1"/><child link="wrist_2"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-6.28" upper="6.28" effort="28" velocity="3.2"/></joint>
  <joint name="wrist_3_joint" type="revolute"><parent link="wrist_2"/><child link="wrist_3"/>
    <origin xyz="0 0 0.095" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-6.28" upper="6.28" effort="28" velocity="3.2"/></joint>
  <joint name="tool" type="fixed"><parent link="wrist_3"/><child link="tool0"/>
    <origin xyz="0 0.082 0" rpy="-1.5708 0 0"/></joint>
</robot>"#;

/// ∂x/∂q by central differences (mimic joints following their targets).
fn numeric_jacobian(robot: &Robot, q: &[f64], link: usize) -> nalgebra::Matrix3xX<f64> {
    let h = 1e-6;
    let mut jac = nalgebra::Matrix3xX::zeros(robot.joints.len());
    for j in 0..robot.joints.len() {
        if !robot.joints[j].kind.is_movable() || robot.joints[j].mimic.is_some() {
            continue;
        }
        let at = |delta: f64| {
            let mut qq = q.to_vec();
            qq[j] += delta;
            robot.apply_mimics(&mut qq);
            robot.forward(&qq)[link].translation.vector
        };
        jac.set_column(j, &((at(h) - at(-h)) / (2.0 * h)));
    }
    jac
}

#[test]
fn jacobians_equal_finite_differences_on_random_configurations() {
    let (ur, _) = Robot::from_urdf("ur_like.urdf", UR_LIKE, &NoMeshes).unwrap();
    let (panda, _) = builtin_panda().unwrap();
    let mut rng = Rng::new(11);
    for robot in [&ur, &panda] {
        let ee = robot.end_effector();
        for _ in 0..25 {
            let mut q: Vec<f64> = (0..robot.joints.len())
                .map(|_| 1.5 * rng.normal())
                .collect();
            robot.apply_mimics(&mut q);
            let (x, jac) = robot.position_jacobian(&q, ee);
            assert!((x - robot.forward(&q)[ee].translation.vector).norm() < 1e-12);
            let fd = numeric_jacobian(robot, &q, ee);
            assert!(
                (&jac - &fd).abs().max() < 1e-7,
                "{}: {jac} vs {fd}",
                robot.name
            );
        }
    }
    assert_eq!(ur.links[ur.end_effector()].name, "tool0");
    assert_eq!(ur.joints[1].velocity, Some(3.15));
}

#[test]
fn the_end_effector_is_a_tcp_then_a_hand_then_the_deepest_link() {
    let (panda, _) = builtin_panda().unwrap();
    assert_eq!(panda.links[panda.end_effector()].name, "panda_hand_tcp");
    // a hand with fingers below it: the hand, not a finger
    let gripper = r#"<robot name="g">
      <link name="base"/><link name="arm"/><link name="Gripper_Hand"/><link name="finger"/><link name="tip"/>
      <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="j2" type="fixed"><parent link="arm"/><child link="Gripper_Hand"/></joint>
      <joint name="j3" type="prismatic"><parent link="Gripper_Hand"/><child link="finger"/><axis xyz="1 0 0"/>
        <limit lower="0" upper="0.04" effort="1" velocity="1"/></joint>
      <joint name="j4" type="fixed"><parent link="finger"/><child link="tip"/></joint>
    </robot>"#;
    let (g, _) = Robot::from_urdf("g.urdf", gripper, &NoMeshes).unwrap();
    assert_eq!(g.links[g.end_effector()].name, "Gripper_Hand");
    // no such frame: the deepest link
    let plain = gripper.replace("Gripper_Hand", "wrist");
    let (p, _) = Robot::from_urdf("p.urdf", &plain, &NoMeshes).unwrap();
    assert_eq!(p.links[p.end_effector()].name, "tip");
}

fn mesh_count(robot: &Robot) -> usize {
    robot
        .links
        .iter()
        .flat_map(|l| &l.visuals)
        .filter(|v| matches!(&v.shape, Shape::Mesh { mesh: Some(_), .. }))
        .count()
}

/// The UR5 layout of example-robot-data: `…/example-robot-data/robots/ur_description/urdf/
/// ur5_robot.urdf` with meshes `package://example-robot-data/robots/ur_description/meshes/…`,
/// built here from the shared Panda (its meshes linked, its URDF renamed). It loads with every
/// mesh and no package path: the folder two levels above the URDF's is the package by its name.
#[cfg(unix)]
#[test]
fn a_ur5_style_layout_finds_its_meshes_without_flags() {
    let Some(datasets) = common::datasets() else {
        return;
    };
    let panda = datasets
        .parent()
        .unwrap()
        .join("robots/example-robot-data/robots/panda_description");
    let tmp = tempfile::tempdir().unwrap();
    let ur = tmp
        .path()
        .join("lab/example-robot-data/robots/ur_description");
    std::fs::create_dir_all(ur.join("urdf")).unwrap();
    std::os::unix::fs::symlink(panda.join("meshes"), ur.join("meshes")).unwrap();
    let text = std::fs::read_to_string(panda.join("urdf/panda.urdf"))
        .unwrap()
        .replace("panda_description", "ur_description");
    assert!(text.contains("package://example-robot-data/robots/ur_description/meshes/"));
    let urdf = ur.join("urdf/ur5_robot.urdf");
    std::fs::write(&urdf, text).unwrap();
    let loaded =
        primos::robot::load_urdf_found(&urdf, &[], &primos::io::files::Inputs::new()).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    assert!(mesh_count(&loaded.robot) >= 10);
    // the folder that holds the package, to remember as a package path
    assert_eq!(loaded.package_roots, vec![tmp.path().join("lab")]);
}

#[test]
fn each_package_rule_on_a_tree_and_every_place_searched_when_none_finds_it() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    let put = |rel: &str| {
        let p = t.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, stl).unwrap();
    };
    let found = |meshes: &FileMeshes, uri: &str| meshes.read(uri).map(|(name, _)| name);
    let walk = |dir: &str| FileMeshes::new(&t.join(dir), &[]);
    // the URDF's folder is inside the package, named so
    put("ws/arm/meshes/a.stl");
    std::fs::create_dir_all(t.join("ws/arm/urdf")).unwrap();
    assert_eq!(
        found(&walk("ws/arm/urdf"), "package://arm/meshes/a.stl").unwrap(),
        t.join("ws/arm/meshes/a.stl").display().to_string()
    );
    // inside a package named by its package.xml (a checkout folder named otherwise)
    put("src/arm_ros-main/meshes/b.stl");
    std::fs::write(
        t.join("src/arm_ros-main/package.xml"),
        "<package format=\"3\"><name>arm_description</name></package>",
    )
    .unwrap();
    std::fs::create_dir_all(t.join("src/arm_ros-main/urdf")).unwrap();
    assert_eq!(
        found(
            &walk("src/arm_ros-main/urdf"),
            "package://arm_description/meshes/b.stl"
        )
        .unwrap(),
        t.join("src/arm_ros-main/meshes/b.stl")
            .display()
            .to_string()
    );
    // a folder above contains the package
    put("robots/gripper/meshes/c.stl");
    std::fs::create_dir_all(t.join("robots/urdf/arms")).unwrap();
    let m = walk("robots/urdf/arms");
    assert_eq!(
        found(&m, "package://gripper/meshes/c.stl").unwrap(),
        t.join("robots/gripper/meshes/c.stl").display().to_string()
    );
    assert_eq!(
        m.found_roots.borrow().iter().cloned().collect::<Vec<_>>(),
        vec![t.join("robots")]
    );
    // AMENT_PREFIX_PATH: <prefix>/share/<pkg>, before the walk up
    put("install/hand/share/hand/meshes/d.stl");
    put("elsewhere/hand/meshes/d.stl");
    let prefixes = std::env::join_paths([t.join("nothing"), t.join("install/hand")]).unwrap();
    let ament = FileMeshes {
        base_dir: t.join("elsewhere/urdf"),
        packages: PackageSearch::from_vars(&[], &t.join("elsewhere/urdf"), None, Some(&prefixes)),
        ..Default::default()
    };
    assert_eq!(
        found(&ament, "package://hand/meshes/d.stl").unwrap(),
        t.join("install/hand/share/hand/meshes/d.stl")
            .display()
            .to_string()
    );
    // the given package paths come first of all
    put("given/hand/meshes/d.stl");
    let given = FileMeshes {
        packages: PackageSearch::from_vars(
            &[t.join("given")],
            &t.join("elsewhere/urdf"),
            None,
            Some(&prefixes),
        ),
        ..Default::default()
    };
    assert_eq!(
        found(&given, "package://hand/meshes/d.stl").unwrap(),
        t.join("given/hand/meshes/d.stl").display().to_string()
    );
    // nothing finds it: the message lists every place searched, the root's included
    let none = FileMeshes {
        packages: PackageSearch::from_vars(
            &[t.join("given")],
            &t.join("robots/urdf/arms"),
            Some(std::ffi::OsStr::new("/ros1")),
            Some(&prefixes),
        ),
        ..Default::default()
    };
    let e = found(&none, "package://nope/m.stl").unwrap_err().0;
    for place in [
        t.join("given/nope/m.stl"),
        PathBuf::from("/ros1/nope/m.stl"),
        t.join("install/hand/share/nope/m.stl"),
        t.join("robots/urdf/arms/nope/m.stl"),
        t.join("robots/nope/m.stl"),
        PathBuf::from("/nope/m.stl"),
    ] {
        assert!(e.contains(&place.display().to_string()), "{place:?} in {e}");
    }
}

#[test]
fn xacro_files_say_to_expand_them_first() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("arm.urdf.xacro");
    std::fs::write(&file, "<robot name=\"a\"><link name=\"l\"/></robot>").unwrap();
    let e = primos::robot::load_urdf_file(&file, &[], &primos::io::files::Inputs::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("xacro") && e.contains("expand it first"), "{e}");
    // a .urdf still holding macros (and in memory, as a browser picks it)
    let text = r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="a">
        <xacro:property name="l" value="0.3"/><link name="base"/></robot>"#;
    let e = Robot::from_urdf("arm.urdf", text, &NoMeshes).unwrap_err();
    assert!(matches!(e, RobotError::Xacro { .. }), "{e}");
    assert!(
        e.to_string().contains("xacro arm.urdf -o robot.urdf"),
        "{e}"
    );
    // an expanded file that only declares the namespace loads
    let expanded = r#"<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="a"><link name="base"/></robot>"#;
    assert!(Robot::from_urdf("arm.urdf", expanded, &NoMeshes).is_ok());
}

/// A COLLADA triangle (0,0,0), (1,0,0), (0,2,0) metres written in `per_metre` units per metre,
/// with what the file's `<asset>` says, with or without the `<scene>` that instances it.
fn dae_triangle(unit: Option<f64>, up: Option<&str>, per_metre: f64, scene: bool) -> Vec<u8> {
    let points: Vec<String> = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0, 0.0]
        .iter()
        .map(|v| (v * per_metre).to_string())
        .collect();
    let unit = unit.map_or(String::new(), |m| {
        format!("<unit name=\"u\" meter=\"{m}\"/>")
    });
    let up = up.map_or(String::new(), |u| format!("<up_axis>{u}</up_axis>"));
    let scene = if scene {
        r##"<library_visual_scenes><visual_scene id="Scene"><node id="n"><instance_geometry url="#tri"/></node></visual_scene></library_visual_scenes><scene><instance_visual_scene url="#Scene"/></scene>"##
    } else {
        ""
    };
    format!(
        r##"<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset>{unit}{up}</asset>
<library_geometries><geometry id="tri"><mesh>
<source id="p"><float_array id="pa" count="9">{}</float_array><technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
</mesh></geometry></library_geometries>{scene}
</COLLADA>"##,
        points.join(" ")
    )
    .into_bytes()
}

#[test]
fn a_mesh_the_loader_panics_on_is_a_warning() {
    let e =
        primos::robot::mesh::parse_mesh("p.dae", crate::common::PANICKING_DAE.as_bytes(), [1.0; 3])
            .unwrap_err();
    assert_eq!(e.0, "mesh 'p.dae' could not be read: the file is corrupt");
}

#[test]
fn an_obj_reads_its_materials_through_the_mesh_source() {
    use primos::robot::mesh::{MemoryMeshes, load_mesh};
    let obj = "mtllib part.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let mut mem = MemoryMeshes::default();
    mem.files.insert("part.obj".into(), obj.as_bytes().to_vec());
    let (plain, said) = load_mesh(&mem, "package://p/part.obj", [1.0; 3]).unwrap();
    assert_eq!(
        plain.colors, None,
        "no material file: no colour, and no word"
    );
    assert!(said.is_empty());
    mem.files
        .insert("part.mtl".into(), b"newmtl red\nKd 1 0 0\n".to_vec());
    let (red, said) = load_mesh(&mem, "package://p/part.obj", [1.0; 3]).unwrap();
    assert_eq!(red.colors, Some(vec![[1.0, 0.0, 0.0, 1.0]; 3]));
    assert!(said.is_empty());
}

#[test]
fn collada_units_and_up_axes_are_applied_once() {
    use primos::robot::mesh::parse_mesh;
    let parse = |bytes: &[u8], scale: f64| parse_mesh("t.dae", bytes, [scale; 3]).unwrap();
    let metres = parse(&dae_triangle(None, None, 1.0, true), 1.0);
    assert_eq!(
        metres.positions,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]
    );
    for scene in [true, false] {
        let mm = parse(&dae_triangle(Some(0.001), Some("Z_UP"), 1000.0, scene), 1.0);
        assert_eq!(mm.positions, metres.positions, "scene: {scene}");
        // inches, and the URDF's scale on top
        let inches = parse(&dae_triangle(Some(0.0254), None, 1.0 / 0.0254, scene), 2.0);
        for (a, b) in inches.positions.iter().zip(&metres.positions) {
            for k in 0..3 {
                assert!((a[k] - 2.0 * b[k]).abs() < 1e-5, "{a:?} {b:?}");
            }
        }
    }
    // Y up: the file's +Y (the 2 m edge) becomes +Z, its normal (+Z in the file) becomes −Y
    let y_up = parse(&dae_triangle(None, Some("Y_UP"), 1.0, true), 1.0);
    assert_eq!(
        y_up.positions,
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]]
    );
    assert!(
        (y_up.normals[0][1] + 1.0).abs() < 1e-6,
        "{:?}",
        y_up.normals[0]
    );
    assert!(
        (metres.normals[0][2] - 1.0).abs() < 1e-6,
        "{:?}",
        metres.normals[0]
    );
    let x_up = parse(&dae_triangle(Some(0.5), Some("X_UP"), 2.0, true), 1.0);
    assert_eq!(
        x_up.positions,
        vec![[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 2.0, 0.0]]
    );
}
