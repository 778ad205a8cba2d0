//! The model a command starts from: a model file (SPEC §9), or a session saved by the editor
//! standing for its fit (`sample`, `predict`).

use crate::cli::CliError;
use crate::io::files::Inputs;
use crate::io::parse_model;
use crate::math::ProPrimos;

/// A model file, or a session standing for its fit (its data with its settings, or its model);
/// the file read is noted in `inputs`.
pub fn load_model(path: &std::path::Path, inputs: &Inputs) -> Result<ProPrimos, CliError> {
    let src = crate::io::files::read_source(path, inputs)?;
    if !crate::io::session::is_session(&src.bytes) {
        return Ok(parse_model(&src.file, &src.bytes)?);
    }
    Ok(
        crate::io::session::parse_session_data(&src.file, &src.bytes)?
            .fitted_model()
            .map_err(|e| {
                // the session's settings or data cannot be fitted: say which file
                crate::io::IoError::content(
                    &src.file,
                    crate::io::Location::default(),
                    crate::io::Problem::Invalid(e),
                )
            })?,
    )
}
