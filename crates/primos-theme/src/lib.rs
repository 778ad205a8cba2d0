//! Every colour and line width primos draws with, named by what it shows: the editor's plots and
//! 3D paths (`app::theme` turns them into egui colours), the command line's SVG/PNG plots and the
//! tests use these constants, so a curve has the same colour wherever it appears.

#![forbid(unsafe_code)]

/// A colour in sRGB with straight (unmultiplied) alpha.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgba {
    pub r: u8,
    pub g: u8,
    pub b: u8,
    pub a: u8,
}

impl Rgba {
    /// An opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Self { r, g, b, a: 255 }
    }

    /// The same colour with another alpha.
    pub const fn with_alpha(self, a: u8) -> Self {
        Self { a, ..self }
    }

    /// Components in 0…1 (what the wgpu renderer takes for its polylines).
    pub fn to_f32(self) -> [f32; 4] {
        [self.r, self.g, self.b, self.a].map(|c| c as f32 / 255.0)
    }
}

// The palette (matplotlib's "tab10", which colour-blind readers tell apart best of the usual sets).
pub const BLUE: Rgba = Rgba::rgb(31, 119, 180);
pub const ORANGE: Rgba = Rgba::rgb(255, 127, 14);
pub const GREEN: Rgba = Rgba::rgb(44, 160, 44);
pub const RED: Rgba = Rgba::rgb(214, 39, 40);
pub const PURPLE: Rgba = Rgba::rgb(148, 103, 189);
pub const GREY: Rgba = Rgba::rgb(120, 120, 120);
pub const LIGHT_GREY: Rgba = Rgba::rgb(160, 160, 160);
pub const DARK_GREY: Rgba = Rgba::rgb(96, 96, 96);

/// The current trajectory (the sliders' α), PriMos curves, explained-variance bars.
pub const CURRENT: Rgba = BLUE;
/// The Pro-PriMos ±2σ band (filled).
pub const BAND: Rgba = BLUE.with_alpha(45);
/// The full ProMP's ±2σ (dashed lines).
pub const PROMP_BAND: Rgba = LIGHT_GREY;
/// The mean trajectory and the full ProMP's point in the analysis.
pub const MEAN: Rgba = DARK_GREY;
/// The demonstrations, drawn faint behind everything.
pub const DEMONSTRATION: Rgba = Rgba::rgb(150, 150, 150).with_alpha(70);
/// Many demonstrations drawn as their spread: the 5–95 % and 25–75 % envelopes and the median.
pub const SPREAD_OUTER: Rgba = DEMONSTRATION.with_alpha(40);
pub const SPREAD_INNER: Rgba = DEMONSTRATION;
pub const SPREAD_MEDIAN: Rgba = Rgba::rgb(130, 130, 130).with_alpha(170);
/// Samples of the distribution in the plots.
pub const SAMPLE: Rgba = ORANGE.with_alpha(120);
/// End-effector paths of the samples in the 3D view (more opaque: thin lines over the arm).
pub const SAMPLE_PATH: Rgba = ORANGE.with_alpha(153);
/// Via-points.
pub const VIA: Rgba = RED;
/// A skeleton's bones by side (SPEC §12 figures): left, right, the spine and head; its joints.
pub const BONE_LEFT: Rgba = Rgba::rgb(66, 133, 214);
pub const BONE_RIGHT: Rgba = Rgba::rgb(230, 110, 60);
pub const BONE_SPINE: Rgba = Rgba::rgb(150, 150, 158);
pub const BONE_JOINT: Rgba = Rgba::rgb(70, 70, 78);
/// What leaves a robot limit: the words, the markers, the shading outside a joint's range.
pub const LIMIT: Rgba = Rgba::rgb(200, 30, 30);
pub const LIMIT_SHADE: Rgba = Rgba::rgb(200, 30, 30).with_alpha(28);
/// An end-effector via-point's target in the 3D view, and the handle that places one.
pub const TASK_TARGET: Rgba = PURPLE;
pub const HANDLE: Rgba = Rgba::rgb(255, 200, 0);
/// The demonstration selected in the inspector: its curve and its reconstruction.
pub const SELECTED: Rgba = GREEN;
/// Demonstrations flagged as outliers (their marker in the α map, their flag in the table).
pub const OUTLIER: Rgba = RED;
/// The α map's colour scale of held-out errors, lowest to highest, and points not (yet) scored.
pub const ERROR_LOW: Rgba = BLUE;
pub const ERROR_MID: Rgba = Rgba::rgb(188, 189, 34);
pub const ERROR_HIGH: Rgba = ORANGE;
pub const UNSCORED: Rgba = LIGHT_GREY;
/// ω̄ ± Ω_i of a shown principal movement.
pub const PRINCIPAL: Rgba = PURPLE;
/// The playback phase line.
pub const PLAYBACK: Rgba = GREEN;
/// Leave-one-out curves.
pub const LEAVE_ONE_OUT: Rgba = GREEN;
/// The context leave-one-out: a new demonstration predicted from its context (SPEC §13), and
/// the same folds' mean movement.
pub const CONTEXT: Rgba = RED;
pub const CONTEXT_MEAN: Rgba = DARK_GREY;
/// The context's target in the 3D view (a reach's target, dragged).
pub const CONTEXT_TARGET: Rgba = RED;
/// CPCA curves (the paper's baseline).
pub const CPCA: Rgba = ORANGE;
/// The least error any model of n_c shared principal movements reaches (`--bound`).
pub const BOUND: Rgba = PURPLE;
/// Secondary marks on plots (grids, reference points).
pub const SECONDARY: Rgba = GREY;
/// Messages that report a failure.
pub const ERROR: Rgba = Rgba::rgb(200, 60, 40);
/// The veil over the window while files are dragged over it, and its text.
pub const DROP_VEIL: Rgba = Rgba::rgb(0, 0, 0).with_alpha(160);
pub const DROP_TEXT: Rgba = Rgba::rgb(255, 255, 255);
/// Behind the 3D view.
pub const VIEW_BACKGROUND: Rgba = Rgba::rgb(245, 245, 247);

/// Line widths in points.
pub const CURRENT_WIDTH: f32 = 2.5;
pub const CURVE_WIDTH: f32 = 2.0;
pub const FAINT_WIDTH: f32 = 1.0;
