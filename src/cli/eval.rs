//! `primos eval`: the reconstruction error (NRMSE) of ProMP, PriMos and CPCA on a dataset.

use clap::Args;

use super::{CliError, DataArgs};
use crate::math::evaluation::{EvalRequest, evaluate};

#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Numbers of principal movements n_c to evaluate (comma-separated).
    /// Default: 1,2,3,5,8,10, without those above n·d.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    components: Option<Vec<usize>>,
    /// Also compute the leave-one-out NRMSE of every n_c.
    #[arg(long)]
    loo: bool,
    /// CPCA latent dimensions k to evaluate (comma-separated; needs --cpca-basis).
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        requires = "cpca_basis"
    )]
    cpca_latent: Option<Vec<usize>>,
    /// CPCA basis sizes n to evaluate (comma-separated; needs --cpca-latent). Every (k, n) pair with k ≤ d is run.
    #[arg(
        long,
        value_name = "LIST",
        value_delimiter = ',',
        requires = "cpca_latent"
    )]
    cpca_basis: Option<Vec<usize>>,
}

pub fn run(a: &EvalArgs) -> Result<(), CliError> {
    let params = a.data.params()?;
    let dataset = a.data.load()?;
    let request = EvalRequest {
        components: a.components.clone(),
        loo: a.loo,
        cpca: a.cpca_latent.clone().zip(a.cpca_basis.clone()),
    };
    let report = evaluate(&dataset, &params, &request)?;
    println!("{}", crate::io::to_json("evaluation", &report, true)?);
    Ok(())
}
