//! Published results to compare an experiment with (`primos experiment --reference NAME`): the
//! parameters a method needs for an NRMSE, as the paper reports them, shipped with the project
//! (`assets/reference/`), and the same read off this experiment's Pareto fronts.

use serde::Serialize;

/// A published figure to compare with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Reference {
    /// Fig. 3(b) of the paper: PriMos and CPCA on the MoCap set (CMU subject #143).
    #[value(name = "paper-fig3b")]
    PaperFig3b,
}

/// One NRMSE of the published figure: the parameters each method needed there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    pub nrmse: f64,
    pub primos: usize,
    pub cpca: usize,
}

impl Reference {
    pub fn name(self) -> &'static str {
        match self {
            Self::PaperFig3b => "paper-fig3b",
        }
    }

    /// The figure's points, from the table shipped with the project.
    pub fn points(self) -> Vec<ReferencePoint> {
        let text = match self {
            Self::PaperFig3b => include_str!("../../assets/reference/paper_fig3b.csv"),
        };
        parse_points(text)
    }
}

/// `nrmse,primos,cpca` rows after `#` comments and the header; rows that do not read are left out
/// (the shipped tables are checked by a test).
fn parse_points(text: &str) -> Vec<ReferencePoint> {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .skip(1)
        .filter_map(|l| {
            let mut cells = l.split(',').map(str::trim);
            Some(ReferencePoint {
                nrmse: cells.next()?.parse().ok()?,
                primos: cells.next()?.parse().ok()?,
                cpca: cells.next()?.parse().ok()?,
            })
        })
        .collect()
}

/// The fewest parameters among `front` (parameters, NRMSE) that reach `nrmse` (NRMSE ≤ it);
/// `None` when none does.
pub fn needed(front: &[(usize, f64)], nrmse: f64) -> Option<usize> {
    front
        .iter()
        .filter(|(_, e)| *e <= nrmse)
        .map(|(p, _)| *p)
        .min()
}

/// One row of the comparison: the published counts and this experiment's.
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonRow {
    pub nrmse: f64,
    pub primos_reference: usize,
    pub primos: Option<usize>,
    pub cpca_reference: usize,
    pub cpca: Option<usize>,
}

/// The comparison written to experiment.json.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub reference: &'static str,
    pub rows: Vec<ComparisonRow>,
}

/// The published points next to what this experiment's fronts need for the same NRMSEs.
pub fn compare(reference: Reference, primos: &[(usize, f64)], cpca: &[(usize, f64)]) -> Comparison {
    Comparison {
        reference: reference.name(),
        rows: reference
            .points()
            .into_iter()
            .map(|p| ComparisonRow {
                nrmse: p.nrmse,
                primos_reference: p.primos,
                primos: needed(primos, p.nrmse),
                cpca_reference: p.cpca,
                cpca: needed(cpca, p.nrmse),
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_table_is_the_papers_read_off() {
        let p = Reference::PaperFig3b.points();
        let nrmse: Vec<f64> = p.iter().map(|p| p.nrmse).collect();
        assert_eq!(nrmse, [0.5, 0.3, 0.2, 0.15, 0.1, 0.09, 0.088, 0.08]);
        let primos: Vec<usize> = p.iter().map(|p| p.primos).collect();
        assert_eq!(primos, [1, 1, 3, 5, 12, 15, 16, 18]);
        let cpca: Vec<usize> = p.iter().map(|p| p.cpca).collect();
        assert_eq!(cpca, [2, 3, 16, 49, 270, 396, 432, 946]);
    }

    #[test]
    fn needed_is_the_fewest_parameters_reaching_the_error() {
        let front = [(1, 0.6), (3, 0.25), (5, 0.2), (9, 0.1)];
        assert_eq!(needed(&front, 0.5), Some(3));
        assert_eq!(needed(&front, 0.2), Some(5), "reaching means ≤");
        assert_eq!(needed(&front, 0.1), Some(9));
        assert_eq!(needed(&front, 0.09), None);
        // an unsorted list with a dominated point: still the fewest
        assert_eq!(needed(&[(9, 0.1), (4, 0.3), (2, 0.28)], 0.3), Some(2));
        let c = compare(Reference::PaperFig3b, &front, &[]);
        assert_eq!(c.rows[0].primos, Some(3));
        assert_eq!(c.rows[0].cpca, None);
        assert_eq!(c.rows[7].primos_reference, 18);
    }

    #[test]
    fn rows_that_do_not_read_are_left_out() {
        let p = parse_points("# c\nnrmse,primos,cpca\n0.5,1,2\nbad,1,2\n0.3,x\n\n0.2,3,16\n");
        assert_eq!(p.len(), 2);
        assert_eq!(
            p[1],
            ReferencePoint {
                nrmse: 0.2,
                primos: 3,
                cpca: 16
            }
        );
    }
}
