//! A small JSON reader that remembers where every value starts (line and column), so that a
//! schema error can point at the offending value, not just the file. Numbers are parsed with
//! Rust's correctly rounded `f64` parser: what `serde_json` writes reads back to the same bits.

use std::fmt;

/// Deepest nesting accepted: deeper input is refused instead of exhausting the stack.
const MAX_DEPTH: usize = 256;

/// A JSON value with its 1-based position in the text.
#[derive(Debug, Clone, PartialEq)]
pub struct Json {
    pub value: Value,
    pub line: usize,
    pub column: usize,
}

/// The JSON data model; objects keep their key order.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Null,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Json>),
    Object(Vec<(String, Json)>),
}

/// A syntax error at a position.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SyntaxError {
    pub line: usize,
    pub column: usize,
    pub problem: String,
}

impl fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "line {}, column {}: {}",
            self.line, self.column, self.problem
        )
    }
}

impl Json {
    /// The type of the value in words, for error messages.
    pub fn kind(&self) -> &'static str {
        match self.value {
            Value::Null => "null",
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::String(_) => "a string",
            Value::Array(_) => "an array",
            Value::Object(_) => "an object",
        }
    }

    /// The member `key` of an object (the first one if repeated).
    pub fn get(&self, key: &str) -> Option<&Json> {
        match &self.value {
            Value::Object(members) => members.iter().find(|(k, _)| k == key).map(|(_, v)| v),
            _ => None,
        }
    }
}

/// Parses a whole document (one value, surrounded by optional white space).
pub fn parse(text: &str) -> Result<Json, SyntaxError> {
    let mut p = Parser {
        bytes: text.as_bytes(),
        text,
        pos: 0,
        line: 1,
        column: 1,
    };
    p.skip_ws();
    let v = p.value(0)?;
    p.skip_ws();
    if p.pos < p.bytes.len() {
        return Err(p.error("unexpected text after the JSON value"));
    }
    Ok(v)
}

struct Parser<'a> {
    bytes: &'a [u8],
    text: &'a str,
    pos: usize,
    line: usize,
    column: usize,
}

impl Parser<'_> {
    fn error(&self, problem: impl Into<String>) -> SyntaxError {
        SyntaxError {
            line: self.line,
            column: self.column,
            problem: problem.into(),
        }
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    fn bump(&mut self) -> Option<u8> {
        let b = self.peek()?;
        self.pos += 1;
        if b == b'\n' {
            self.line += 1;
            self.column = 1;
        } else if b & 0xC0 != 0x80 {
            // count characters, not UTF-8 continuation bytes
            self.column += 1;
        }
        Some(b)
    }

    fn skip_ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.bump();
        }
    }

    fn expect_literal(
        &mut self,
        lit: &str,
        value: Value,
        line: usize,
        column: usize,
    ) -> Result<Json, SyntaxError> {
        if self.bytes[self.pos..].starts_with(lit.as_bytes()) {
            for _ in 0..lit.len() {
                self.bump();
            }
            Ok(Json {
                value,
                line,
                column,
            })
        } else {
            Err(self.error("expected a JSON value"))
        }
    }

    fn value(&mut self, depth: usize) -> Result<Json, SyntaxError> {
        if depth > MAX_DEPTH {
            return Err(self.error(format!("nesting deeper than {MAX_DEPTH} levels")));
        }
        let (line, column) = (self.line, self.column);
        match self.peek() {
            None => Err(self.error("unexpected end of the file, expected a value")),
            Some(b'n') => self.expect_literal("null", Value::Null, line, column),
            Some(b't') => self.expect_literal("true", Value::Bool(true), line, column),
            Some(b'f') => self.expect_literal("false", Value::Bool(false), line, column),
            Some(b'"') => {
                let s = self.string()?;
                Ok(Json {
                    value: Value::String(s),
                    line,
                    column,
                })
            }
            Some(b'[') => {
                self.bump();
                let mut items = Vec::new();
                self.skip_ws();
                if self.peek() == Some(b']') {
                    self.bump();
                } else {
                    loop {
                        self.skip_ws();
                        items.push(self.value(depth + 1)?);
                        self.skip_ws();
                        match self.bump() {
                            Some(b',') => continue,
                            Some(b']') => break,
                            _ => return Err(self.error("expected ',' or ']' in an array")),
                        }
                    }
                }
                Ok(Json {
                    value: Value::Array(items),
                    line,
                    column,
                })
            }
            Some(b'{') => {
                self.bump();
                let mut members = Vec::new();
                self.skip_ws();
                if self.peek() == Some(b'}') {
                    self.bump();
                } else {
                    loop {
                        self.skip_ws();
                        if self.peek() != Some(b'"') {
                            return Err(self.error("expected a member name in double quotes"));
                        }
                        let key = self.string()?;
                        self.skip_ws();
                        if self.bump() != Some(b':') {
                            return Err(self.error("expected ':' after a member name"));
                        }
                        self.skip_ws();
                        let v = self.value(depth + 1)?;
                        members.push((key, v));
                        self.skip_ws();
                        match self.bump() {
                            Some(b',') => continue,
                            Some(b'}') => break,
                            _ => return Err(self.error("expected ',' or '}' in an object")),
                        }
                    }
                }
                Ok(Json {
                    value: Value::Object(members),
                    line,
                    column,
                })
            }
            Some(b'-' | b'0'..=b'9') => self.number(line, column),
            Some(_) => Err(self.error("expected a JSON value")),
        }
    }

    fn number(&mut self, line: usize, column: usize) -> Result<Json, SyntaxError> {
        let start = self.pos;
        if self.peek() == Some(b'-') {
            self.bump();
        }
        let digits = |p: &mut Self| {
            let s = p.pos;
            while matches!(p.peek(), Some(b'0'..=b'9')) {
                p.bump();
            }
            p.pos - s
        };
        let int_start = self.pos;
        let int_len = digits(self);
        if int_len == 0 {
            return Err(self.error("a number needs digits"));
        }
        if int_len > 1 && self.bytes[int_start] == b'0' {
            return Err(SyntaxError {
                line,
                column,
                problem: "numbers may not have leading zeros".into(),
            });
        }
        if self.peek() == Some(b'.') {
            self.bump();
            if digits(self) == 0 {
                return Err(self.error("expected digits after the decimal point"));
            }
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            self.bump();
            if matches!(self.peek(), Some(b'+' | b'-')) {
                self.bump();
            }
            if digits(self) == 0 {
                return Err(self.error("expected digits in the exponent"));
            }
        }
        let text = &self.text[start..self.pos];
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(Json {
                value: Value::Number(v),
                line,
                column,
            }),
            _ => Err(SyntaxError {
                line,
                column,
                problem: format!(
                    "the number {} is out of the range of 64-bit floats",
                    shortened(text)
                ),
            }),
        }
    }

    fn hex4(&mut self) -> Result<u32, SyntaxError> {
        let mut v = 0u32;
        for _ in 0..4 {
            let Some(b) = self.bump() else {
                return Err(self.error("unexpected end of the file in a \\u escape"));
            };
            let d = (b as char)
                .to_digit(16)
                .ok_or_else(|| self.error("bad hex digit in a \\u escape"))?;
            v = v * 16 + d;
        }
        Ok(v)
    }

    fn string(&mut self) -> Result<String, SyntaxError> {
        self.bump(); // opening quote
        let mut out = String::new();
        loop {
            let run_start = self.pos;
            while let Some(b) = self.peek() {
                if b == b'"' || b == b'\\' || b < 0x20 {
                    break;
                }
                self.bump();
            }
            out.push_str(&self.text[run_start..self.pos]);
            match self.bump() {
                Some(b'"') => return Ok(out),
                Some(b'\\') => {
                    let esc = self.bump();
                    match esc {
                        Some(b'"') => out.push('"'),
                        Some(b'\\') => out.push('\\'),
                        Some(b'/') => out.push('/'),
                        Some(b'b') => out.push('\u{8}'),
                        Some(b'f') => out.push('\u{c}'),
                        Some(b'n') => out.push('\n'),
                        Some(b'r') => out.push('\r'),
                        Some(b't') => out.push('\t'),
                        Some(b'u') => {
                            let hi = self.hex4()?;
                            let c = if (0xD800..0xDC00).contains(&hi) {
                                if self.bump() != Some(b'\\') || self.bump() != Some(b'u') {
                                    return Err(self.error("unpaired surrogate in a \\u escape"));
                                }
                                let lo = self.hex4()?;
                                if !(0xDC00..0xE000).contains(&lo) {
                                    return Err(self.error("unpaired surrogate in a \\u escape"));
                                }
                                char::from_u32(0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00))
                            } else {
                                char::from_u32(hi)
                            };
                            out.push(
                                c.ok_or_else(|| self.error("invalid character in a \\u escape"))?,
                            );
                        }
                        _ => return Err(self.error("unknown escape in a string")),
                    }
                }
                Some(_) => {
                    return Err(self.error("control character in a string (write it as an escape)"));
                }
                None => return Err(self.error("unexpected end of the file inside a string")),
            }
        }
    }
}

/// `text` for a message: whole when short, else its start and end around how long it is (a
/// number of a million digits is not echoed whole).
pub fn shortened(text: &str) -> String {
    let chars = text.chars().count();
    if chars <= 40 {
        return text.to_string();
    }
    let head: String = text.chars().take(20).collect();
    let tail: String = text.chars().skip(chars - 8).collect();
    format!("{head}…{tail} ({chars} characters)")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_giant_number_is_not_echoed_whole() {
        let text = format!("[1{}]", "0".repeat(1_000_000));
        let e = parse(&text).unwrap_err();
        let said = e.problem.clone();
        assert!(said.len() < 200, "{} bytes", said.len());
        assert!(said.contains("(1000001 characters)"), "{said}");
        assert_eq!(shortened("12.5"), "12.5");
    }

    #[test]
    fn parses_values_with_positions() {
        let j = parse("{\"a\": [1, 2.5e-3, -0.0],\n \"b\": \"x\\u00e9\\n\", \"c\": null}").unwrap();
        let a = j.get("a").unwrap();
        assert_eq!((a.line, a.column), (1, 7));
        let Value::Array(items) = &a.value else {
            panic!()
        };
        assert_eq!(items[1].value, Value::Number(2.5e-3));
        assert!(matches!(items[2].value, Value::Number(z) if z == 0.0 && z.is_sign_negative()));
        let b = j.get("b").unwrap();
        assert_eq!((b.line, b.column), (2, 7));
        assert_eq!(b.value, Value::String("xé\n".into()));
        assert_eq!(j.get("c").unwrap().value, Value::Null);
    }

    #[test]
    fn errors_name_the_position() {
        let e = parse("{\"a\": [1, 2,]}").unwrap_err();
        assert_eq!((e.line, e.column), (1, 13));
        let e = parse("[1,\n  01]").unwrap_err();
        assert_eq!((e.line, e.column), (2, 3));
        assert!(parse("1e999").is_err());
        assert!(parse("\"abc").is_err());
        assert!(parse("[1] x").is_err());
        assert!(parse(&"[".repeat(10_000)).is_err());
        assert!(parse("").is_err());
    }

    #[test]
    fn float_text_round_trips_through_serde_json() {
        for x in [
            0.1,
            1.0 / 3.0,
            1e-300,
            123_456_789.123_456_78,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
        ] {
            let text = serde_json::to_string(&x).unwrap();
            let Value::Number(y) = parse(&text).unwrap().value else {
                panic!()
            };
            assert_eq!(x.to_bits(), y.to_bits(), "{text}");
        }
    }
}
