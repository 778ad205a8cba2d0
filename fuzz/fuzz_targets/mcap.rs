//! Any bytes given to the ROS 2 bag reader (MCAP, its chunks, its JointState messages) give a
//! demonstration or an error, never a panic.
#![no_main]

#[path = "bounded.rs"]
mod bounded;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    bounded::bounded(data.len(), || {
        let _ = primos::io::rosbag::read_mcap_bag("fuzz.mcap", data, None);
    });
});
