//! Any bytes given to the CSV reader give a demonstration or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(d) = primos::io::csv::parse_csv("fuzz.csv", "fuzz", data) {
        assert!(d.demo.frames() >= 2);
        assert_eq!(d.demo.q().ncols(), d.dofs.len());
        assert!(d.demo.q().iter().all(|v| v.is_finite()));
    }
});
