//! Any text given as BVH gives a skeleton and a motion or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(bvh) = primos::io::bvh::parse_bvh("fuzz.bvh", text)
    {
        let _ = bvh.demonstration("fuzz.bvh");
        let _ = primos::robot::Robot::from_bvh_hierarchy("fuzz.bvh", &bvh);
    }
});
