//! Pro-PriMos (SPEC §5, Eqs. 8–12): a Gaussian N(μ_α, Σ_α) over the α of the demonstrations,
//! the trajectory distribution it induces, the map back to a ProMP, sampling and via-points.

use nalgebra::{DMatrix, DVector};

use crate::data::dataset::Dataset;
use crate::data::params::FitParams;
use crate::error::{MathError, Result};
use crate::fit::basis::RbfBasis;
use crate::fit::context::ContextModel;
use crate::fit::primos::{PrincipalMovements, alphas_of, weights_of};
use crate::fit::promp::ProMp;
use crate::generate::conditioning::{ViaPoint, observe};
use crate::generate::gaussian::Gaussian;
use crate::generate::trajectory::Synthesizer;
use crate::numeric::rng::Rng;

/// A fitted Pro-PriMos model: everything needed to generate, sample and condition movements
/// without the demonstrations.
#[derive(Debug, Clone, PartialEq)]
pub struct ProPrimos {
    params: FitParams,
    basis: RbfBasis,
    dofs: Vec<String>,
    mean_weights: DVector<f64>,
    components: DMatrix<f64>,
    eigenvalues: Vec<f64>,
    total_variance: f64,
    alpha: Gaussian,
    noise_var: f64,
    duration: f64,
    demos: usize,
    /// How α depends on the task's context (SPEC §13), when the data had contexts.
    context: Option<ContextModel>,
    /// The units the data's values were recorded in, when what recorded them said so (SPEC §11).
    units: Option<DataUnits>,
}

/// The units a dataset's values were recorded in, as what recorded them said (a LeRobot
/// dataset's `robot_type`, SPEC §11): a unit name per DoF (`rad`, `deg`, `range`) and where it
/// came from. The model keeps them so that what meets a robot later converts without asking.
#[derive(Debug, Clone, PartialEq)]
pub struct DataUnits {
    /// Where the units came from, in words (`robot_type so101_follower`).
    pub from: String,
    /// A unit name per DoF.
    pub dofs: Vec<String>,
}

/// The parts of a model as stored in a file (see `io::model`).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelParts {
    pub params: FitParams,
    pub dofs: Vec<String>,
    pub mean_weights: DVector<f64>,
    pub components: DMatrix<f64>,
    pub eigenvalues: Vec<f64>,
    pub total_variance: f64,
    pub mu_alpha: DVector<f64>,
    pub sigma_alpha: DMatrix<f64>,
    pub noise_var: f64,
    pub duration: f64,
    pub demos: usize,
    pub context: Option<ContextModel>,
    pub units: Option<DataUnits>,
}

impl ProPrimos {
    /// Fits ProMP weights, the PCA and the α distribution with `nc` components (Algorithm 1).
    pub fn fit(dataset: &Dataset, params: &FitParams, nc: usize) -> Result<Self> {
        let promp = ProMp::fit(dataset, params)?;
        let pm = PrincipalMovements::fit(&promp);
        Self::from_fits(dataset, &promp, &pm, nc)
    }

    /// The model from an existing ProMP fit and PCA: α_i by Eq. 7 for every demonstration,
    /// μ_α = (1/m)Σα_i, Σ_α = (1/m)Σ(α_i − μ_α)(α_i − μ_α)ᵀ.
    pub fn from_fits(
        dataset: &Dataset,
        promp: &ProMp,
        pm: &PrincipalMovements,
        nc: usize,
    ) -> Result<Self> {
        Ok(Self::with_alphas(dataset, promp, pm, nc)?.0)
    }

    /// Fits the model and its context model (SPEC §13): `contexts` holds a row per
    /// demonstration (in the dataset's order) of the columns `names`; ρ as given, else chosen
    /// by leave-one-out.
    pub fn fit_with_contexts(
        dataset: &Dataset,
        params: &FitParams,
        nc: usize,
        names: &[String],
        contexts: &DMatrix<f64>,
        ridge: Option<f64>,
    ) -> Result<Self> {
        let promp = ProMp::fit(dataset, params)?;
        let pm = PrincipalMovements::fit(&promp);
        let (mut model, alphas) = Self::with_alphas(dataset, &promp, &pm, nc)?;
        model.context = Some(ContextModel::fit(names, contexts, &alphas, ridge)?);
        Ok(model)
    }

    /// [`Self::from_fits`] and the demonstrations' α_i (Eq. 7).
    fn with_alphas(
        dataset: &Dataset,
        promp: &ProMp,
        pm: &PrincipalMovements,
        nc: usize,
    ) -> Result<(Self, Vec<DVector<f64>>)> {
        let omega = pm.components(nc)?;
        let alphas = alphas_of(promp, &omega, pm.mean_weights())?;
        let alpha = alpha_gaussian(&alphas, nc)?;
        let eigenvalues = (0..nc)
            .map(|c| pm.eigenvalues().get(c).copied().unwrap_or(0.0))
            .collect();
        Ok((
            Self {
                params: *promp.params(),
                basis: promp.basis().clone(),
                dofs: dataset.dofs().to_vec(),
                mean_weights: pm.mean_weights().clone(),
                components: omega,
                eigenvalues,
                total_variance: pm.total_variance(),
                alpha,
                noise_var: 0.0,
                duration: dataset.mean_duration(),
                demos: dataset.len(),
                context: None,
                units: None,
            },
            alphas,
        ))
    }

    /// Rebuilds a model from stored parts, checking every shape.
    pub fn from_parts(p: ModelParts) -> Result<Self> {
        let dim = p.params.basis() * p.dofs.len();
        let nc = p.components.ncols();
        if p.dofs.is_empty() {
            return Err(MathError::NoDofs);
        }
        if nc == 0 {
            return Err(MathError::NoComponents);
        }
        let checks: [(&'static str, usize, usize); 5] = [
            ("mean_weights (basis × DoFs)", dim, p.mean_weights.len()),
            ("each component (basis × DoFs)", dim, p.components.nrows()),
            ("eigenvalues (one per component)", nc, p.eigenvalues.len()),
            ("mu_alpha (one per component)", nc, p.mu_alpha.len()),
            (
                "sigma_alpha (components × components)",
                nc * nc,
                p.sigma_alpha.len(),
            ),
        ];
        for (what, expected, got) in checks {
            if expected != got {
                return Err(MathError::WrongLength {
                    what,
                    expected,
                    got,
                });
            }
        }
        if !(p.noise_var.is_finite() && p.noise_var >= 0.0) {
            return Err(MathError::BadNoise(p.noise_var));
        }
        if !(p.duration.is_finite() && p.duration > 0.0) {
            return Err(MathError::BadDuration(p.duration));
        }
        if p.mean_weights.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the model's mean weights",
            });
        }
        if p.components.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the model's principal movements",
            });
        }
        if let Some(c) = &p.context {
            c.check_shape(nc)?;
        }
        if let Some(u) = &p.units {
            check_units(u, p.dofs.len())?;
        }
        let alpha = Gaussian::new(p.mu_alpha, p.sigma_alpha)?;
        let model = Self {
            basis: RbfBasis::new(&p.params),
            params: p.params,
            dofs: p.dofs,
            mean_weights: p.mean_weights,
            components: p.components,
            eigenvalues: p.eigenvalues,
            total_variance: p.total_variance,
            alpha,
            noise_var: p.noise_var,
            duration: p.duration,
            demos: p.demos,
            context: p.context,
            units: p.units,
        };
        model.check_usable()?;
        Ok(model)
    }

    /// Finite numbers can still overflow when used (a basis width of 1e160, components of
    /// 1e308): the mean movement and its ±σ band on a few phases must come out finite, or the
    /// model is refused in words rather than writing `null` trajectories later.
    fn check_usable(&self) -> Result<()> {
        let synth = self.synthesizer(&crate::fit::basis::uniform_phases(11));
        let (mean, std) = self.band(&self.alpha, &synth)?;
        if mean.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the model's mean movement (its basis width or weights are too large to compute with)",
            });
        }
        if std.iter().any(|v| !v.is_finite()) {
            return Err(MathError::NonFiniteResult {
                what: "the model's spread (its covariance or principal movements are too large to compute with)",
            });
        }
        Ok(())
    }

    /// The stored parts (inverse of [`Self::from_parts`]).
    pub fn to_parts(&self) -> ModelParts {
        ModelParts {
            params: self.params,
            dofs: self.dofs.clone(),
            mean_weights: self.mean_weights.clone(),
            components: self.components.clone(),
            eigenvalues: self.eigenvalues.clone(),
            total_variance: self.total_variance,
            mu_alpha: self.alpha.mean.clone(),
            sigma_alpha: self.alpha.cov.clone(),
            noise_var: self.noise_var,
            duration: self.duration,
            demos: self.demos,
            context: self.context.clone(),
            units: self.units.clone(),
        }
    }

    /// The model with a context model fitted on its demonstrations' α (or without one).
    pub fn with_context(mut self, context: Option<ContextModel>) -> Result<Self> {
        if let Some(c) = &context {
            c.check_shape(self.components.ncols())?;
        }
        self.context = context;
        Ok(self)
    }

    /// The model with the units its data were recorded in (or none: as they are).
    pub fn with_units(mut self, units: Option<DataUnits>) -> Result<Self> {
        if let Some(u) = &units {
            check_units(u, self.dofs.len())?;
        }
        self.units = units;
        Ok(self)
    }

    /// The units the data were recorded in, when what recorded them said so.
    pub fn units(&self) -> Option<&DataUnits> {
        self.units.as_ref()
    }

    /// The context model, when the model was fitted with contexts.
    pub fn context(&self) -> Option<&ContextModel> {
        self.context.as_ref()
    }

    /// The model with its α distribution replaced (by the one conditioned on a context): what
    /// samples, bands and via-points start from.
    pub fn with_alpha(mut self, alpha: Gaussian) -> Result<Self> {
        if alpha.mean.len() != self.components.ncols() {
            return Err(MathError::WrongLength {
                what: "α (one per component)",
                expected: self.components.ncols(),
                got: alpha.mean.len(),
            });
        }
        self.alpha = alpha;
        Ok(self)
    }

    /// N(α̂(c), Σ_α|c) for a context `c` of the kept columns (SPEC §13), at ridge `ridge` (the
    /// model's unless given); an error when the model has no context model.
    pub fn context_distribution(&self, c: &[f64], ridge: Option<f64>) -> Result<Gaussian> {
        let Some(context) = &self.context else {
            return Err(MathError::NoContextModel);
        };
        context.predict(&self.alpha, c, ridge)
    }

    /// Sets the observation noise σ_τ² of the trajectory distribution (SPEC §3, default 0).
    pub fn with_noise(mut self, noise_var: f64) -> Result<Self> {
        if !(noise_var.is_finite() && noise_var >= 0.0) {
            return Err(MathError::BadNoise(noise_var));
        }
        self.noise_var = noise_var;
        Ok(self)
    }

    pub fn params(&self) -> &FitParams {
        &self.params
    }
    pub fn basis(&self) -> &RbfBasis {
        &self.basis
    }
    pub fn dofs(&self) -> &[String] {
        &self.dofs
    }
    /// ω̄.
    pub fn mean_weights(&self) -> &DVector<f64> {
        &self.mean_weights
    }
    /// Ω, (n·d)×n_c.
    pub fn components(&self) -> &DMatrix<f64> {
        &self.components
    }
    /// Number of components n_c.
    pub fn component_count(&self) -> usize {
        self.components.ncols()
    }
    /// λ_1 … λ_nc (0 beyond the rank).
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }
    /// Σ_i λ_i over every eigenvalue of Σ_ω.
    pub fn total_variance(&self) -> f64 {
        self.total_variance
    }
    /// N(μ_α, Σ_α).
    pub fn alpha_distribution(&self) -> &Gaussian {
        &self.alpha
    }
    /// σ_τ².
    pub fn noise_var(&self) -> f64 {
        self.noise_var
    }
    /// Mean duration of the demonstrations (the default duration of generated trajectories).
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Number of demonstrations the model was fitted on.
    pub fn demo_count(&self) -> usize {
        self.demos
    }
    /// Explained variance of the n_c components.
    pub fn explained_variance(&self) -> f64 {
        if self.total_variance <= 0.0 || self.eigenvalues.iter().all(|&l| l == 0.0) {
            return 1.0;
        }
        (self.eigenvalues.iter().sum::<f64>() / self.total_variance).min(1.0)
    }

    /// ω = ω̄ + Ωα (the argument of Eq. 5).
    pub fn weights(&self, alpha: &DVector<f64>) -> Result<DVector<f64>> {
        if alpha.len() != self.component_count() {
            return Err(MathError::WrongLength {
                what: "α (one value per component)",
                expected: self.component_count(),
                got: alpha.len(),
            });
        }
        Ok(weights_of(&self.mean_weights, &self.components, alpha))
    }

    /// A synthesizer for this model's basis on the given phases.
    pub fn synthesizer(&self, phases: &[f64]) -> Synthesizer {
        Synthesizer::new(&self.basis, phases, self.dofs.len())
    }

    /// The map back to a ProMP (Eq. 12): μ̂_ω = Ωμ_α + ω̄, Σ̂_ω = ΩΣ_αΩᵀ.
    pub fn to_promp(&self, alpha: &Gaussian) -> Result<Gaussian> {
        let mean = self.weights(&alpha.mean)?;
        let mut cov = &self.components * &alpha.cov * self.components.transpose();
        crate::numeric::linalg::symmetrize(&mut cov);
        Gaussian::new(mean, cov)
    }

    /// A factor F of Σ̂_ω = ΩΣ_αΩᵀ (F = ΩL with LLᵀ = Σ_α), for trajectory bands.
    pub fn weight_factor(&self, alpha: &Gaussian) -> DMatrix<f64> {
        &self.components * alpha.sampling_factor()
    }

    /// Trajectory mean and ±1σ per step and DoF (Eqs. 8–10) on a synthesizer's grid.
    pub fn band(
        &self,
        alpha: &Gaussian,
        synth: &Synthesizer,
    ) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
        let mean = self.weights(&alpha.mean)?;
        synth.band(&mean, &self.weight_factor(alpha), self.noise_var)
    }

    /// Conditions an α distribution on via-points (SPEC §5): A = rows of Ψ_{z*}Ω,
    /// offset = rows of Ψ_{z*}ω̄.
    pub fn condition(&self, alpha: &Gaussian, vias: &[ViaPoint]) -> Result<Gaussian> {
        let obs = observe(&self.basis, self.dofs.len(), vias)?;
        let a = &obs.psi * &self.components;
        let offset = &obs.psi * &self.mean_weights;
        alpha.condition(&a, &offset, &obs.y, &obs.noise)
    }

    /// `count` α samples from a distribution (seeded; see [`Rng`]).
    pub fn sample(&self, alpha: &Gaussian, rng: &mut Rng, count: usize) -> Vec<DVector<f64>> {
        alpha.sample(rng, count)
    }
}

/// Units name one unit per DoF.
fn check_units(units: &DataUnits, dofs: usize) -> Result<()> {
    match units.dofs.len() == dofs {
        true => Ok(()),
        false => Err(MathError::UnitsShape {
            dofs,
            units: units.dofs.len(),
        }),
    }
}

/// μ_α and Σ_α of a set of α vectors, population (1/m).
pub fn alpha_gaussian(alphas: &[DVector<f64>], nc: usize) -> Result<Gaussian> {
    let m = alphas.len();
    if m == 0 {
        return Err(MathError::NoDemonstrations);
    }
    let mean = alphas.iter().fold(DVector::zeros(nc), |acc, a| acc + a) / m as f64;
    let mut cov = DMatrix::zeros(nc, nc);
    for a in alphas {
        let c = a - &mean;
        cov += &c * c.transpose();
    }
    cov /= m as f64;
    crate::numeric::linalg::symmetrize(&mut cov);
    Gaussian::new(mean, cov)
}

/// Conditions a ProMP weight distribution N(μ_ω, Σ_ω) on via-points (SPEC §5, in ω space).
pub fn condition_weights(
    basis: &RbfBasis,
    dofs: usize,
    weights: &Gaussian,
    vias: &[ViaPoint],
) -> Result<Gaussian> {
    let obs = observe(basis, dofs, vias)?;
    let offset = DVector::zeros(obs.y.len());
    weights.condition(&obs.psi, &offset, &obs.y, &obs.noise)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::wave_dataset;
    use crate::fit::basis::phases;
    use crate::fit::primos::alpha;
    use crate::generate::trajectory::TimeGrid;

    fn model(nc: usize) -> (Dataset, ProPrimos) {
        let ds = wave_dataset(8, 3, 40).unwrap();
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let m = ProPrimos::fit(&ds, &params, nc).unwrap();
        (ds, m)
    }

    #[test]
    fn alpha_moments_by_hand() {
        let (ds, m) = model(2);
        let promp = ProMp::fit(&ds, m.params()).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        let omega = pm.components(2).unwrap();
        let alphas: Vec<DVector<f64>> = promp
            .fits()
            .iter()
            .map(|f| alpha(&omega, pm.mean_weights(), f, 1e-6).unwrap())
            .collect();
        let mut mu = DVector::zeros(2);
        for a in &alphas {
            mu += a;
        }
        mu /= 8.0;
        let mut cov = DMatrix::zeros(2, 2);
        for a in &alphas {
            cov += (a - &mu) * (a - &mu).transpose();
        }
        cov /= 8.0;
        assert!((&m.alpha_distribution().mean - mu).abs().max() < 1e-14);
        assert!((&m.alpha_distribution().cov - cov).abs().max() < 1e-14);
    }

    #[test]
    fn promp_map_matches_band() {
        let (_, m) = model(3);
        let grid = TimeGrid::uniform(1.0, 7).unwrap();
        let synth = m.synthesizer(grid.phases());
        let (mu, sd) = m.band(m.alpha_distribution(), &synth).unwrap();
        let w = m.to_promp(m.alpha_distribution()).unwrap();
        let n = m.basis().len();
        for (k, &z) in grid.phases().iter().enumerate() {
            let phi = m.basis().eval(z);
            for d in 0..3 {
                let mut row = DVector::zeros(n * 3);
                for i in 0..n {
                    row[d * n + i] = phi[i];
                }
                let var = (row.transpose() * &w.cov * &row)[(0, 0)];
                let mean = row.dot(&w.mean);
                assert!((mu[(k, d)] - mean).abs() < 1e-10);
                assert!((sd[(k, d)] - var.max(0.0).sqrt()).abs() < 1e-7);
            }
        }
    }

    #[test]
    fn via_point_pulls_trajectory_and_shrinks_variance() {
        let (_, m) = model(4);
        let target = 0.3;
        let via = ViaPoint::new(0.4, vec![(1, target)], 1e-8).unwrap();
        let cond = m.condition(m.alpha_distribution(), &[via]).unwrap();
        let synth = m.synthesizer(&[0.4]);
        let tau = synth.trajectory(&m.weights(&cond.mean).unwrap()).unwrap();
        assert!((tau[(0, 1)] - target).abs() < 1e-3, "{}", tau[(0, 1)]);
        let (_, sd0) = m.band(m.alpha_distribution(), &synth).unwrap();
        let (_, sd1) = m.band(&cond, &synth).unwrap();
        assert!(sd1[(0, 1)] <= sd0[(0, 1)] + 1e-12);
    }

    #[test]
    fn omega_space_conditioning_matches_alpha_space_for_mapped_promp() {
        // Conditioning α then mapping to ω equals conditioning the mapped ProMP in ω space.
        let (_, m) = model(3);
        let via = ViaPoint::new(0.7, vec![(0, 0.5), (2, -0.2)], 1e-4).unwrap();
        let a = m
            .condition(m.alpha_distribution(), std::slice::from_ref(&via))
            .unwrap();
        let via_w = m.to_promp(&a).unwrap();
        let prior_w = m.to_promp(m.alpha_distribution()).unwrap();
        let w = condition_weights(m.basis(), 3, &prior_w, &[via]).unwrap();
        assert!((via_w.mean - w.mean).abs().max() < 1e-8);
        assert!((via_w.cov - w.cov).abs().max() < 1e-8);
    }

    #[test]
    fn all_components_reproduce_promp_reconstruction() {
        // Exact without regularization: Ψω_i lies in Ψ(ω̄ + span Ω), the set Eq. 7 projects onto.
        let ds = wave_dataset(6, 2, 30).unwrap();
        let params = FitParams::new(5, None, 0.0).unwrap();
        let promp = ProMp::fit(&ds, &params).unwrap();
        let pm = PrincipalMovements::fit(&promp);
        let omega = pm.components(pm.rank()).unwrap();
        for (demo, fit) in ds.demos().iter().zip(promp.fits()) {
            let a = alpha(&omega, pm.mean_weights(), fit, 0.0).unwrap();
            let synth = Synthesizer::new(promp.basis(), &phases(demo.t()), 2);
            let via_alpha = synth
                .trajectory(&weights_of(pm.mean_weights(), &omega, &a))
                .unwrap();
            let direct = synth.trajectory(&fit.weights).unwrap();
            assert!((via_alpha - direct).abs().max() < 1e-6);
        }
    }

    #[test]
    fn samples_match_alpha_moments() {
        let (_, m) = model(3);
        let dist = m.alpha_distribution();
        let n = 50_000;
        let xs = m.sample(dist, &mut Rng::new(5), n);
        let mean = xs.iter().fold(DVector::zeros(3), |acc, x| acc + x) / n as f64;
        let mut cov = DMatrix::zeros(3, 3);
        for x in &xs {
            cov += (x - &mean) * (x - &mean).transpose();
        }
        cov /= n as f64;
        let scale = dist.cov.abs().max();
        assert!((mean - &dist.mean).abs().max() < 0.03 * scale.sqrt());
        assert!((cov - &dist.cov).abs().max() < 0.03 * scale);
    }

    #[test]
    fn parts_round_trip_and_shape_checks() {
        let (_, m) = model(2);
        let back = ProPrimos::from_parts(m.to_parts()).unwrap();
        assert_eq!(back, m);
        let mut bad = m.to_parts();
        bad.mu_alpha = DVector::zeros(3);
        assert!(matches!(
            ProPrimos::from_parts(bad),
            Err(MathError::WrongLength { .. })
        ));
        assert!(m.weights(&DVector::zeros(5)).is_err());
    }
}
