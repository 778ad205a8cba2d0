//! Any bytes given to the JSON readers (demonstrations, model, trajectories, end-effector paths,
//! sessions) give a value or an error, never a panic; a model that loads can generate a
//! trajectory.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = primos::io::parse_demos_json("fuzz.json", data);
    let _ = primos::io::parse_trajectories("fuzz.json", data);
    let _ = primos::io::parse_end_effector("fuzz.json", data);
    if let Ok(session) = primos::io::session::parse_session_data("fuzz.json", data) {
        assert!(session.dataset.is_some() != session.model.is_some());
        let _ = session.used_dataset();
    }
    if let Ok(model) = primos::io::parse_model("fuzz.json", data) {
        let synth = model.synthesizer(&[0.0, 0.5, 1.0]);
        let mean = model.alpha_distribution().mean.clone();
        if let Ok(w) = model.weights(&mean) {
            let _ = synth.trajectory(&w);
        }
    }
});
