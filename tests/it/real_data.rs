//! Tests on the real demonstrations in `../shared/datasets` (skipped with a message when absent).

use crate::common;

use primos::io::files::load_dataset;
use primos::math::FitParams;
use primos::math::evaluation::{EvalRequest, evaluate};

#[test]
fn mocap_primos_beats_cpca_and_improves_with_components() {
    let Some(dir) = common::datasets() else {
        return;
    };
    let ds = load_dataset(
        &[dir.join("mocap_walk")],
        None,
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    assert_eq!(ds.len(), 18);
    assert_eq!(ds.dof_count(), 62);
    let params = FitParams::default();
    let ev = evaluate(
        &ds,
        &params,
        &EvalRequest {
            components: Some(vec![1, 2, 3, 5, 8, 10, 15]),
            loo: false,
            cpca: Some(((1..=30).collect(), vec![1, 2, 3, 5, 6, 10, 15, 30])),
            cpca_width: None,
            normalisation: Default::default(),
            bound: false,
            bound_grid: None,
        },
    )
    .unwrap();
    let primos3 = ev.primos[2].nrmse;
    let best_cpca_30 = ev
        .cpca
        .iter()
        .filter(|r| r.params <= 30)
        .map(|r| r.nrmse)
        .fold(f64::INFINITY, f64::min);
    assert!(
        primos3 < best_cpca_30,
        "PriMos(3) {primos3} vs best CPCA with ≤ 30 parameters {best_cpca_30}"
    );
    for w in ev.primos.windows(2) {
        assert!(
            w[1].nrmse < w[0].nrmse,
            "NRMSE must fall as n_c grows: {:?}",
            ev.primos
        );
    }
    assert!(ev.promp.nrmse <= ev.primos.last().unwrap().nrmse);
}

#[test]
fn panda_loads_and_skips_contexts() {
    let Some(dir) = common::datasets() else {
        return;
    };
    let ds = load_dataset(
        &[dir.join("panda_reach_target")],
        None,
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    assert_eq!(ds.len(), 200);
    assert_eq!(
        ds.dofs(),
        &["d0", "d1", "d2", "d3", "d4", "d5", "d6", "gripper"]
    );
    let cols: Vec<String> = (0..7).map(|i| format!("d{i}")).collect();
    let ds = load_dataset(
        &[dir.join("panda_reach_target")],
        Some(&cols),
        &primos::io::files::Inputs::new(),
    )
    .unwrap();
    assert_eq!(ds.dof_count(), 7);
}
