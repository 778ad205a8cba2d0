//! `primos sample --urdf` (issue 12): task-space via-points through the robot's kinematics, the
//! limit report of every trajectory, and `--within-limits` — run as a user would, checked against
//! forward kinematics and finite differences computed here; and `primos render --trajectory`,
//! the recordings of a movement.

use crate::common;

use crate::common::{primos, stderr};
use nalgebra::{DMatrix, Vector3};
use primos::io::{Trajectories, model_to_json, parse_trajectories};
use primos::math::rng::Rng;
use primos::math::synthetic::{POURING_DEMOS, pouring_dataset};
use primos::math::{FitParams, ProPrimos};
use primos::robot::Robot;
use primos::robot::mapping::map_dofs;
use primos::robot::panda::builtin_panda;

const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/panda_primitive.urdf");

struct Case {
    dir: tempfile::TempDir,
    model: ProPrimos,
    robot: Robot,
}

impl Case {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let ds = pouring_dataset(POURING_DEMOS).unwrap();
        let model = ProPrimos::fit(&ds, &FitParams::new(20, None, 1e-6).unwrap(), 5).unwrap();
        std::fs::write(dir.path().join("m.json"), model_to_json(&model).unwrap()).unwrap();
        Self {
            dir,
            model,
            robot: builtin_panda().unwrap().0,
        }
    }

    fn path(&self, name: &str) -> String {
        self.dir.path().join(name).to_str().unwrap().to_string()
    }

    /// `primos sample m.json --urdf URDF ARGS… -o t.json`: the output and the file read back.
    fn sample(&self, args: &[&str]) -> (std::process::Output, Option<Trajectories>) {
        let (m, t) = (self.path("m.json"), self.path("t.json"));
        let _ = std::fs::remove_file(&t);
        let mut all = vec!["sample", &m, "--urdf", URDF, "-o", &t];
        all.extend_from_slice(args);
        let out = primos(&all);
        let file = std::fs::read(&t)
            .ok()
            .map(|b| parse_trajectories("t.json", &b).unwrap());
        (out, file)
    }

    /// The end effector's world position for one row of joint values (DoFs in the model's order).
    fn end_effector(&self, row: &[f64]) -> Vector3<f64> {
        let mapping = map_dofs(self.model.dofs(), &self.robot);
        let mut q = vec![0.0; self.robot.joints.len()];
        for (d, j) in mapping.iter().enumerate() {
            q[j.unwrap()] = row[d];
        }
        self.robot.forward(&q)[self.robot.end_effector()]
            .translation
            .vector
    }

    /// The end effector of a random movement of the model at `phase`: a target it can meet.
    fn reachable(&self, phase: f64, seed: u64) -> Vector3<f64> {
        let alpha = self
            .model
            .alpha_distribution()
            .sample(&mut Rng::new(seed), 1)
            .remove(0);
        let synth = self.model.synthesizer(&[phase]);
        let q = synth
            .trajectory(&self.model.weights(&alpha).unwrap())
            .unwrap();
        self.end_effector(q.row(0).iter().copied().collect::<Vec<_>>().as_slice())
    }
}

fn row(q: &DMatrix<f64>, k: usize) -> Vec<f64> {
    q.row(k).iter().copied().collect()
}

fn spec(phase: f64, p: Vector3<f64>) -> String {
    format!("phase={phase},x={},y={},z={}", p.x, p.y, p.z)
}

#[test]
fn a_task_space_via_point_moves_the_end_effector_there() {
    let c = Case::new();
    let target = c.reachable(0.6, 4);
    // 11 steps: phase 0.6 is step 6
    let (out, file) = c.sample(&["--steps", "11", "--via-ee", &spec(0.6, target)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let file = file.unwrap();
    let mean = &file.trajectories[0];
    assert_eq!(mean.name, "mean");
    let got = c.end_effector(&row(&mean.q, 6));
    let before = c.end_effector(&row(
        &c.model
            .synthesizer(&[0.6])
            .trajectory(c.model.mean_weights())
            .unwrap(),
        0,
    ));
    assert!(
        (before - target).norm() > 0.01,
        "the target is away from the mean"
    );
    assert!((got - target).norm() < 1e-3, "{} m", (got - target).norm());
    // the file names the via, its achieved position and distance, as FK here says
    let via = &file.via_ee[0];
    assert_eq!((via.phase, via.link.as_str()), (0.6, "panda_hand_tcp"));
    assert!(via.reached);
    assert!((Vector3::from(via.position) - got).norm() < 1e-9);
    assert!((via.distance - (got - target).norm()).abs() < 1e-9);
    let robot = file.robot.unwrap();
    assert_eq!(robot.joints[0].as_deref(), Some("panda_joint1"));

    // with a joint via-point and a second target, both hold
    let second = c.reachable(0.2, 4);
    let (out, file) = c.sample(&[
        "--steps",
        "11",
        "--via-ee",
        &spec(0.6, target),
        "--via-ee",
        &format!("{},var=1e-6", spec(0.2, second)),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let q = &file.unwrap().trajectories[0].q;
    assert!((c.end_effector(&row(q, 6)) - target).norm() < 2e-3);
    assert!((c.end_effector(&row(q, 2)) - second).norm() < 2e-3);
}

#[test]
fn an_unreachable_target_is_reported_not_hidden() {
    let c = Case::new();
    let far = Vector3::new(3.0, 0.0, 0.5);
    let (out, file) = c.sample(&["--via-ee", &spec(0.5, far)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("is not reached"), "{}", stderr(&out));
    let via = &file.unwrap().via_ee[0];
    assert!(!via.reached);
    assert!(via.distance.is_finite() && via.distance > 1.0);
    assert!(via.position.iter().all(|x| x.is_finite()));
}

#[test]
fn bad_task_space_specs_exit_2_and_say_what_is_wrong() {
    let c = Case::new();
    let cases: [(&[&str], &str); 5] = [
        (
            &["--via-ee", "phase=0.5,x=0.4,y=0"],
            "coordinate z is missing",
        ),
        (
            &["--via-ee", "phase=0.5,x=0.4,y=0,z=0.5,link=tool"],
            "no link 'tool'",
        ),
        (&["--via-ee", "x=0.4,y=0,z=0.5"], "phase is missing"),
        (
            &[
                "--via-ee",
                "phase=0.5,x=0.4,y=0,z=0.5",
                "--map",
                "panda_joint1=none,panda_joint2=none,panda_joint3=none,panda_joint4=none,\
                 panda_joint5=none,panda_joint6=none,panda_joint7=none",
            ],
            "no DoF drives a joint",
        ),
        (&["--map", "elbow=panda_joint1"], "'elbow' is not a DoF"),
    ];
    for (args, message) in cases {
        let (out, file) = c.sample(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(stderr(&out).contains(message), "{args:?}: {}", stderr(&out));
        assert!(file.is_none(), "nothing written on an error");
    }
    // --via-ee needs a robot
    let (m, t) = (c.path("m.json"), c.path("t.json"));
    let out = primos(&["sample", &m, "--via-ee", "phase=0.5,x=0,y=0,z=1", "-o", &t]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--urdf"), "{}", stderr(&out));
}

/// The largest |Δq/Δt| of DoF d over its joint's velocity limit, and the largest position
/// excess, computed from the file's numbers.
fn worst(file: &Trajectories, q: &DMatrix<f64>, robot: &Robot) -> (f64, f64) {
    let (mut ratio, mut excess) = (0.0f64, 0.0f64);
    for (d, joint) in file.robot.as_ref().unwrap().joints.iter().enumerate() {
        let j = &robot.joints[robot.joint(joint.as_deref().unwrap()).unwrap()];
        for k in 0..q.nrows() {
            let (lo, hi) = j.limits.unwrap();
            excess = excess.max(lo - q[(k, d)]).max(q[(k, d)] - hi);
            if k + 1 < q.nrows() {
                let v = (q[(k + 1, d)] - q[(k, d)]) / (file.t[k + 1] - file.t[k]);
                ratio = ratio.max(v.abs() / j.velocity.unwrap());
            }
        }
    }
    (ratio, excess)
}

#[test]
fn every_trajectory_carries_its_limits_and_within_limits_keeps_feasible_ones() {
    let c = Case::new();
    // in 6 s, about half of the pourings tilt the wrist faster than the Panda's limit
    let (out, file) = c.sample(&["--count", "30", "--seed", "2", "--duration", "6"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("leave a joint limit"),
        "{}",
        stderr(&out)
    );
    let file = file.unwrap();
    let mut outside = 0;
    for tr in &file.trajectories {
        let report = tr.limits.as_ref().unwrap();
        let (ratio, excess) = worst(&file, &tr.q, &c.robot);
        assert_eq!(report.velocity.is_empty(), ratio <= 1.0, "{}", tr.name);
        assert_eq!(report.position.is_empty(), excess <= 0.0, "{}", tr.name);
        if let Some(e) = report.fastest() {
            assert!((e.ratio() - ratio).abs() < 1e-9);
        }
        outside += usize::from(!report.within());
    }
    assert!(outside > 0 && outside < 30, "{outside} of 30 leave a limit");

    let (out, feasible) = c.sample(&[
        "--count",
        "5",
        "--seed",
        "2",
        "--duration",
        "6",
        "--within-limits",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let feasible = feasible.unwrap();
    assert_eq!(feasible.trajectories.len(), 5);
    for tr in &feasible.trajectories {
        assert!(tr.limits.as_ref().unwrap().within());
        let (ratio, excess) = worst(&feasible, &tr.q, &c.robot);
        assert!(ratio <= 1.0 && excess <= 0.0);
    }
    // the same draws as without the filter, the infeasible ones left out
    let kept: Vec<_> = file
        .trajectories
        .iter()
        .filter(|t| t.limits.as_ref().unwrap().within())
        .map(|t| t.alpha.clone())
        .take(5)
        .collect();
    let got: Vec<_> = feasible
        .trajectories
        .iter()
        .map(|t| t.alpha.clone())
        .collect();
    assert_eq!(got, kept);
    let sampling = feasible.sampling.unwrap();
    assert_eq!((sampling.requested, sampling.accepted), (5, 5));
    assert!(sampling.attempts > 5);
    assert!(stderr(&out).contains("acceptance rate"));

    // far too fast for any sample: exit 2 with the closest attempt's excess
    let (out, file) = c.sample(&[
        "--count",
        "3",
        "--duration",
        "0.05",
        "--within-limits",
        "--max-attempts",
        "50",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("none of 50 samples"), "{err}");
    assert!(err.contains("velocity limit"), "{err}");
    assert!(file.is_none());
}

/// The frames of a GIF, RGBA.
fn gif_frames(bytes: &[u8]) -> (u16, u16, Vec<Vec<u8>>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = options.read_info(bytes).unwrap();
    let (w, h) = (dec.width(), dec.height());
    let mut frames = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        frames.push(f.buffer.to_vec());
    }
    (w, h, frames)
}

#[test]
fn a_recording_plays_the_trajectory_as_a_gif_or_pngs() {
    if common::offscreen().is_none() {
        return;
    }
    let c = Case::new();
    let (out, _) = c.sample(&["--steps", "21", "--duration", "2"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (t, gif, dir) = (c.path("t.json"), c.path("m.gif"), c.path("frames"));
    let render = |extra: &[&str]| primos(&[&["render", URDF, "--trajectory", &t], extra].concat());
    let out = render(&["--gif", &gif, "--fps", "5", "--size", "96x72", "--path"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // 2 s at 5 fps: 11 frames, the first and the middle one differ (the arm moved)
    let (w, h, frames) = gif_frames(&std::fs::read(&gif).unwrap());
    assert_eq!((w, h, frames.len()), (96, 72, 11));
    assert_ne!(frames[0], frames[5]);
    let out = render(&["--name", "robot-less", "--frames", &dir]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("no trajectory named 'robot-less' (it has: mean)"));
    let out = render(&[
        "--name", "mean", "--frames", &dir, "--fps", "5", "--size", "64x48",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut pngs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    pngs.sort();
    assert_eq!(pngs.len(), 11);
    assert!(pngs[10].ends_with("frame_0010.png"));
    let decode = |p: &std::path::Path| {
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(p).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        ((info.width, info.height), buf)
    };
    let (size, first) = decode(&pngs[0]);
    let (_, middle) = decode(&pngs[5]);
    assert_eq!(size, (64, 48));
    assert_ne!(first, middle);
    // a recording needs somewhere to go, and a sane rate
    assert_eq!(render(&[]).status.code(), Some(2));
    let out = render(&["--gif", &gif, "--fps", "500"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("1 to 100 frames per second"));
}

#[test]
fn lerobot_ranges_drive_an_so101_by_name_and_reach_a_task_target_through_the_units() {
    let dir = tempfile::tempdir().unwrap();
    let (set, urdf) = crate::common::so101_set(dir.path(), 8, 60);
    let model = dir.path().join("model.json");
    let out = primos(&[
        "fit",
        set.to_str().unwrap(),
        "--components",
        "3",
        "-o",
        model.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    // the set's robot_type (so101_follower) fixes its units: said, and kept in the model
    assert!(
        stderr(&out).contains("units from robot_type so101_follower: range"),
        "{}",
        stderr(&out)
    );
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&model).unwrap()).unwrap();
    assert_eq!(
        doc["units"],
        serde_json::json!({"from": "robot_type so101_follower", "dofs": ["range", "range", "range"]})
    );
    let path = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let sample = |extra: &[&str], out_name: &str| {
        let mut args = vec![
            "sample",
            model.to_str().unwrap(),
            "--urdf",
            urdf.to_str().unwrap(),
            "--steps",
            "101",
        ];
        args.extend(extra);
        let o = path(out_name);
        args.extend(["-o", o.as_str()]);
        let out = primos(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        (
            serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&o).unwrap())
                .unwrap(),
            stderr(&out),
        )
    };
    // the names match once `.pos` is dropped; --units rad takes the values as radians, which
    // they cannot be
    let (plain, said) = sample(&["--units", "rad"], "plain.json");
    assert_eq!(
        plain["robot"]["joints"],
        serde_json::json!(["shoulder_pan", "elbow_flex", "gripper"])
    );
    assert!(
        said.contains("cannot be radians on 'shoulder_pan'"),
        "{said}"
    );
    // without --units: the model's units, said; −100…100 within the joints' limits
    let (ranged, said) = sample(&[], "ranged.json");
    assert!(!said.contains("cannot be radians"), "{said}");
    assert!(
        said.contains("units from robot_type so101_follower: range")
            && said.contains("(the model's data)"),
        "{said}"
    );
    let (given, _) = sample(&["--units", "range"], "given.json");
    assert_eq!(given["trajectories"], ranged["trajectories"]);
    let mean = &ranged["trajectories"][0];
    assert_eq!(
        mean["q"], plain["trajectories"][0]["q"],
        "the trajectories stay in the data's units"
    );
    assert!(
        mean["limits"]["position"]
            .as_array()
            .unwrap()
            .iter()
            .all(|e| e["dof"] != "shoulder_pan.pos")
    );
    // the joint values an independent computation gives: lower + (v + 100)/200·(upper − lower)
    let (robot, _) = primos::robot::Robot::from_urdf(
        "so101.urdf",
        common::SO101_LIKE,
        &primos::robot::mesh::NoMeshes,
    )
    .unwrap();
    let limits = [(-1.9, 1.9), (-1.7, 1.6), (0.0, 1.7)];
    let tip_at = |row: &serde_json::Value| {
        let mut q = vec![0.0; robot.joints.len()];
        for (d, (lo, hi)) in limits.iter().enumerate() {
            let v = row[d].as_f64().unwrap();
            let scaled = if d == 2 {
                lo + v / 100.0 * (hi - lo)
            } else {
                lo + (v + 100.0) / 200.0 * (hi - lo)
            };
            q[robot
                .joint(["shoulder_pan", "elbow_flex", "gripper"][d])
                .unwrap()] = scaled;
        }
        robot.forward(&q)[robot.link("tip").unwrap()]
            .translation
            .vector
    };
    // a target the model can reach: where another of its movements (α = (1, 0, 0)) puts the tip
    let (other, _) = sample(&["--units", "range", "--alpha", "1,0,0"], "other.json");
    let target = tip_at(&other["trajectories"][0]["q"][50]);
    assert!(
        (target - tip_at(&mean["q"][50])).norm() > 0.003,
        "the target is away from the mean"
    );
    let spec = format!(
        "phase=0.5,x={},y={},z={},link=tip,var=1e-8",
        target.x, target.y, target.z
    );
    let (via, said) = sample(&["--units", "range", "--via-ee", &spec], "via.json");
    let reached = tip_at(&via["trajectories"][0]["q"][50]);
    assert!(
        (reached - target).norm() < 1e-3,
        "{said}: {} m from the target",
        (reached - target).norm()
    );
    // a unit word it does not know: exit 2, in words
    let out = primos(&[
        "sample",
        model.to_str().unwrap(),
        "--urdf",
        urdf.to_str().unwrap(),
        "--units",
        "gripper.pos=percent",
        "-o",
        &path("x.json"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("'percent' is not a unit"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_recording_in_degrees_with_units_deg_plays_as_the_same_in_radians() {
    if common::offscreen().is_none() {
        return;
    }
    let c = Case::new();
    let (out, _) = c.sample(&["--steps", "11", "--duration", "1"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (t, t_deg) = (c.path("t.json"), c.path("t_deg.json"));
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&t).unwrap()).unwrap();
    for tr in doc["trajectories"].as_array_mut().unwrap() {
        for row in tr["q"].as_array_mut().unwrap() {
            for v in row.as_array_mut().unwrap() {
                *v = serde_json::json!(v.as_f64().unwrap().to_degrees());
            }
        }
    }
    std::fs::write(&t_deg, doc.to_string()).unwrap();
    let record = |traj: &str, extra: &[&str], gif: &str| {
        let out = primos(
            &[
                &[
                    "render",
                    URDF,
                    "--trajectory",
                    traj,
                    "--gif",
                    gif,
                    "--fps",
                    "5",
                    "--size",
                    "64x48",
                ],
                extra,
            ]
            .concat(),
        );
        assert!(out.status.success(), "{}", stderr(&out));
        gif_frames(&std::fs::read(gif).unwrap()).2
    };
    let radians = record(&t, &[], &c.path("rad.gif"));
    let degrees = record(&t_deg, &["--units", "deg"], &c.path("deg.gif"));
    let raw = record(&t_deg, &[], &c.path("raw.gif"));
    assert_eq!(radians, degrees);
    assert_ne!(
        radians, raw,
        "without --units the degrees drive the joints as radians"
    );
}
