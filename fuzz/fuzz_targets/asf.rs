//! Any text given as an ASF skeleton gives a robot or an error, never a panic; a robot's pose at
//! rest is finite.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(robot) = primos::robot::Robot::from_asf("fuzz.asf", text)
    {
        let q = vec![0.0; robot.joints.len()];
        for pose in robot.forward(&q) {
            assert!(pose.translation.vector.iter().all(|v| v.is_finite()));
        }
    }
});
