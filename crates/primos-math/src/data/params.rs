//! Hyper-parameters of the fit, checked once up front so the math never sees n = 0,
//! a negative width or a NaN ridge factor (the `ParamGuard` idea of linfa).

use crate::error::{MathError, Result};

/// Default number of basis functions (SPEC §2).
pub const DEFAULT_BASIS: usize = 20;
pub use crate::numeric::sizes::MAX_BASIS;
/// Default ridge factor λ (SPEC §2).
pub const DEFAULT_RIDGE: f64 = 1e-6;

/// The default width rule of SPEC §2: h = 1 / (n·√(2n)), a variance on the phase axis.
pub fn default_width(n: usize) -> f64 {
    let n = n as f64;
    1.0 / (n * (2.0 * n).sqrt())
}

/// Basis size, width and ridge factor of a movement-primitive fit, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitParams {
    basis: usize,
    width: f64,
    ridge: f64,
}

impl FitParams {
    /// Checks the values; `width = None` takes the default rule h(n).
    pub fn new(basis: usize, width: Option<f64>, ridge: f64) -> Result<Self> {
        if basis == 0 {
            return Err(MathError::NoBasis(basis));
        }
        if basis > MAX_BASIS {
            return Err(MathError::TooManyBasis(basis));
        }
        let width = width.unwrap_or_else(|| default_width(basis));
        if !(width.is_finite() && width > 0.0) {
            return Err(MathError::BadWidth(width));
        }
        if !(ridge.is_finite() && ridge >= 0.0) {
            return Err(MathError::BadRidge(ridge));
        }
        Ok(Self {
            basis,
            width,
            ridge,
        })
    }

    /// Number of basis functions n.
    pub fn basis(&self) -> usize {
        self.basis
    }
    /// Width h (variance on the phase axis).
    pub fn width(&self) -> f64 {
        self.width
    }
    /// Ridge factor λ.
    pub fn ridge(&self) -> f64 {
        self.ridge
    }
}

impl Default for FitParams {
    fn default() -> Self {
        Self {
            basis: DEFAULT_BASIS,
            width: default_width(DEFAULT_BASIS),
            ridge: DEFAULT_RIDGE,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_width_matches_rule() {
        // n = 20: 1 / (20 · √40)
        assert!((default_width(20) - 1.0 / (20.0 * 40f64.sqrt())).abs() < 1e-18);
        assert_eq!(default_width(2), 0.25);
    }

    #[test]
    fn rejects_bad_values() {
        assert!(matches!(
            FitParams::new(0, None, 0.0),
            Err(MathError::NoBasis(0))
        ));
        assert!(FitParams::new(MAX_BASIS, None, 0.0).is_ok());
        assert!(matches!(
            FitParams::new(MAX_BASIS + 1, None, 0.0),
            Err(MathError::TooManyBasis(1001))
        ));
        assert!(matches!(
            FitParams::new(3, Some(-1.0), 0.0),
            Err(MathError::BadWidth(_))
        ));
        assert!(matches!(
            FitParams::new(3, Some(f64::NAN), 0.0),
            Err(MathError::BadWidth(_))
        ));
        assert!(matches!(
            FitParams::new(3, None, -1e-3),
            Err(MathError::BadRidge(_))
        ));
        assert!(FitParams::new(3, None, 0.0).is_ok());
    }
}
