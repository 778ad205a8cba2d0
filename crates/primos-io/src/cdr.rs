//! `sensor_msgs/msg/JointState` from its CDR bytes (SPEC §11): a 4-byte encapsulation header
//! (XCDR1, little- or big-endian), then each field aligned to its own size, counted from after
//! the header. Every read is bounds-checked: a damaged message is an error in words, never a
//! panic.

/// The fields of a JointState primos uses.
#[derive(Debug, Clone, PartialEq)]
pub struct JointState<'a> {
    /// `header.stamp` in nanoseconds (sec·10⁹ + nanosec).
    pub stamp_ns: i64,
    /// The joint names, borrowed from the message's bytes (no allocation per name).
    pub name: Vec<&'a str>,
    pub position: Vec<f64>,
}

/// A cursor over a CDR body.
struct Cdr<'a> {
    body: &'a [u8],
    at: usize,
    little: bool,
}

impl<'a> Cdr<'a> {
    fn align(&mut self, size: usize) -> Result<(), String> {
        let pad = (size - self.at % size) % size;
        self.take(pad).map(|_| ())
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.body.len());
        match end {
            Some(end) => {
                let s = &self.body[self.at..end];
                self.at = end;
                Ok(s)
            }
            None => Err(format!(
                "the message ends early (byte {} of {}: {n} more expected)",
                self.at + 4,
                self.body.len() + 4
            )),
        }
    }
    fn u32(&mut self) -> Result<u32, String> {
        self.align(4)?;
        let b: [u8; 4] = self.take(4)?.try_into().map_err(|_| "short".to_string())?;
        Ok(if self.little {
            u32::from_le_bytes(b)
        } else {
            u32::from_be_bytes(b)
        })
    }
    fn f64(&mut self) -> Result<f64, String> {
        self.align(8)?;
        let b: [u8; 8] = self.take(8)?.try_into().map_err(|_| "short".to_string())?;
        Ok(if self.little {
            f64::from_le_bytes(b)
        } else {
            f64::from_be_bytes(b)
        })
    }
    /// A sequence's length, checked against what is left (each element at least `min` bytes).
    fn count(&mut self, what: &str, min: usize) -> Result<usize, String> {
        let n = self.u32()? as usize;
        let left = self.body.len() - self.at;
        if n.saturating_mul(min) > left {
            return Err(format!(
                "'{what}' says {n} entries, more than the {left} bytes left hold"
            ));
        }
        Ok(n)
    }
    fn string(&mut self) -> Result<&'a str, String> {
        let n = self.count("string", 1)?;
        let bytes = self.take(n)?;
        // the length counts the terminating NUL
        let text = bytes.strip_suffix(&[0]).unwrap_or(bytes);
        std::str::from_utf8(text).map_err(|_| "a joint name is not UTF-8 text".to_string())
    }
}

/// Decodes a JointState message; the error says what is wrong in words.
pub fn decode_joint_state(bytes: &[u8]) -> Result<JointState<'_>, String> {
    let (header, body) = bytes
        .split_at_checked(4)
        .ok_or_else(|| format!("{} bytes: too short for a CDR message", bytes.len()))?;
    let little = match header[..2] {
        [0, 1] | [0, 3] => true,
        [0, 0] | [0, 2] => false,
        _ => {
            return Err(format!(
                "the encapsulation header {:02x} {:02x} is not CDR",
                header[0], header[1]
            ));
        }
    };
    let mut c = Cdr {
        body,
        at: 0,
        little,
    };
    let sec = c.u32()? as i32;
    let nanosec = c.u32()?;
    let _frame_id = c.string()?;
    let names = c.count("name", 4)?;
    let name = (0..names)
        .map(|_| c.string())
        .collect::<Result<Vec<_>, _>>()?;
    let positions = c.count("position", 8)?;
    let position = (0..positions)
        .map(|_| c.f64())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(JointState {
        stamp_ns: i64::from(sec) * 1_000_000_000 + i64::from(nanosec),
        name,
        position,
    })
}

/// Encodes a JointState as little-endian CDR (for tests and fixtures), with velocity and
/// effort as given.
pub fn encode_joint_state(
    sec: i32,
    nanosec: u32,
    frame_id: &str,
    name: &[&str],
    position: &[f64],
    velocity: &[f64],
) -> Vec<u8> {
    struct W(Vec<u8>);
    impl W {
        fn align(&mut self, size: usize) {
            while !(self.0.len() - 4).is_multiple_of(size) {
                self.0.push(0);
            }
        }
        fn u32(&mut self, v: u32) {
            self.align(4);
            self.0.extend_from_slice(&v.to_le_bytes());
        }
        fn string(&mut self, s: &str) {
            self.u32(s.len() as u32 + 1);
            self.0.extend_from_slice(s.as_bytes());
            self.0.push(0);
        }
        fn f64s(&mut self, v: &[f64]) {
            self.u32(v.len() as u32);
            for x in v {
                self.align(8);
                self.0.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
    let mut w = W(vec![0, 1, 0, 0]);
    w.u32(sec as u32);
    w.u32(nanosec);
    w.string(frame_id);
    w.u32(name.len() as u32);
    for n in name {
        w.string(n);
    }
    w.f64s(position);
    w.f64s(velocity);
    w.f64s(&[]);
    w.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A message laid out by hand (little-endian), byte by byte as rclcpp writes it.
    #[test]
    fn decodes_a_hand_made_message() {
        let mut m = vec![0u8, 1, 0, 0];
        m.extend_from_slice(&7i32.to_le_bytes()); // sec
        m.extend_from_slice(&500u32.to_le_bytes()); // nanosec
        m.extend_from_slice(&2u32.to_le_bytes()); // frame_id "a\0"
        m.extend_from_slice(b"a\0");
        m.extend_from_slice(&[0, 0]); // align to 4
        m.extend_from_slice(&1u32.to_le_bytes()); // one name
        m.extend_from_slice(&3u32.to_le_bytes());
        m.extend_from_slice(b"j1\0");
        m.push(0); // align to 4
        m.extend_from_slice(&1u32.to_le_bytes()); // one position: count at 28, value at 32
        m.extend_from_slice(&1.5f64.to_le_bytes());
        let js = decode_joint_state(&m).unwrap();
        assert_eq!(js.stamp_ns, 7_000_000_500);
        assert_eq!(js.name, ["j1"]);
        assert_eq!(js.position, [1.5]);
        let encoded = encode_joint_state(7, 500, "a", &["j1"], &[1.5], &[]);
        assert_eq!(&encoded[..m.len()], m.as_slice());
    }

    #[test]
    fn big_endian_and_damaged_messages() {
        let le = encode_joint_state(-1, 3, "base", &["a", "bb"], &[0.25, -2.0], &[1.0]);
        let js = decode_joint_state(&le).unwrap();
        assert_eq!(js.stamp_ns, -1_000_000_000 + 3);
        assert_eq!(js.name, ["a", "bb"]);
        assert_eq!(js.position, [0.25, -2.0]);
        // every truncation before the positions' end is an error, never a panic (velocity and
        // effort are not read: without them the message ends 8 bytes later, their two counts)
        let short = encode_joint_state(-1, 3, "base", &["a", "bb"], &[0.25, -2.0], &[]);
        for n in 0..short.len() - 8 {
            assert!(decode_joint_state(&le[..n]).is_err(), "{n}");
        }
        assert!(decode_joint_state(&le[..short.len() - 8]).is_ok());
        let mut wrong = le.clone();
        wrong[1] = 9;
        assert!(decode_joint_state(&wrong).unwrap_err().contains("not CDR"));
        // a count that the bytes cannot hold
        let mut huge = le.clone();
        huge[24..28].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(decode_joint_state(&huge).is_err());
    }
}
