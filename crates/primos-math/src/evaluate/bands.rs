//! The paper's other figures of a dataset: the variance figure (Fig. 4: mean ± 2σ of joints for
//! Pro-PriMos with a few principal movements against the full ProMP, Eqs. 4 and 11) and the
//! samples comparison (Table I: samples of the ProMP and of Pro-PriMos, how far they spread and
//! how many leave the demonstrations' envelope).

use nalgebra::{DMatrix, DVector};

use crate::data::dataset::Dataset;
use crate::data::params::FitParams;
use crate::error::Result;
use crate::evaluate::envelope::{Envelope, SampleSpread, spread};
use crate::fit::primos::PrincipalMovements;
use crate::fit::pro_primos::ProPrimos;
use crate::fit::promp::ProMp;
use crate::generate::trajectory::Synthesizer;
use crate::numeric::rng::Rng;

/// One model of the comparison: the full ProMP, or Pro-PriMos with n_c principal movements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    ProMp,
    ProPrimos(usize),
}

impl Method {
    /// The name figures and files use.
    pub fn name(self) -> String {
        match self {
            Self::ProMp => "ProMP".into(),
            Self::ProPrimos(k) => format!("Pro-PriMos, n_c = {k}"),
        }
    }

    /// Values its covariance is encoded with: (n·d)² for the ProMP's Σ_ω, n_c² for Σ_α.
    pub fn covariance_values(self, weight_dim: usize) -> usize {
        match self {
            Self::ProMp => weight_dim * weight_dim,
            Self::ProPrimos(k) => k * k,
        }
    }
}

/// The trajectory distribution of one method on a phase grid: mean and σ per step and DoF.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub method: Method,
    pub mean: DMatrix<f64>,
    pub std: DMatrix<f64>,
}

/// The models compared: the ProMP and Pro-PriMos for each n_c of `components`, fitted once
/// (one ProMP and one PCA for all of them) for both figures.
pub struct Models {
    promp: ProMp,
    /// F with F Fᵀ = Σ_ω (Eq. 4).
    factor: DMatrix<f64>,
    primos: Vec<(usize, ProPrimos)>,
}

impl Models {
    pub fn fit(dataset: &Dataset, params: &FitParams, components: &[usize]) -> Result<Self> {
        let promp = ProMp::fit(dataset, params)?;
        let pm = PrincipalMovements::fit(&promp);
        let primos = components
            .iter()
            .map(|&k| Ok((k, ProPrimos::from_fits(dataset, &promp, &pm, k)?)))
            .collect::<Result<Vec<_>>>()?;
        let factor = promp.covariance_factor();
        Ok(Self {
            promp,
            factor,
            primos,
        })
    }
}

/// Mean ± σ of the ProMP (Eq. 3) and of Pro-PriMos for each n_c in `components` (Eqs. 8–10), on
/// the phases `grid`, without observation noise.
pub fn variance_bands(models: &Models, grid: &[f64]) -> Result<Vec<Band>> {
    let synth = Synthesizer::new(models.promp.basis(), grid, models.promp.dofs());
    let (mean, std) = synth.band(models.promp.mean(), &models.factor, 0.0)?;
    let mut bands = vec![Band {
        method: Method::ProMp,
        mean,
        std,
    }];
    for (k, model) in &models.primos {
        let (mean, std) = model.band(model.alpha_distribution(), &synth)?;
        bands.push(Band {
            method: Method::ProPrimos(*k),
            mean,
            std,
        });
    }
    Ok(bands)
}

/// Samples of one method on the grid and how they spread.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    pub method: Method,
    pub trajectories: Vec<DMatrix<f64>>,
    pub spread: SampleSpread,
}

/// `count` samples of the ProMP (ω = μ_ω + Fε, ε ~ N(0, I_m)) and of Pro-PriMos for each n_c
/// (α ~ N(μ_α, Σ_α), ω = ω̄ + Ωα), each method from its own generator seeded with `seed`, on the
/// phases `grid`; with the demonstrations' envelope there.
pub fn sample_methods(
    models: &Models,
    dataset: &Dataset,
    grid: &[f64],
    count: usize,
    seed: u64,
) -> Result<(Envelope, Vec<Sampled>)> {
    let methods = 1 + models.primos.len();
    crate::generate::trajectory::check_size(&[
        (count, "sample", "samples"),
        (methods, "model", "models"),
        (grid.len(), "phase", "phases"),
        (dataset.dof_count(), "DoF", "DoFs"),
    ])?;
    let envelope = Envelope::of(dataset, grid);
    let synth = Synthesizer::new(models.promp.basis(), grid, dataset.dof_count());
    let mut out = Vec::new();
    let factor = &models.factor;
    let mut rng = Rng::new(seed);
    let weights: Vec<DVector<f64>> = (0..count)
        .map(|_| {
            let eps = DVector::from_fn(factor.ncols(), |_, _| rng.normal());
            models.promp.mean() + factor * eps
        })
        .collect();
    out.push(sampled(Method::ProMp, &synth, &weights, &envelope)?);
    for (k, model) in &models.primos {
        let mut rng = Rng::new(seed);
        let weights = model
            .sample(model.alpha_distribution(), &mut rng, count)
            .iter()
            .map(|a| model.weights(a))
            .collect::<Result<Vec<_>>>()?;
        out.push(sampled(Method::ProPrimos(*k), &synth, &weights, &envelope)?);
    }
    Ok((envelope, out))
}

fn sampled(
    method: Method,
    synth: &Synthesizer,
    weights: &[DVector<f64>],
    envelope: &Envelope,
) -> Result<Sampled> {
    let trajectories = weights
        .iter()
        .map(|w| synth.trajectory(w))
        .collect::<Result<Vec<_>>>()?;
    let spread = spread(&trajectories, envelope);
    Ok(Sampled {
        method,
        trajectories,
        spread,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::synthetic::wave_dataset;
    use crate::fit::basis::phases;

    #[test]
    fn the_promp_factor_gives_its_covariance() {
        let ds = wave_dataset(6, 2, 30).unwrap();
        let promp = ProMp::fit(&ds, &FitParams::new(5, None, 1e-6).unwrap()).unwrap();
        let f = promp.covariance_factor();
        let c = promp.covariance();
        assert!((&f * f.transpose() - &c).abs().max() < 1e-12 * c.abs().max().max(1.0));
    }

    #[test]
    fn bands_equal_the_distribution_computed_directly() {
        let ds = wave_dataset(8, 2, 40).unwrap();
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let grid = phases(&(0..11).map(f64::from).collect::<Vec<_>>());
        let models = Models::fit(&ds, &params, &[2]).unwrap();
        let bands = variance_bands(&models, &grid).unwrap();
        assert_eq!(bands.len(), 2);
        let promp = ProMp::fit(&ds, &params).unwrap();
        let model = ProPrimos::fit(&ds, &params, 2).unwrap();
        // Ψ_z per step, then the mean Ψ_z μ and the variance diag(Ψ_z Σ Ψ_zᵀ), by brute force
        let phi = promp.basis().matrix(&grid);
        let n = phi.ncols();
        let sigma_primos = {
            let o = model.components();
            o * &model.alpha_distribution().cov * o.transpose()
        };
        for (band, mean, cov) in [
            (&bands[0], promp.mean().clone(), promp.covariance()),
            (
                &bands[1],
                model.weights(&model.alpha_distribution().mean).unwrap(),
                sigma_primos,
            ),
        ] {
            for k in 0..grid.len() {
                for j in 0..2 {
                    let mut row = DVector::zeros(2 * n);
                    for i in 0..n {
                        row[j * n + i] = phi[(k, i)];
                    }
                    let m = row.dot(&mean);
                    let v = (row.transpose() * &cov * &row)[0];
                    assert!((band.mean[(k, j)] - m).abs() < 1e-10);
                    assert!(
                        (band.std[(k, j)] - v.max(0.0).sqrt()).abs() < 1e-8,
                        "{k} {j}"
                    );
                }
            }
        }
        assert_eq!(bands[1].method.covariance_values(2 * n), 4);
        assert_eq!(bands[0].method.covariance_values(12), 144);
    }

    #[test]
    fn samples_are_seeded_and_their_spread_is_of_their_trajectories() {
        let ds = wave_dataset(8, 2, 40).unwrap();
        let params = FitParams::new(6, None, 1e-6).unwrap();
        let grid: Vec<f64> = (0..21).map(|k| k as f64 / 20.0).collect();
        let models = Models::fit(&ds, &params, &[3]).unwrap();
        let (env, a) = sample_methods(&models, &ds, &grid, 10, 4).unwrap();
        let (_, b) = sample_methods(&models, &ds, &grid, 10, 4).unwrap();
        assert_eq!(a, b, "the same seed, the same samples");
        assert_eq!(a.len(), 2);
        for s in &a {
            assert_eq!(s.trajectories.len(), 10);
            assert_eq!(s.spread, spread(&s.trajectories, &env));
        }
        // Pro-PriMos draws α from N(μ_α, Σ_α) with the model's own sampler
        let model = ProPrimos::fit(&ds, &params, 3).unwrap();
        let alpha = model.sample(model.alpha_distribution(), &mut Rng::new(4), 10);
        let synth = Synthesizer::new(model.basis(), &grid, 2);
        let first = synth
            .trajectory(&model.weights(&alpha[0]).unwrap())
            .unwrap();
        assert_eq!(a[1].trajectories[0], first);
    }
}
