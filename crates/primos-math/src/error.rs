//! Errors of the math core: every variant carries the facts a user needs to fix the input.
//! The CLI and the editor decide how to show them; the core never prints.

use thiserror::Error;

/// Everything the math core can refuse.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MathError {
    #[error("the number of basis functions must be at least 1 (got {0})")]
    NoBasis(usize),
    #[error(
        "{0} basis functions are more than primos fits (at most {max}: each demonstration's \
         Gram matrix alone has n² entries)",
        max = crate::numeric::sizes::MAX_BASIS
    )]
    TooManyBasis(usize),
    #[error("the basis width must be a positive finite number (got {})", shown(.0))]
    BadWidth(f64),
    #[error("the ridge factor must be a finite number ≥ 0 (got {})", shown(.0))]
    BadRidge(f64),
    #[error("the observation noise σ_τ² must be a finite number ≥ 0 (got {})", shown(.0))]
    BadNoise(f64),
    #[error("the context ridge ρ must be a finite number > 0 (got {})", shown(.0))]
    BadContextRidge(f64),
    #[error(
        "choosing the context ridge by leave-one-out needs at least 3 demonstrations (got {0}); \
         give --context-ridge"
    )]
    TooFewForContexts(usize),
    #[error(
        "this model was fitted without contexts: fit it again from data with a contexts.csv \
         (or --contexts FILE) to condition on a context"
    )]
    NoContextModel,
    #[error(
        "co-activation needs the same DoFs in the same order: the movement has {first}, the second primitive {second}"
    )]
    CoactivationDofs { first: String, second: String },
    #[error(
        "the duration grid needs 0 < LO ≤ HI and 1 to {max} durations (got {}:{}:{n})",
        shown(.lo),
        shown(.hi),
        max = crate::numeric::sizes::MAX_DURATIONS
    )]
    BadDurationGrid { lo: f64, hi: f64, n: usize },
    #[error("an observed fraction must lie in (0, 1] (got {})", shown(.0))]
    BadFraction(f64),
    #[error("the observation is empty: it needs at least one frame of at least one DoF")]
    EmptyObservation,
    #[error("the observed frames' times must be finite and strictly increasing")]
    ObservationTimes,
    #[error(
        "every duration tried (the longest {} s) is shorter than the {} s observed",
        shown(.longest),
        shown(.observed)
    )]
    DurationsTooShort { observed: f64, longest: f64 },
    #[error(
        "{demo}: its first {percent} % lasts {observed} s, longer than every duration its fold tries \
         (the longest {longest} s, twice the other demonstrations' mean duration); leave the longest \
         takes out (--exclude) or observe less of each"
    )]
    PredictedTooLong {
        demo: String,
        percent: f64,
        observed: f64,
        longest: f64,
    },
    #[error("the model's units name {units} DoF(s) but the model has {dofs}")]
    UnitsShape { dofs: usize, units: usize },
    #[error(
        "the context column '{0}' holds values too large to compute with (their squares overflow): rescale it"
    )]
    ContextTooLarge(String),
    #[error("the context model does not fit the model: {0}")]
    ContextShape(String),
    #[error(
        "every context column is the same for all demonstrations ({0}): there is nothing to learn from them"
    )]
    ConstantContexts(String),
    #[error("the dataset has no demonstrations")]
    NoDemonstrations,
    #[error("statistics of other {what} cannot be merged (SPEC §15)")]
    StatsMismatch { what: &'static str },
    #[error("no demonstration is named '{name}'; the demonstrations are: {available}")]
    UnknownDemonstration { name: String, available: String },
    #[error("the dataset has no degrees of freedom")]
    NoDofs,
    #[error("demonstration '{name}' has {frames} frame(s); at least 2 are needed")]
    TooFewFrames { name: String, frames: usize },
    #[error("{what} of {count} phase(s): at least 2 are needed")]
    TooFewPhases { what: &'static str, count: usize },
    #[error(
        "{what} would be {values} values, more than the {max} primos makes at once \
         ({max_mb} MB): ask for fewer",
        max = crate::numeric::sizes::MAX_VALUES,
        max_mb = crate::numeric::sizes::MAX_VALUES * 8 / 1_000_000
    )]
    TooManyValues { what: String, values: usize },
    #[error("demonstration '{name}' has {got} DoF columns but the dataset has {expected}")]
    DofCountMismatch {
        name: String,
        expected: usize,
        got: usize,
    },
    #[error("demonstration '{name}': {times} time stamps but {rows} rows of values")]
    LengthMismatch {
        name: String,
        times: usize,
        rows: usize,
    },
    #[error("demonstration '{name}': time is not strictly increasing at frame {frame}")]
    TimeNotIncreasing { name: String, frame: usize },
    #[error(
        "demonstration '{name}': value {value:e} at frame {frame}, DoF '{dof}' is larger than 1e100 in magnitude: its squares would overflow (rescale the data, e.g. to other units)"
    )]
    TooLarge {
        name: String,
        frame: usize,
        dof: String,
        value: f64,
    },
    #[error(
        "the trajectory '{name}' is not a finite number at some step: its α or the model's numbers are too large to compute with"
    )]
    TrajectoryOverflow { name: String },
    #[error(
        "a duration of {duration:e} s over {steps} steps gives time stamps that are not strictly increasing: use a longer duration"
    )]
    GridNotIncreasing { duration: f64, steps: usize },
    #[error(
        "demonstration '{name}': its time runs from {first:e} to {last:e} s, a span too long to compute with"
    )]
    TimeSpanOverflow { name: String, first: f64, last: f64 },
    #[error("demonstration '{name}': value at frame {frame}, DoF '{dof}' is not a finite number")]
    NotFinite {
        name: String,
        frame: usize,
        dof: String,
    },
    #[error(
        "the ridge regression of demonstration '{name}' is singular ({frames} frames, {basis} basis functions, ridge {ridge}): use a larger ridge factor, fewer basis functions, or a narrower width (very wide basis functions are all alike)"
    )]
    SingularFit {
        name: String,
        frames: usize,
        basis: usize,
        ridge: f64,
    },
    #[error("{what}: the linear system is singular or not positive definite")]
    Singular { what: &'static str },
    #[error(
        "asked for {asked} components but the weight space has only {max} dimensions (basis × DoFs)"
    )]
    TooManyComponents { asked: usize, max: usize },
    #[error("the number of components must be at least 1")]
    NoComponents,
    #[error("the subspace bound is defined for the pooled NRMSE only, not for the NRMSE per DoF")]
    BoundNeedsPooled,
    #[error("expected {expected} values for {what}, got {got}")]
    WrongLength {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("every value of the dataset is the same ({}): NRMSE is undefined", shown(.0))]
    ZeroSpread(f64),
    #[error(
        "an export of {values} numbers is too large (at most {max}): use fewer steps or samples"
    )]
    ExportTooLarge { values: usize, max: usize },
    #[error("leave-one-out needs at least 2 demonstrations (got {0})")]
    LooNeedsTwo(usize),
    #[error("the latent dimension k must be between 1 and the number of DoFs {dofs} (got {k})")]
    BadLatent { k: usize, dofs: usize },
    #[error("a time grid needs at least 2 steps (got {0})")]
    TooFewSteps(usize),
    #[error("the duration must be a positive finite number (got {})", shown(.0))]
    BadDuration(f64),
    #[error("via-point phase must lie in [0, 1] (got {})", shown(.0))]
    BadPhase(f64),
    #[error("via-point variance must be a finite number ≥ 0 (got {})", shown(.0))]
    BadVariance(f64),
    #[error("DoF index {index} is out of range (the model has {dofs} DoFs)")]
    BadDof { index: usize, dofs: usize },
    #[error("activations must lie in [0, 1] and not both be 0 (got {a1}, {a2})")]
    BadActivation { a1: f64, a2: f64 },
    #[error("{what} is not a finite number: a value too large to compute with (it overflowed)")]
    NonFiniteResult { what: &'static str },
}

pub type Result<T, E = MathError> = std::result::Result<T, E>;

/// A number for a message: as Rust writes it, but in scientific notation past a million or
/// below 1e-4 (a hand-edited 1e300 is not three hundred digits).
pub fn shown(x: &f64) -> String {
    let a = x.abs();
    if a.is_finite() && a != 0.0 && !(1e-4..1e6).contains(&a) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(shown(&-1e308), "-1e308");
        assert_eq!(shown(&2.5e-7), "2.5e-7");
        assert_eq!(shown(&0.05), "0.05");
        assert_eq!(shown(&-1.0), "-1");
        assert_eq!(shown(&0.0), "0");
        assert_eq!(shown(&f64::INFINITY), "inf");
    }
}
