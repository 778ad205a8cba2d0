//! Any text given as an AMC motion on a small skeleton gives a demonstration or an error,
//! never a panic.
#![no_main]

#[path = "bounded.rs"]
mod bounded;

use libfuzzer_sys::fuzz_target;
use primos::io::amc::{SkeletonText, parse_amc};

const ASF: &str = ":units\n  length 0.45\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 2\n    axis 0 0 20 XYZ\n    dof rx rz\n    limits (-10 20)\n           (-inf inf)\n  end\n:hierarchy\n  begin\n    root a\n  end\n";

fuzz_target!(|data: &[u8]| {
    let skeleton = SkeletonText {
        file: "s.asf".into(),
        text: ASF.into(),
    };
    bounded::bounded(data.len(), || {
        if let Ok(text) = std::str::from_utf8(data)
            && let Ok(f) = parse_amc("fuzz.amc", text, &skeleton, 120.0)
        {
            assert_eq!(f.dofs().len(), 8);
        }
    });
});
