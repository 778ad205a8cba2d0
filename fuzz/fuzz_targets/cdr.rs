//! Any bytes given to the JointState CDR decoder give a message or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(m) = primos::io::cdr::decode_joint_state(data) {
        // every entry came out of the bytes: no more names or positions than they could hold
        assert!(m.name.len() * 4 + m.position.len() * 8 <= data.len());
    }
});
