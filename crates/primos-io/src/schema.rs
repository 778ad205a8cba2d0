//! Walking a positioned JSON tree with errors that say which member is wrong and where.

use super::error::{IoError, Location, Problem, Result};
use super::json::{Json, Value};

/// A JSON node plus the file it came from, for error messages.
#[derive(Clone, Copy)]
pub struct Node<'a> {
    pub file: &'a str,
    pub json: &'a Json,
}

impl<'a> Node<'a> {
    pub fn new(file: &'a str, json: &'a Json) -> Self {
        Self { file, json }
    }

    pub fn location(&self) -> Location {
        Location::at(self.json.line, self.json.column)
    }

    pub fn error(&self, problem: Problem) -> IoError {
        IoError::content(self.file, self.location(), problem)
    }

    fn wrong(&self, field: &str, expected: &'static str) -> IoError {
        self.error(Problem::WrongType {
            field: field.to_string(),
            expected,
            found: self.json.kind(),
        })
    }

    /// A required member of an object.
    pub fn field(&self, key: &'static str) -> Result<Node<'a>> {
        if !matches!(self.json.value, Value::Object(_)) {
            return Err(self.wrong("the document", "an object"));
        }
        let json = self
            .json
            .get(key)
            .ok_or_else(|| self.error(Problem::MissingField(key)))?;
        Ok(Node {
            file: self.file,
            json,
        })
    }

    /// An optional member (absent or null gives `None`).
    pub fn optional(&self, key: &'static str) -> Option<Node<'a>> {
        self.json
            .get(key)
            .filter(|j| !matches!(j.value, Value::Null))
            .map(|json| Node {
                file: self.file,
                json,
            })
    }

    pub fn number(&self, field: &str) -> Result<f64> {
        match self.json.value {
            Value::Number(v) => Ok(v),
            _ => Err(self.wrong(field, "a number")),
        }
    }

    /// A whole number ≥ 0.
    pub fn count(&self, field: &str) -> Result<usize> {
        match self.json.value {
            Value::Number(v) if v >= 0.0 && v.fract() == 0.0 && v <= u32::MAX as f64 => {
                Ok(v as usize)
            }
            _ => Err(self.wrong(field, "a whole number ≥ 0")),
        }
    }

    pub fn boolean(&self, field: &str) -> Result<bool> {
        match self.json.value {
            Value::Bool(b) => Ok(b),
            _ => Err(self.wrong(field, "true or false")),
        }
    }

    pub fn string(&self, field: &str) -> Result<&'a str> {
        match &self.json.value {
            Value::String(s) => Ok(s),
            _ => Err(self.wrong(field, "a string")),
        }
    }

    pub fn array(&self, field: &str) -> Result<Vec<Node<'a>>> {
        match &self.json.value {
            Value::Array(items) => Ok(items
                .iter()
                .map(|json| Node {
                    file: self.file,
                    json,
                })
                .collect()),
            _ => Err(self.wrong(field, "an array")),
        }
    }

    pub fn numbers(&self, field: &str) -> Result<Vec<f64>> {
        self.array(field)?.iter().map(|n| n.number(field)).collect()
    }

    /// An array of exactly `len` items; `field` names it in the error ("q row", "state.used
    /// (one per demonstration)").
    pub fn array_of_len(&self, field: &str, len: usize) -> Result<Vec<Node<'a>>> {
        let items = self.array(field)?;
        self.expect_len(field, len, items.len())?;
        Ok(items)
    }

    /// An array of exactly `len` numbers.
    pub fn numbers_of_len(&self, field: &str, len: usize) -> Result<Vec<f64>> {
        let v = self.numbers(field)?;
        self.expect_len(field, len, v.len())?;
        Ok(v)
    }

    /// An error at this node unless `got` is the `expected` length.
    pub fn expect_len(&self, field: &str, expected: usize, got: usize) -> Result<()> {
        if got != expected {
            return Err(self.error(Problem::WrongLength {
                field: field.to_string(),
                expected,
                got,
            }));
        }
        Ok(())
    }

    /// A time axis (`"t"`): numbers, strictly increasing (SPEC §1); an error points at the
    /// first one that is not after the one before it.
    pub fn times(&self, field: &str) -> Result<Vec<f64>> {
        let t = self.numbers(field)?;
        if let Some(k) = primos_math::data::time::first_not_increasing(&t) {
            return Err(self.array(field)?[k].error(Problem::TimeNotIncreasing {
                previous: t[k - 1],
                value: t[k],
            }));
        }
        Ok(t)
    }

    pub fn strings(&self, field: &str) -> Result<Vec<String>> {
        self.array(field)?
            .iter()
            .map(|n| n.string(field).map(str::to_string))
            .collect()
    }

    /// A `"dofs"` list: at least one name, none empty, none twice (as a CSV header must be),
    /// each without surrounding spaces;
    /// an error points at the offending entry.
    pub fn dof_names(&self) -> Result<Vec<String>> {
        // names trimmed, as CSV header cells are
        let dofs: Vec<String> = self
            .strings("dofs")?
            .into_iter()
            .map(|n| n.trim().to_string())
            .collect();
        if dofs.is_empty() {
            return Err(self.error(Problem::NoDofs));
        }
        let items = self.array("dofs")?;
        for (i, n) in dofs.iter().enumerate() {
            if n.is_empty() {
                return Err(items[i].error(Problem::EmptyDofName { entry: i + 1 }));
            }
            if let Some(j) = dofs[..i].iter().position(|m| m == n) {
                return Err(items[i].error(Problem::DuplicateDof {
                    name: n.clone(),
                    first: j + 1,
                    second: i + 1,
                }));
            }
        }
        Ok(dofs)
    }
}

/// Parses the text and checks `"format"` and `"version"` (1 ≤ version ≤ `supported`).
pub fn document(file: &str, text: &str, format: &'static str, supported: u32) -> Result<Json> {
    let json = super::json::parse(text).map_err(|e| {
        IoError::content(
            file,
            Location::at(e.line, e.column),
            Problem::Syntax(e.problem),
        )
    })?;
    check_header(Node::new(file, &json), format, supported)?;
    Ok(json)
}

/// Checks a document node's `"format"` and `"version"` (1 ≤ version ≤ `supported`): a file's
/// root, or a document embedded in another (a session's demonstrations or model).
pub fn check_header(root: Node<'_>, format: &'static str, supported: u32) -> Result<()> {
    let found = root.field("format")?.string("format")?;
    if found != format {
        return Err(root.field("format")?.error(Problem::WrongFormat {
            found: found.to_string(),
            expected: format,
        }));
    }
    let version = root.field("version")?;
    let v = match version.json.value {
        Value::Number(v) if v >= 1.0 && v.fract() == 0.0 => v,
        Value::Number(v) => {
            return Err(version.error(Problem::BadVersion {
                found: v.to_string(),
            }));
        }
        _ => {
            return Err(version.error(Problem::BadVersion {
                found: version.json.kind().to_string(),
            }));
        }
    };
    if v > supported as f64 {
        return Err(version.error(Problem::NewerVersion {
            format,
            found: v,
            supported,
        }));
    }
    Ok(())
}

/// Reads bytes as UTF-8 text or reports the file.
pub fn text<'a>(file: &str, bytes: &'a [u8]) -> Result<&'a str> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        IoError::content(file, Location::line(line), Problem::NotUtf8)
    })
}
