//! Thrift's compact protocol, the encoding of a Parquet file's footer and page headers, read into
//! a tree of values and written back. The `parquet` crate reads both itself, but it keeps only
//! what it uses (it drops a column chunk's own type) and believes what they claim; primos reads
//! them again to hold a file to its claims ([`super::parquet_table`]). Every count is bounded by
//! the bytes that follow it and the nesting by [`MAX_DEPTH`], so hostile bytes cost no more
//! memory than their own size, and no deep recursion.

/// How deep structs, lists and maps may nest (a Parquet footer needs 6).
pub const MAX_DEPTH: usize = 64;

/// A value of the compact protocol.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Bool(bool),
    I8(i8),
    I16(i16),
    I32(i32),
    I64(i64),
    /// A double's bits, as written.
    Double(u64),
    Binary(Vec<u8>),
    /// A list or a set: its element type (the compact protocol's code) and elements.
    List(u8, Vec<Value>),
    /// A map: key and value types, then the pairs.
    Map(u8, u8, Vec<(Value, Value)>),
    /// A struct's fields, by id, in the order written.
    Struct(Vec<(i16, Value)>),
}

impl Value {
    /// Field `id` of a struct.
    pub fn field(&self, id: i16) -> Option<&Value> {
        match self {
            Value::Struct(fields) => fields.iter().find(|(i, _)| *i == id).map(|(_, v)| v),
            _ => None,
        }
    }

    /// Field `id` of a struct, to change it.
    pub fn field_mut(&mut self, id: i16) -> Option<&mut Value> {
        match self {
            Value::Struct(fields) => fields.iter_mut().find(|(i, _)| *i == id).map(|(_, v)| v),
            _ => None,
        }
    }

    /// A whole number (i8 to i64) as i64.
    pub fn int(&self) -> Option<i64> {
        match *self {
            Value::I8(v) => Some(v.into()),
            Value::I16(v) => Some(v.into()),
            Value::I32(v) => Some(v.into()),
            Value::I64(v) => Some(v),
            _ => None,
        }
    }

    /// The elements of a list or set.
    pub fn list(&self) -> Option<&[Value]> {
        match self {
            Value::List(_, items) => Some(items),
            _ => None,
        }
    }

    /// The elements of a list or set, to change them.
    pub fn list_mut(&mut self) -> Option<&mut Vec<Value>> {
        match self {
            Value::List(_, items) => Some(items),
            _ => None,
        }
    }

    /// The compact protocol's type code of this value (1, true, for a bool).
    fn code(&self) -> u8 {
        match self {
            Value::Bool(true) => 1,
            Value::Bool(false) => 2,
            Value::I8(_) => 3,
            Value::I16(_) => 4,
            Value::I32(_) => 5,
            Value::I64(_) => 6,
            Value::Double(_) => 7,
            Value::Binary(_) => 8,
            Value::List(..) => 9,
            Value::Map(..) => 11,
            Value::Struct(_) => 12,
        }
    }
}

/// Why bytes are not a compact-protocol struct: what and at which byte.
#[derive(Debug, Clone, PartialEq)]
pub struct ThriftError {
    pub offset: usize,
    pub why: &'static str,
}

impl std::fmt::Display for ThriftError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "byte {}: {}", self.offset, self.why)
    }
}

/// Reads one struct from the start of `bytes`: the struct and the number of bytes it took.
pub fn read_struct(bytes: &[u8]) -> Result<(Value, usize), ThriftError> {
    let mut r = Reader { bytes, at: 0 };
    let v = r.value(12, 0)?;
    Ok((v, r.at))
}

/// Writes `value` (a struct, as a footer or a page header) in the compact protocol.
pub fn write(value: &Value) -> Vec<u8> {
    let mut out = Vec::new();
    put(&mut out, value);
    out
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn fail<T>(&self, why: &'static str) -> Result<T, ThriftError> {
        Err(ThriftError {
            offset: self.at,
            why,
        })
    }

    fn byte(&mut self) -> Result<u8, ThriftError> {
        let Some(&b) = self.bytes.get(self.at) else {
            return self.fail("it ends inside a value");
        };
        self.at += 1;
        Ok(b)
    }

    fn varint(&mut self) -> Result<u64, ThriftError> {
        let mut v = 0u64;
        for shift in (0..70).step_by(7) {
            let b = self.byte()?;
            if shift == 63 && b > 1 {
                return self.fail("a number is longer than 64 bits");
            }
            v |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(v);
            }
        }
        self.fail("a number is longer than 64 bits")
    }

    fn zigzag(&mut self) -> Result<i64, ThriftError> {
        let v = self.varint()?;
        Ok((v >> 1) as i64 ^ -((v & 1) as i64))
    }

    /// A count of elements, each at least one byte: no more than the bytes left.
    fn count(&mut self, n: u64) -> Result<usize, ThriftError> {
        let left = (self.bytes.len() - self.at) as u64;
        if n > left {
            return self.fail("it counts more elements than its bytes hold");
        }
        Ok(n as usize)
    }

    fn narrow<T: TryFrom<i64>>(&mut self) -> Result<T, ThriftError> {
        let v = self.zigzag()?;
        T::try_from(v).or_else(|_| self.fail("a number is out of its type's range"))
    }

    /// An element of a list or map: a bool there is a byte of its own.
    fn element(&mut self, code: u8, depth: usize) -> Result<Value, ThriftError> {
        match code {
            1 | 2 => Ok(Value::Bool(self.byte()? == 1)),
            _ => self.value(code, depth),
        }
    }

    fn value(&mut self, code: u8, depth: usize) -> Result<Value, ThriftError> {
        Ok(match code {
            1 => Value::Bool(true),
            2 => Value::Bool(false),
            3 => Value::I8(self.byte()? as i8),
            4 => Value::I16(self.narrow()?),
            5 => Value::I32(self.narrow()?),
            6 => Value::I64(self.zigzag()?),
            7 => {
                let end = self.at + 8;
                let Some(b) = self.bytes.get(self.at..end) else {
                    return self.fail("it ends inside a value");
                };
                self.at = end;
                Value::Double(u64::from_le_bytes(b.try_into().unwrap_or_default()))
            }
            8 => {
                let n = self.varint()?;
                let n = self.count(n)?;
                let b = self.bytes[self.at..self.at + n].to_vec();
                self.at += n;
                Value::Binary(b)
            }
            9..=12 if depth >= MAX_DEPTH => return self.fail("it nests too deep"),
            9 | 10 => {
                let head = self.byte()?;
                let n = match head >> 4 {
                    15 => self.varint()?,
                    n => u64::from(n),
                };
                let (elem, n) = (head & 0x0f, self.count(n)?);
                let mut items = Vec::with_capacity(n);
                for _ in 0..n {
                    items.push(self.element(elem, depth + 1)?);
                }
                Value::List(elem, items)
            }
            11 => {
                let n = self.varint()?;
                let n = self.count(n)?;
                let types = if n > 0 { self.byte()? } else { 0 };
                let (k, v) = (types >> 4, types & 0x0f);
                let mut pairs = Vec::with_capacity(n);
                for _ in 0..n {
                    pairs.push((self.element(k, depth + 1)?, self.element(v, depth + 1)?));
                }
                Value::Map(k, v, pairs)
            }
            12 => {
                let mut fields = Vec::new();
                let mut last = 0i16;
                loop {
                    let head = self.byte()?;
                    // a field of type 0 is the end, whatever its id's nibble (as the crate reads)
                    if head & 0x0f == 0 {
                        break;
                    }
                    let id = match head >> 4 {
                        0 => self.narrow()?,
                        delta => last
                            .checked_add(i16::from(delta))
                            .map_or_else(|| self.fail("a field id is out of range"), Ok)?,
                    };
                    fields.push((id, self.value(head & 0x0f, depth + 1)?));
                    last = id;
                }
                Value::Struct(fields)
            }
            _ => return self.fail("an unknown type"),
        })
    }
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push(v as u8 | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn zigzag(out: &mut Vec<u8>, v: i64) {
    varint(out, ((v << 1) ^ (v >> 63)) as u64);
}

/// An element of a list or map: a bool there is a byte of its own.
fn put_element(out: &mut Vec<u8>, value: &Value) {
    match value {
        // as parquet's writers do (readers take 0 for false too)
        Value::Bool(b) => out.push(if *b { 1 } else { 2 }),
        v => put(out, v),
    }
}

fn put(out: &mut Vec<u8>, value: &Value) {
    match value {
        Value::Bool(_) => {} // in a field's header (a list's bools are written there)
        Value::I8(v) => out.push(*v as u8),
        Value::I16(v) => zigzag(out, (*v).into()),
        Value::I32(v) => zigzag(out, (*v).into()),
        Value::I64(v) => zigzag(out, *v),
        Value::Double(bits) => out.extend_from_slice(&bits.to_le_bytes()),
        Value::Binary(b) => {
            varint(out, b.len() as u64);
            out.extend_from_slice(b);
        }
        Value::List(elem, items) => {
            if items.len() < 15 {
                out.push(((items.len() as u8) << 4) | *elem);
            } else {
                out.push(0xf0 | *elem);
                varint(out, items.len() as u64);
            }
            for item in items {
                put_element(out, item);
            }
        }
        Value::Map(k, v, pairs) => {
            varint(out, pairs.len() as u64);
            if !pairs.is_empty() {
                out.push((*k << 4) | *v);
            }
            for (key, value) in pairs {
                put_element(out, key);
                put_element(out, value);
            }
        }
        Value::Struct(fields) => {
            let mut last = 0i16;
            for (id, v) in fields {
                let delta = i32::from(*id) - i32::from(last);
                if (1..=15).contains(&delta) {
                    out.push(((delta as u8) << 4) | v.code());
                } else {
                    out.push(v.code());
                    zigzag(out, (*id).into());
                }
                put(out, v);
                last = *id;
            }
            out.push(0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hand_written_struct_reads_and_writes_back() {
        // struct { 1: i32 -3, 3: i64 300, 4: binary "ab", 5: list<i32> [1, 2], 6: true,
        //          20: struct { 1: false }, 21: double 1.5 }
        let mut bytes = vec![0x15, 0x05, 0x26, 0xd8, 0x04, 0x18, 0x02, b'a', b'b'];
        bytes.extend([0x19, 0x25, 0x02, 0x04, 0x11, 0xec]);
        bytes.extend([0x12, 0x00, 0x17]);
        bytes.extend(1.5f64.to_le_bytes());
        bytes.push(0x00);
        let (v, used) = read_struct(&bytes).unwrap();
        assert_eq!(used, bytes.len());
        assert_eq!(v.field(1), Some(&Value::I32(-3)));
        assert_eq!(v.field(3).and_then(Value::int), Some(300));
        assert_eq!(v.field(4), Some(&Value::Binary(b"ab".to_vec())));
        assert_eq!(
            v.field(5),
            Some(&Value::List(5, vec![Value::I32(1), Value::I32(2)]))
        );
        assert_eq!(v.field(6), Some(&Value::Bool(true)));
        assert_eq!(
            v.field(20).and_then(|s| s.field(1)),
            Some(&Value::Bool(false))
        );
        assert_eq!(v.field(21), Some(&Value::Double(1.5f64.to_bits())));
        assert_eq!(write(&v), bytes);
    }

    #[test]
    fn counts_and_nesting_past_the_bytes_are_errors() {
        // a list that claims 2^31 elements in 7 bytes
        let e = read_struct(&[0x19, 0xf5, 0x80, 0x80, 0x80, 0x80, 0x08]).unwrap_err();
        assert_eq!(e.why, "it counts more elements than its bytes hold");
        let e = read_struct(&[0x18, 0xff, 0xff, 0xff, 0xff, 0x0f]).unwrap_err();
        assert_eq!(e.why, "it counts more elements than its bytes hold");
        // structs in structs, deeper than MAX_DEPTH
        let deep = vec![0x1c; 10_000];
        assert_eq!(read_struct(&deep).unwrap_err().why, "it nests too deep");
        assert_eq!(
            read_struct(&[0x15]).unwrap_err().why,
            "it ends inside a value"
        );
        assert_eq!(
            read_struct(&[0x1d, 0x00]).unwrap_err().why,
            "an unknown type"
        );
    }
}
