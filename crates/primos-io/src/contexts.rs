//! `contexts.csv` (SPEC §13): a `demo` column with each demonstration's name, then numeric
//! columns, one row per demonstration; `,` `;` or tab as delimiter, `#` comment lines. Every
//! problem names the file and line (and column).

use nalgebra::DMatrix;

use super::error::{IoError, Location, Problem, Result, name_list};

/// The file name of the contexts beside a dataset.
pub const CONTEXTS_FILE: &str = "contexts.csv";

/// A contexts file: its numeric columns and a row per demonstration name.
#[derive(Debug, Clone, PartialEq)]
pub struct Contexts {
    pub file: String,
    pub columns: Vec<String>,
    /// (demonstration, values, line) in file order.
    pub rows: Vec<(String, Vec<f64>, usize)>,
}

fn bad(file: &str, location: Location, why: String) -> IoError {
    IoError::content(file, location, Problem::Table(why))
}

/// Parses a contexts file.
pub fn parse_contexts(file: &str, bytes: &[u8]) -> Result<Contexts> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let text = std::str::from_utf8(bytes)
        .map_err(|_| IoError::content(file, Location::default(), Problem::NotUtf8))?;
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header)) = lines.next() else {
        return Err(IoError::content(file, Location::default(), Problem::Empty));
    };
    let delimiter = [',', ';', '\t']
        .into_iter()
        .max_by_key(|d| header.matches(*d).count())
        .filter(|d| header.contains(*d))
        .unwrap_or(',');
    let names: Vec<String> = header
        .split(delimiter)
        .map(|s| s.trim().to_string())
        .collect();
    let Some(demo_col) = names.iter().position(|n| n.eq_ignore_ascii_case("demo")) else {
        return Err(bad(
            file,
            Location::line(header_line),
            format!(
                "a contexts file needs a 'demo' column with each demonstration's name (the columns: {})",
                name_list(names.iter().map(String::as_str))
            ),
        ));
    };
    let columns: Vec<String> = names
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != demo_col)
        .map(|(_, n)| n.clone())
        .collect();
    if columns.is_empty() {
        return Err(bad(
            file,
            Location::line(header_line),
            "no context column beside 'demo'".into(),
        ));
    }
    // a column is named once, by a name: a model's --context names them
    let mut named = std::collections::HashSet::new();
    for (i, n) in names.iter().enumerate() {
        let why = match n.as_str() {
            "" => "has no name",
            _ if !named.insert(n.as_str()) => "has the name of a column before it",
            _ => continue,
        };
        return Err(bad(
            file,
            Location::at(header_line, i + 1),
            format!("column {} ('{n}') {why}: name every column once", i + 1),
        ));
    }
    let mut rows: Vec<(String, Vec<f64>, usize)> = Vec::new();
    // the line each demonstration's row is on: a row given twice found at once
    let mut lines_of: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for (line, l) in lines {
        let cells: Vec<&str> = l.split(delimiter).map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(IoError::content(
                file,
                Location::line(line),
                Problem::Ragged {
                    expected: names.len(),
                    got: cells.len(),
                },
            ));
        }
        let demo = cells[demo_col].to_string();
        if let Some(first) = lines_of.insert(demo.clone(), line) {
            return Err(bad(
                file,
                Location::line(line),
                format!("demonstration '{demo}' has a row already (line {first})"),
            ));
        }
        let mut values = Vec::with_capacity(columns.len());
        for (i, cell) in cells.iter().enumerate().filter(|(i, _)| *i != demo_col) {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(v),
                _ => {
                    return Err(IoError::content(
                        file,
                        Location::at(line, i + 1),
                        Problem::NotANumber {
                            cell: cell.chars().take(40).collect(),
                            column_name: names[i].clone(),
                        },
                    ));
                }
            }
        }
        rows.push((demo, values, line));
    }
    Ok(Contexts {
        file: file.to_string(),
        columns,
        rows,
    })
}

impl Contexts {
    /// The contexts of `demos` (by name, in that order), the columns `keep` (all when `None`,
    /// else in the order given): the column names and an m × q matrix. A demonstration without a
    /// row, or a column the file lacks, is an error.
    pub fn for_demos(
        &self,
        demos: &[&str],
        keep: Option<&[String]>,
    ) -> Result<(Vec<String>, DMatrix<f64>)> {
        if let Some(names) = keep {
            let mut seen = std::collections::HashSet::new();
            if let Some(twice) = names.iter().find(|n| !seen.insert(n.as_str())) {
                return Err(bad(
                    &self.file,
                    Location::default(),
                    format!("--context-columns names '{twice}' twice"),
                ));
            }
        }
        let cols: Vec<usize> = match keep {
            None => (0..self.columns.len()).collect(),
            Some(names) => names
                .iter()
                .map(|n| {
                    self.columns.iter().position(|c| c == n).ok_or_else(|| {
                        bad(
                            &self.file,
                            Location::default(),
                            format!(
                                "--context-columns names '{n}', which is not a column here (the columns: {})",
                                name_list(self.columns.iter().map(String::as_str))
                            ),
                        )
                    })
                })
                .collect::<Result<_>>()?,
        };
        let by_name: std::collections::HashMap<&str, &Vec<f64>> =
            self.rows.iter().map(|r| (r.0.as_str(), &r.1)).collect();
        let mut m = DMatrix::zeros(demos.len(), cols.len());
        for (i, d) in demos.iter().enumerate() {
            let Some(row) = by_name.get(d) else {
                return Err(bad(
                    &self.file,
                    Location::default(),
                    format!("demonstration '{d}' has no row (its name in the 'demo' column)"),
                ));
            };
            for (k, &j) in cols.iter().enumerate() {
                m[(i, k)] = row[j];
            }
        }
        Ok((cols.iter().map(|&j| self.columns[j].clone()).collect(), m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_named_once_and_kept_once() {
        for (header, words) in [
            ("demo,x,,z", "column 3 ('') has no name"),
            (
                "demo,x,y,x",
                "column 4 ('x') has the name of a column before it",
            ),
        ] {
            let text = format!("{header}\na,1,2,3\n");
            let e = parse_contexts("c.csv", text.as_bytes())
                .unwrap_err()
                .to_string();
            assert!(e.contains(words) && e.contains("c.csv"), "{e}");
        }
        let c = parse_contexts("c.csv", b"demo,x,y\na,1,2\n").unwrap();
        let e = c
            .for_demos(&["a"], Some(&["x".into(), "x".into()]))
            .unwrap_err();
        assert!(e.to_string().contains("names 'x' twice"), "{e}");
    }

    #[test]
    fn many_rows_are_checked_for_repeats_in_linear_time() {
        let mut text = String::from("demo,x\n");
        for i in 0..200_000 {
            text.push_str(&format!("d{i},{i}\n"));
        }
        let c = parse_contexts("c.csv", text.as_bytes()).unwrap();
        assert_eq!(c.rows.len(), 200_000);
        text.push_str("d7,1\n");
        let e = parse_contexts("c.csv", text.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(e.contains("'d7' has a row already (line 9)"), "{e}");
    }

    #[test]
    fn rows_are_read_by_name_and_columns_kept_in_the_order_asked() {
        let text = "# targets\ndemo;c0;c1\nb;1.5;-2\na;0.25;3\n";
        let c = parse_contexts("contexts.csv", text.as_bytes()).unwrap();
        assert_eq!(c.columns, ["c0", "c1"]);
        let (names, m) = c.for_demos(&["a", "b"], None).unwrap();
        assert_eq!(names, ["c0", "c1"]);
        assert_eq!(m, DMatrix::from_row_slice(2, 2, &[0.25, 3.0, 1.5, -2.0]));
        let (names, m) = c.for_demos(&["b"], Some(&["c1".to_string()])).unwrap();
        assert_eq!((names, m[(0, 0)]), (vec!["c1".to_string()], -2.0));
    }

    #[test]
    fn bad_contexts_name_the_file_line_and_column() {
        let cases = [
            (
                "demo,c0\na,1\nb,x\n",
                "contexts.csv: line 3, column 2",
                "'x'",
            ),
            (
                "name,c0\na,1\n",
                "contexts.csv: line 1",
                "needs a 'demo' column",
            ),
            (
                "demo,c0\na,1\na,2\n",
                "contexts.csv: line 3",
                "has a row already (line 2)",
            ),
            ("demo,c0\na,1,2\n", "contexts.csv: line 2", ""),
        ];
        for (text, at, words) in cases {
            let e = parse_contexts("contexts.csv", text.as_bytes())
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(at) && e.contains(words), "{e}");
        }
        let c = parse_contexts("contexts.csv", b"demo,c0\na,1\n").unwrap();
        let e = c.for_demos(&["a", "z"], None).unwrap_err().to_string();
        assert!(e.contains("'z' has no row"), "{e}");
        let e = c
            .for_demos(&["a"], Some(&["c9".to_string()]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'c9', which is not a column here (the columns: c0)"),
            "{e}"
        );
    }
}
