//! The editor's colours: the crate's [`primos_theme`] as egui colours, so that the plots, the 3D
//! paths, the command line's figures and the tests share one set of constants.

use eframe::egui::Color32;

use primos_theme::{self as theme, Rgba};

/// A theme colour for egui.
pub const fn color(c: Rgba) -> Color32 {
    Color32::from_rgba_unmultiplied_const(c.r, c.g, c.b, c.a)
}

pub const CURRENT: Color32 = color(theme::CURRENT);
pub const BAND: Color32 = color(theme::BAND);
pub const PROMP_BAND: Color32 = color(theme::PROMP_BAND);
pub const MEAN: Color32 = color(theme::MEAN);
pub const DEMONSTRATION: Color32 = color(theme::DEMONSTRATION);
pub const SAMPLE: Color32 = color(theme::SAMPLE);
pub const SPREAD_OUTER: Color32 = color(theme::SPREAD_OUTER);
pub const SPREAD_INNER: Color32 = color(theme::SPREAD_INNER);
pub const SPREAD_MEDIAN: Color32 = color(theme::SPREAD_MEDIAN);
pub const VIA: Color32 = color(theme::VIA);
pub const LIMIT: Color32 = color(theme::LIMIT);
pub const LIMIT_SHADE: Color32 = color(theme::LIMIT_SHADE);
pub const HANDLE: Color32 = color(theme::HANDLE);
pub const SELECTED: Color32 = color(theme::SELECTED);
pub const OUTLIER: Color32 = color(theme::OUTLIER);
pub const UNSCORED: Color32 = color(theme::UNSCORED);
pub const CONTEXT_TARGET: Color32 = color(theme::CONTEXT_TARGET);

/// The α map's colour of a held-out error at `t` ∈ [0, 1] of the shown range (low to high).
pub fn error_scale(t: f64) -> Color32 {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    // two segments, low → mid → high, so the middle is not a grey mix of the ends
    let (lo, hi, f) = if t < 0.5 {
        (theme::ERROR_LOW, theme::ERROR_MID, 2.0 * t)
    } else {
        (theme::ERROR_MID, theme::ERROR_HIGH, 2.0 * t - 1.0)
    };
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * f).round() as u8;
    Color32::from_rgb(mix(lo.r, hi.r), mix(lo.g, hi.g), mix(lo.b, hi.b))
}
pub const PRINCIPAL: Color32 = color(theme::PRINCIPAL);
pub const PLAYBACK: Color32 = color(theme::PLAYBACK);
pub const LEAVE_ONE_OUT: Color32 = color(theme::LEAVE_ONE_OUT);
pub const CPCA: Color32 = color(theme::CPCA);
pub const ERROR: Color32 = color(theme::ERROR);
pub const VIEW_BACKGROUND: Color32 = color(theme::VIEW_BACKGROUND);
pub const DROP_VEIL: Color32 = color(theme::DROP_VEIL);
pub const DROP_TEXT: Color32 = color(theme::DROP_TEXT);

/// The 3D view's end-effector paths (renderer colours, 0…1).
pub fn current_path() -> [f32; 4] {
    theme::CURRENT.to_f32()
}

/// The samples' end-effector paths in the 3D view.
pub fn sample_path() -> [f32; 4] {
    theme::SAMPLE_PATH.to_f32()
}

/// The hand's path over a prediction's observed frames in the 3D view.
pub fn observed_path() -> [f32; 4] {
    theme::SELECTED.to_f32()
}

/// Task-space targets (markers and tolerance) in the 3D view.
pub fn task_target() -> [f32; 4] {
    theme::TASK_TARGET.to_f32()
}
