//! Panels alone, outside the app: each reads the editor and returns what the user asked for as
//! actions, and changes nothing itself (it only gets `&Editor`).

use std::sync::Arc;

use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use primos::app::editor::{Editor, FitSettings};
use primos::app::panels::alpha::AlphaPanel;
use primos::app::panels::export::ExportPanel;
use primos::app::panels::vias::ViasPanel;
use primos::app::plots::PlotOptions;
use primos::app::{Action, ExportKind};
use primos::math::conditioning::ViaPoint;
use primos::robot::panda::builtin_panda;

fn editor() -> Editor {
    let (robot, _) = builtin_panda().unwrap();
    Editor::builtin(Arc::new(robot), FitSettings::default()).unwrap()
}

/// A panel on its own: the editor it reads and the actions of the last frame.
struct Bench<P> {
    panel: P,
    editor: Editor,
    plot: PlotOptions,
    actions: Vec<Action>,
}

fn alpha_harness() -> Harness<'static, Bench<AlphaPanel>> {
    let bench = Bench {
        panel: AlphaPanel::default(),
        editor: editor(),
        plot: PlotOptions::default(),
        actions: Vec::new(),
    };
    let mut h = Harness::builder().with_size([500.0, 600.0]).build_ui_state(
        |ui, b: &mut Bench<AlphaPanel>| {
            b.actions.clear();
            let Bench {
                panel,
                editor,
                plot,
                actions,
            } = b;
            panel.ui(ui, editor, None, plot, actions);
        },
        bench,
    );
    h.run();
    h
}

#[test]
fn reset_to_mean_asks_for_reset_sliders_and_changes_nothing() {
    let mut h = alpha_harness();
    h.state_mut().editor.set_slider(0, 1.0).unwrap();
    let before = h.state().editor.current().clone();
    h.get_by_label("Reset to mean").click();
    h.step();
    assert_eq!(h.state().actions, vec![Action::ResetSliders]);
    // the panel only asked: the editor is as it was
    assert_eq!(h.state().editor.current(), &before);
    assert_eq!(h.state().editor.sliders()[0], 1.0);
}

#[test]
fn the_alpha_panel_asks_for_what_was_clicked() {
    let mut h = alpha_harness();
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "α2")
        .set_value_accesskit(1.25);
    h.step();
    assert_eq!(
        h.state().actions,
        vec![Action::SetSlider {
            component: 1,
            value: 1.25
        }]
    );
    h.get_all_by_label("show").nth(2).unwrap().click();
    h.step();
    assert_eq!(h.state().actions, vec![Action::ShowPrincipal(Some(2))]);
    h.get_all_by_label("sweep").next().unwrap().click();
    h.step();
    assert_eq!(h.state().actions, vec![Action::ToggleSweep(0)]);
    h.get_by_label("Draw").click();
    h.step();
    assert_eq!(
        h.state().actions,
        vec![Action::DrawSamples {
            count: 10,
            seed: None
        }]
    );
    // the plot options are the panel's to change directly: they are view state, not the editor
    h.get_by_label("±2σ band").click();
    h.step();
    assert!(h.state().actions.is_empty());
    assert!(!h.state().plot.show_band);
}

#[test]
fn the_via_list_and_export_ask_for_their_actions() {
    let mut e = editor();
    e.add_via(ViaPoint::new(0.5, vec![(3, -1.5)], 1e-6).unwrap())
        .unwrap();
    let bench = Bench {
        panel: (ViasPanel, ExportPanel::default()),
        editor: e,
        plot: PlotOptions::default(),
        actions: Vec::new(),
    };
    let mut h = Harness::builder().with_size([500.0, 400.0]).build_ui_state(
        |ui, b: &mut Bench<(ViasPanel, ExportPanel)>| {
            b.actions.clear();
            b.panel.0.ui(ui, &b.editor, &mut b.actions);
            b.panel.1.ui(ui, &b.editor, &mut b.actions);
        },
        bench,
    );
    h.run();
    h.get_by_label_contains("panda_joint4 = -1.500 at z = 0.50");
    h.get_by_label("delete").click();
    h.step();
    assert_eq!(h.state().actions, vec![Action::RemoveVia(0)]);
    assert_eq!(h.state().editor.vias().len(), 1, "only asked");
    h.get_by_label("End-effector path").click();
    h.step();
    assert_eq!(
        h.state().actions,
        vec![Action::Export(ExportKind::EndEffector)]
    );
}
