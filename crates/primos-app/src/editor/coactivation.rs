//! Two primitives co-activated in the editor (SPEC §5, §13): the movement on show and a second
//! model (or session) of the same DoFs; at each step the product of the two step Gaussians
//! raised to their activations — constant (a₁, a₂) or a cross-fade a₁ = 1 − z, a₂ = z. While on,
//! the plots' band and the current trajectory are the co-activated mean and σ, the arm plays it
//! and exports write it. The first primitive is the distribution on show (its via-points and
//! context included), the second its own prior.

use nalgebra::DMatrix;

use super::Editor;
use primos_math::coactivation::coactivate_models;
use primos_math::{MathError, ProPrimos};

/// σ² added to both step covariances (SPEC §13's default).
pub const COACTIVATION_NOISE: f64 = 1e-6;

/// How the two primitives are activated over the movement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Activation {
    /// (a₁, a₂) at every step, each in [0, 1], not both 0.
    Constant(f64, f64),
    /// a₁ = 1 − z, a₂ = z: from the first primitive to the second.
    Blend,
}

impl Activation {
    fn at(self, z: f64) -> (f64, f64) {
        match self {
            Self::Constant(a1, a2) => (a1, a2),
            Self::Blend => (1.0 - z, z),
        }
    }

    pub fn valid(self) -> bool {
        match self {
            Self::Constant(a1, a2) => {
                (0.0..=1.0).contains(&a1) && (0.0..=1.0).contains(&a2) && a1 + a2 > 0.0
            }
            Self::Blend => true,
        }
    }
}

/// The second primitive, the activations, and the co-activated mean and σ on the grid.
#[derive(Debug, Clone)]
pub(super) struct Coactivation {
    pub name: String,
    pub second: ProPrimos,
    pub activation: Activation,
    pub mean: DMatrix<f64>,
    pub std: DMatrix<f64>,
}

impl Editor {
    /// The second primitive's name and the activations, while co-activating.
    pub fn coactivation(&self) -> Option<(&str, Activation)> {
        self.coactivation
            .as_ref()
            .map(|c| (c.name.as_str(), c.activation))
    }

    /// Co-activates the movement on show with `second` (named `name`): its DoFs must be the
    /// same, in the same order.
    pub fn start_coactivation(
        &mut self,
        name: String,
        second: ProPrimos,
        activation: Activation,
    ) -> Result<(), MathError> {
        if second.dofs() != self.dofs.as_slice() {
            return Err(MathError::CoactivationDofs {
                first: self.dofs.join(", "),
                second: second.dofs().join(", "),
            });
        }
        self.coactivation = Some(Coactivation {
            name,
            second,
            activation,
            mean: DMatrix::zeros(0, 0),
            std: DMatrix::zeros(0, 0),
        });
        self.set_activation(activation)
    }

    /// New activations (refused unless in [0, 1] and not both 0).
    pub fn set_activation(&mut self, activation: Activation) -> Result<(), MathError> {
        if let Activation::Constant(a1, a2) = activation
            && !activation.valid()
        {
            return Err(MathError::BadActivation { a1, a2 });
        }
        let Some(c) = self.coactivation.as_mut() else {
            return Ok(());
        };
        c.activation = activation;
        self.refresh_distribution(self.distribution.clone())
    }

    /// Back to the movement on show alone.
    pub fn stop_coactivation(&mut self) -> Result<(), MathError> {
        if self.coactivation.take().is_none() {
            return Ok(());
        }
        self.refresh_distribution(self.distribution.clone())
    }

    /// The co-activated mean and σ of the distribution on show with the second primitive on
    /// `phases` (`None` when not co-activating).
    pub(super) fn coactivated(&self, phases: &[f64]) -> Result<Option<super::Band>, MathError> {
        let Some(c) = &self.coactivation else {
            return Ok(None);
        };
        let m1 = self
            .model
            .clone()
            .with_noise(self.model.noise_var() + COACTIVATION_NOISE)?;
        let m2 = c
            .second
            .clone()
            .with_noise(c.second.noise_var() + COACTIVATION_NOISE)?;
        let activations: Vec<(f64, f64)> = phases.iter().map(|&z| c.activation.at(z)).collect();
        let steps = coactivate_models(
            (&m1, &self.distribution),
            (&m2, m2.alpha_distribution()),
            phases,
            &activations,
        )?;
        let d = self.dofs.len();
        let mean = DMatrix::from_fn(steps.len(), d, |k, j| steps[k].mean[j]);
        let std = DMatrix::from_fn(steps.len(), d, |k, j| steps[k].cov[(j, j)].max(0.0).sqrt());
        Ok(Some((mean, std)))
    }

    /// After the distribution changed: the co-activated band and mean on the editor's grid.
    pub(super) fn refresh_coactivation(&mut self) -> Result<(), MathError> {
        let Some((mean, std)) = self.coactivated(self.grid.phases())? else {
            return Ok(());
        };
        self.band = (mean.clone(), std.clone());
        if let Some(c) = self.coactivation.as_mut() {
            c.mean = mean;
            c.std = std;
        }
        Ok(())
    }

    /// The co-activated mean, when co-activating: the current trajectory.
    pub(super) fn coactivated_mean(&self) -> Option<&DMatrix<f64>> {
        self.coactivation.as_ref().map(|c| &c.mean)
    }
}
