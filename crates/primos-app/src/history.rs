//! Undo and redo: the editor's [`EditState`] before each change, with a drag — a slider, a
//! via-point, the end-effector handle — recorded as one step, not one per frame. New data or a
//! new robot starts a new history.

use crate::PrimosApp;
use crate::action::Action;
use crate::editor::EditState;
use crate::error::{Feedback, Outcome};

/// The most steps kept (the oldest go first); a step is a few hundred bytes.
pub const MAX_STEPS: usize = 500;

/// What a run of actions edits, for telling one drag from the next: consecutive actions with
/// the same gesture while the pointer stays down are one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Gesture {
    Slider(usize),
    Via(usize),
    Handle(u64),
    TaskTarget(usize),
    Duration,
    RootScale,
    /// A context slider (its kept column).
    Context(usize),
    /// The context's target dragged in the 3D view.
    ContextTarget,
    /// A change that is a step of its own (a click, a refit).
    Single,
}

impl Gesture {
    /// The gesture of an action that edits the state; `None` for the others (playback, views,
    /// files, exports).
    pub fn of(action: &Action) -> Option<Self> {
        Some(match action {
            Action::SetSlider { component, .. } => Self::Slider(*component),
            Action::MoveVia { index, .. } => Self::Via(*index),
            Action::PlaceTaskVia { phase, .. } => Self::Handle(phase.to_bits()),
            Action::SetTaskTarget { index, .. } => Self::TaskTarget(*index),
            Action::SetDuration(_) => Self::Duration,
            Action::SetRootScale(_) => Self::RootScale,
            Action::SetContext { column, .. } => Self::Context(*column),
            Action::MoveContextTarget(_) => Self::ContextTarget,
            Action::ApplySettings(_)
            | Action::SetUsed { .. }
            | Action::ResetSliders
            | Action::SampleSliders
            | Action::DrawSamples { .. }
            | Action::ClearSamples
            | Action::AddVia { .. }
            | Action::RemoveVia(_)
            | Action::RemoveTaskVia(_)
            | Action::SetTaskLink { .. }
            | Action::SetWithinLimits(_)
            | Action::SetMapping { .. }
            | Action::SetUnit { .. }
            | Action::AutoMapping
            | Action::SlidersToDemo(_)
            | Action::ResetContext
            | Action::SetContextActive(_)
            | Action::SetContextRidge(_)
            | Action::SetContextPosition(_) => Self::Single,
            // not undone: a second primitive and a prediction are views of the movement, not edits
            Action::CoactivateWith(_)
            | Action::SetActivation(_)
            | Action::StopCoactivation
            | Action::Predict { .. }
            | Action::StopPrediction => {
                return None;
            }
            // not edits: files, views, playback, exports, jobs and the history itself
            Action::OpenFiles(_)
            | Action::OpenFetched(_)
            | Action::OpenExample
            | Action::CopyLink
            | Action::PickFiles(_)
            | Action::LoadBuiltinSet
            | Action::LoadBuiltinRobot
            | Action::SetVisible { .. }
            | Action::ToggleSweep(_)
            | Action::ShowPrincipal(_)
            | Action::TogglePlay
            | Action::SetPhase(_)
            | Action::FrameCamera
            | Action::Export(_)
            | Action::SaveSession
            | Action::RecordGif
            | Action::CancelRecording
            | Action::StartAnalysis
            | Action::StopAnalysis
            | Action::SelectDemo(_)
            | Action::ReplayDemo(_)
            | Action::ShowTab(_)
            | Action::Undo
            | Action::Redo
            | Action::DismissMessage => return None,
            #[cfg(not(target_arch = "wasm32"))]
            Action::OpenPaths(_) | Action::OpenRobotFile { .. } | Action::PickFolder => {
                return None;
            }
        })
    }
}

/// The states to go back and forth to.
#[derive(Debug, Default)]
pub struct History {
    undo: Vec<EditState>,
    redo: Vec<EditState>,
    /// The gesture of the last recorded step while its drag goes on.
    open: Option<Gesture>,
}

impl History {
    /// Records `before`, the state an edit with `gesture` changed; `dragging`: the pointer is
    /// held, so the same gesture next frame continues this step.
    pub fn record(&mut self, before: EditState, gesture: Gesture, dragging: bool) {
        let continues = dragging && gesture != Gesture::Single && self.open == Some(gesture);
        if !continues {
            self.undo.push(before);
            if self.undo.len() > MAX_STEPS {
                self.undo.remove(0);
            }
        }
        self.redo.clear();
        self.open = (dragging && gesture != Gesture::Single).then_some(gesture);
    }

    /// The pointer was released: the next edit is a new step.
    pub fn end_gesture(&mut self) {
        self.open = None;
    }

    /// The state to go back to, given the one now (kept for redo); `None` when there is none.
    pub fn undo(&mut self, now: EditState) -> Option<EditState> {
        let before = self.undo.pop()?;
        self.redo.push(now);
        self.open = None;
        Some(before)
    }

    /// The state to go forward to, given the one now (kept for undo).
    pub fn redo(&mut self, now: EditState) -> Option<EditState> {
        let after = self.redo.pop()?;
        self.undo.push(now);
        self.open = None;
        Some(after)
    }

    /// Puts back a step a failed undo or redo took: `state` returns to the undo list (`undo`)
    /// or the redo list, and the state now is dropped from the other.
    pub fn put_back(&mut self, state: EditState, undo: bool) {
        if undo {
            self.redo.pop();
            self.undo.push(state);
        } else {
            self.undo.pop();
            self.redo.push(state);
        }
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// Steps that can be undone and redone.
    pub fn len(&self) -> (usize, usize) {
        (self.undo.len(), self.redo.len())
    }

    /// A new history (new data, a new robot).
    pub fn clear(&mut self) {
        *self = Self::default();
    }
}

impl PrimosApp {
    /// Carries out `action`, recording the state before it when it edited something.
    pub(super) fn run_recorded(&mut self, action: Action) -> Outcome {
        let Some(gesture) = Gesture::of(&action) else {
            return self.run(action);
        };
        let before = self.editor.edit_state();
        let outcome = self.run(action);
        if outcome.is_ok() && self.editor.edit_state() != before {
            let dragging = self
                .ctx
                .as_ref()
                .is_some_and(|c| c.input(|i| i.pointer.any_down()));
            self.history.record(before, gesture, dragging);
        }
        outcome
    }

    /// Back one step (nothing to undo: nothing happens).
    pub(super) fn undo(&mut self) -> Outcome {
        self.step(true)
    }

    /// Forward one step.
    pub(super) fn redo(&mut self) -> Outcome {
        self.step(false)
    }

    fn step(&mut self, back: bool) -> Outcome {
        let now = self.editor.edit_state();
        let target = if back {
            self.history.undo(now)
        } else {
            self.history.redo(now)
        };
        let Some(target) = target else {
            return Ok(Feedback::Quiet);
        };
        self.clocks.stop_sweep();
        if let Err(e) = self.editor.restore(&target) {
            self.history.put_back(target, back);
            return Err(e.into());
        }
        self.state.plot.fit_joints(self.editor.dofs());
        Ok(Feedback::Quiet)
    }

    /// Whether there is a step to undo and one to redo.
    pub fn can_undo_redo(&self) -> (bool, bool) {
        (self.history.can_undo(), self.history.can_redo())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::editor::FitSettings;

    fn state(slider: f64) -> EditState {
        EditState {
            settings: FitSettings::default(),
            used: vec![true; 3],
            sliders: vec![slider],
            vias: Vec::new(),
            task_vias: Vec::new(),
            samples: None,
            within_limits: false,
            duration: 4.0,
            mapping: Vec::new(),
            units: Vec::new(),
            root_scale: 1.0,
            context: None,
            context_ridge: None,
            context_position: None,
            context_origin: None,
        }
    }

    #[test]
    fn a_drag_is_one_step_and_a_click_is_one() {
        let mut h = History::default();
        // a slider dragged over three frames from 0 to 0.3
        for (k, before) in [0.0, 0.1, 0.2].into_iter().enumerate() {
            h.record(state(before), Gesture::Slider(0), true);
            assert_eq!(h.len(), (1, 0), "frame {k}");
        }
        h.end_gesture();
        // the same slider again after the release: a new step
        h.record(state(0.3), Gesture::Slider(0), true);
        // another slider while dragging: a new step too
        h.record(state(0.4), Gesture::Slider(1), true);
        // clicks never merge
        h.record(state(0.5), Gesture::Single, true);
        h.record(state(0.6), Gesture::Single, true);
        assert_eq!(h.len(), (5, 0));
        let back = h.undo(state(0.7)).unwrap();
        assert_eq!(back, state(0.6));
        let back = h.undo(back).unwrap();
        assert_eq!(back, state(0.5));
        assert_eq!(h.len(), (3, 2));
        let fwd = h.redo(back).unwrap();
        assert_eq!(fwd, state(0.6));
        // a new edit drops what could be redone
        h.record(state(0.6), Gesture::Single, false);
        assert!(!h.can_redo());
        // down to the first step: the state before the drag
        let mut s = state(9.0);
        while let Some(prev) = h.undo(s.clone()) {
            s = prev;
        }
        assert_eq!(s, state(0.0));
        h.clear();
        assert_eq!(h.len(), (0, 0));
    }

    #[test]
    fn history_is_bounded() {
        let mut h = History::default();
        for k in 0..MAX_STEPS + 10 {
            h.record(state(k as f64), Gesture::Single, false);
        }
        assert_eq!(h.len(), (MAX_STEPS, 0));
        let mut s = state(-1.0);
        while let Some(prev) = h.undo(s.clone()) {
            s = prev;
        }
        assert_eq!(s, state(10.0), "the oldest went first");
    }
}
