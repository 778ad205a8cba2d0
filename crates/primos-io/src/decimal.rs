//! Decimal numbers as text files write them, parsed from their bytes: exactly what
//! `f64::from_str` gives, bit for bit, and about twice as fast on the numbers recordings hold.
//!
//! `fast-float2` (the Eisel–Lemire algorithm with eight digits read at a time) parses the
//! bytes without a UTF-8 check first. Whatever it refuses goes to `f64::from_str` itself, so
//! the set of cells taken is the standard parser's (the tests below hold the two to the same
//! answers and the same bits).

/// `f64::from_str` of `cell` (its bytes): `None` where that refuses it (an empty cell, a
/// stray space, bytes that are not UTF-8). `inf` and `NaN` are numbers here as there.
#[inline]
pub fn parse_f64(cell: &[u8]) -> Option<f64> {
    match fast_float2::parse::<f64, _>(cell) {
        Ok(v) => Some(v),
        Err(_) => std::str::from_utf8(cell).ok()?.parse().ok(),
    }
}

/// The number at the start of `bytes` and how many bytes it takes, `None` where none starts
/// there. Where those bytes are all of a cell it is [`parse_f64`] of the cell (the CSV reader's
/// fast path checks that a delimiter or the line's end follows; anything else it reads again
/// cell by cell).
#[inline]
pub fn parse_f64_prefix(bytes: &[u8]) -> Option<(f64, usize)> {
    fast_float2::parse_partial::<f64, _>(bytes).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use primos_math::rng::Rng;

    fn same(text: &str) {
        let ours = parse_f64(text.as_bytes()).map(f64::to_bits);
        let std = text.parse::<f64>().ok().map(f64::to_bits);
        assert_eq!(ours, std, "{text:?}");
    }

    #[test]
    fn hand_cases_agree_with_from_str() {
        for t in [
            "0",
            "-0",
            "+0",
            "1",
            "-1",
            "1.",
            ".5",
            "-.5",
            "+.5",
            ".",
            "-",
            "+",
            "",
            "e5",
            "1e",
            "1e+",
            "1e-",
            "1e5",
            "1E5",
            "1e+05",
            "1e-07",
            "-4.73259206e-07",
            "0.000232877537",
            "-0.0527190663",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "9007199254740992",
            "9007199254740993",
            "0.30000000000000004",
            "123456789012345678901234567890",
            "1.7976931348623157e308",
            "1e309",
            "5e-324",
            "1e-400",
            "inf",
            "-inf",
            "NaN",
            "infinity",
            " 1",
            "1 ",
            "1,5",
            "1.5.5",
            "1e5e5",
            "0x10",
            "1_000",
            "١",
            "0e99999999",
            "00000000000000000000000001",
            "0.00000000000000000000000001",
        ] {
            same(t);
        }
        assert_eq!(
            parse_f64(b"-0").map(f64::to_bits),
            Some((-0.0f64).to_bits())
        );
        assert_eq!(parse_f64(b"1\xff"), None);
    }

    #[test]
    fn random_numbers_in_every_form_parse_to_from_str_bits() {
        let mut rng = Rng::new(11);
        for _ in 0..200_000 {
            let bits = rng.next_u64();
            let v = match bits % 3 {
                // any finite f64
                0 => f64::from_bits(rng.next_u64()),
                // recorded data: a few digits at a moderate scale
                1 => {
                    (rng.next_u64() % 10_000_000_000) as f64
                        * 10f64.powi((bits >> 8) as i32 % 12 - 9)
                }
                _ => rng.normal() * 10f64.powi((bits >> 8) as i32 % 30 - 15),
            };
            if !v.is_finite() {
                continue;
            }
            for text in [
                format!("{v}"),
                format!("{v:e}"),
                format!("{v:E}"),
                format!("{v:.9}"),
                format!("{v:.3e}"),
                format!("{v:.20}"),
            ] {
                same(&text);
            }
        }
    }

    #[test]
    fn a_prefix_taken_whole_is_the_cell_parsed() {
        let alphabet: &[u8] = b"0123456789.eE+-0019 ,;\tinfaNy";
        let mut rng = Rng::new(9);
        for case in 0..200_000 {
            let len = 1 + case % 16;
            let text: Vec<u8> = (0..len)
                .map(|_| alphabet[(rng.next_u64() % alphabet.len() as u64) as usize])
                .collect();
            let Some((v, used)) = parse_f64_prefix(&text) else {
                continue;
            };
            assert!(used > 0 && used <= text.len());
            // a prefix ends where no number can go on: at a delimiter, or at the end
            if used == text.len() || b",;\t".contains(&text[used]) {
                let cell = std::str::from_utf8(&text[..used]).unwrap();
                assert_eq!(
                    Some(v.to_bits()),
                    cell.parse::<f64>().ok().map(f64::to_bits),
                    "{cell:?}"
                );
            }
        }
    }

    #[test]
    fn random_strings_of_number_characters_agree_with_from_str() {
        let alphabet: &[u8] = b"0123456789.eE+-0019 ";
        let mut rng = Rng::new(5);
        for case in 0..300_000 {
            let len = 1 + case % 24;
            let text: String = (0..len)
                .map(|_| alphabet[(rng.next_u64() % alphabet.len() as u64) as usize] as char)
                .collect();
            same(&text);
        }
    }
}
