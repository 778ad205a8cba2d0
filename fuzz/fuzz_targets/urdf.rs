//! Any text given to the URDF reader gives a robot or an error, never a panic; a robot that
//! loads can be posed.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok((robot, _)) = primos::robot::Robot::from_urdf("fuzz.urdf", text, &primos::robot::NoMeshes) {
        let q = vec![0.5; robot.joints.len()];
        let poses = robot.forward(&q);
        assert_eq!(poses.len(), robot.links.len());
    }
});
