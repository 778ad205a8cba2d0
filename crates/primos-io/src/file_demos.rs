//! What one file or one dataset folder gives: its demonstrations with their DoF names, before
//! the files of a dataset are matched by name (`io::demos`). Every reader returns it.

use primos_math::Demonstration;

/// Demonstrations of one file (or one dataset folder) with their DoF names.
pub struct FileDemos {
    /// The file or folder, as shown in messages.
    pub(crate) file: String,
    pub(crate) dofs: Vec<String>,
    pub(crate) demos: Vec<Demonstration>,
}

impl FileDemos {
    /// The DoF names.
    pub fn dofs(&self) -> &[String] {
        &self.dofs
    }
    /// The demonstrations.
    pub fn demos(&self) -> &[Demonstration] {
        &self.demos
    }
}
