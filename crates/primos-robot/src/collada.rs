//! What a COLLADA file's `<asset>` says about its coordinates: the length of its unit in metres
//! (`<unit meter="0.001"/>`: millimetres) and which axis points up (`<up_axis>`: `Z_UP` as in
//! ROS, or `Y_UP`, `X_UP`). Meshes are brought to metres and Z up as the file says — a known
//! source of wrong robots when a viewer ignores it. The unit is applied here, exactly once: it is
//! taken out of the text before `mesh-loader` reads it (which applies it only to some scene
//! layouts, and ignores the up axis).

/// Which axis of the file points up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UpAxis {
    X,
    Y,
    #[default]
    Z,
}

/// A COLLADA file's coordinates: metres per unit, and the up axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asset {
    pub meter: f32,
    pub up: UpAxis,
}

impl Default for Asset {
    fn default() -> Self {
        Self {
            meter: 1.0,
            up: UpAxis::Z,
        }
    }
}

impl Asset {
    /// A point of the file in metres, Z up: scaled by the unit, then turned so that the file's
    /// up axis becomes Z (Y_UP: +90° about X; X_UP: −90° about Y).
    pub fn point(&self, p: [f32; 3]) -> [f32; 3] {
        self.turn(p.map(|c| c * self.meter))
    }

    /// A direction (a normal) of the file, Z up (the unit does not change directions).
    pub fn turn(&self, [x, y, z]: [f32; 3]) -> [f32; 3] {
        match self.up {
            UpAxis::Z => [x, y, z],
            UpAxis::Y => [x, -z, y],
            UpAxis::X => [-z, y, x],
        }
    }

    pub fn is_identity(&self) -> bool {
        self.meter == 1.0 && self.up == UpAxis::Z
    }
}

/// The asset of a COLLADA document, and the document with its unit set to 1 (for the loader,
/// so that the unit is applied once, here). `None` when the bytes are not COLLADA text or say
/// nothing of either.
pub fn read_asset(bytes: &[u8]) -> Option<(Asset, Vec<u8>)> {
    // the tags are ASCII: found in the bytes, whatever the text's encoding elsewhere
    let find =
        |from: usize, what: &[u8]| memchr::memmem::find(&bytes[from..], what).map(|i| from + i);
    let root = find(0, b"<COLLADA")?;
    let start = find(root, b"<asset")?;
    let end = find(start, b"</asset>")?;
    let asset_text = String::from_utf8_lossy(&bytes[start..end]);
    let mut asset = Asset::default();
    let mut out = None;
    if let Some(u) = find(start, b"<unit").filter(|&u| u < end) {
        let tag_end = find(u, b">").map_or(end, |e| e.min(end));
        if let Some((value_at, value)) = attribute(&bytes[u..tag_end], b"meter") {
            if let Some(m) = std::str::from_utf8(value)
                .ok()
                .and_then(|v| v.trim().parse::<f32>().ok())
                .filter(|m| m.is_finite() && *m > 0.0)
            {
                asset.meter = m;
            }
            let at = u + value_at;
            let mut neutral = Vec::with_capacity(bytes.len());
            neutral.extend_from_slice(&bytes[..at]);
            neutral.push(b'1');
            neutral.extend_from_slice(&bytes[at + value.len()..]);
            out = Some(neutral);
        }
    }
    if let Some(a) = asset_text.find("<up_axis>") {
        let rest = &asset_text[a + "<up_axis>".len()..];
        let value = rest.split('<').next().unwrap_or("").trim();
        asset.up = match value {
            "X_UP" => UpAxis::X,
            "Y_UP" => UpAxis::Y,
            _ => UpAxis::Z,
        };
    }
    Some((asset, out.unwrap_or_else(|| bytes.to_vec())))
}

/// The first `count="N"` of a COLLADA document (a `<float_array>`'s numbers, a `<triangles>`'
/// or an `<accessor>`'s elements) that its own bytes could not hold — each element takes at
/// least one byte — with its line: a loader would allocate for it (a 858-byte file claiming
/// 4·10⁹ floats) before finding out.
pub fn count_past_the_file(bytes: &[u8]) -> Option<(usize, u64)> {
    let mut from = 0;
    while let Some(i) = memchr::memmem::find(&bytes[from..], b"count") {
        let at = from + i;
        from = at + 5;
        let mut k = from;
        while bytes
            .get(k)
            .is_some_and(|b| b.is_ascii_whitespace() || *b == b'=' || *b == b'"' || *b == b'\'')
        {
            k += 1;
        }
        let digits = bytes[k..].iter().take_while(|b| b.is_ascii_digit()).count();
        if digits == 0 || !bytes[from..k].contains(&b'=') {
            continue;
        }
        let count = std::str::from_utf8(&bytes[k..k + digits])
            .ok()
            .and_then(|d| d.parse::<u64>().ok())
            .unwrap_or(u64::MAX);
        if count > bytes.len() as u64 {
            return Some((line_at(bytes, at), count));
        }
    }
    primitive_past_the_file(bytes)
}

/// The line of byte `at`.
fn line_at(bytes: &[u8], at: usize) -> usize {
    1 + memchr::memchr_iter(b'\n', &bytes[..at]).count()
}

/// The first primitive (`<triangles>`, `<lines>`, …) whose indices its file could not hold: its
/// `count` primitives × their vertices × its inputs' stride (the largest `offset` + 1) indices,
/// each at least a byte. A loader sets memory aside for them (a 787-byte file whose one input
/// says `offset="1161710376"` asked for 14 GB: found by the fuzz target `mesh`).
fn primitive_past_the_file(bytes: &[u8]) -> Option<(usize, u64)> {
    const PRIMITIVES: [(&[u8], u64); 7] = [
        (b"triangles", 3),
        (b"lines", 2),
        (b"polylist", 1),
        (b"polygons", 1),
        (b"trifans", 1),
        (b"tristrips", 1),
        (b"linestrips", 1),
    ];
    let number = |v: &[u8]| {
        std::str::from_utf8(v)
            .ok()
            .and_then(|d| d.trim().parse::<u64>().ok())
    };
    for (name, vertices) in PRIMITIVES {
        let open = [b"<".as_slice(), name].concat();
        let close = [b"</".as_slice(), name].concat();
        let mut from = 0;
        while let Some(i) = memchr::memmem::find(&bytes[from..], &open) {
            let at = from + i;
            from = at + open.len();
            let tag_end = memchr::memchr(b'>', &bytes[at..]).map_or(bytes.len(), |e| at + e);
            let count = attribute(&bytes[at..tag_end], b"count").and_then(|(_, v)| number(v));
            let end = memchr::memmem::find(&bytes[at..], &close)
                .map_or(bytes.len(), |e| at + e)
                .max(tag_end);
            let mut largest = 0u64;
            let mut k = tag_end;
            while let Some(j) = memchr::memmem::find(&bytes[k..end], b"<input") {
                let input = k + j;
                let input_end = memchr::memchr(b'>', &bytes[input..end]).map_or(end, |e| input + e);
                if let Some(offset) = attribute(&bytes[input..input_end], b"offset")
                    .map(|(_, v)| number(v).unwrap_or(u64::MAX))
                {
                    largest = largest.max(offset);
                }
                k = input_end.max(input + 1);
            }
            let need = count
                .unwrap_or(0)
                .saturating_mul(vertices)
                .saturating_mul(largest.saturating_add(1));
            if need > bytes.len() as u64 {
                return Some((line_at(bytes, at), need));
            }
        }
    }
    None
}

/// `name="value"` in a tag's bytes: the value's offset in the tag and the value.
fn attribute<'a>(tag: &'a [u8], name: &[u8]) -> Option<(usize, &'a [u8])> {
    let mut from = 0;
    while let Some(i) = memchr::memmem::find(&tag[from..], name) {
        let at = from + i;
        let boundary = at == 0 || tag[at - 1].is_ascii_whitespace();
        let mut k = at + name.len();
        let skip = |k: &mut usize| {
            while tag.get(*k).is_some_and(u8::is_ascii_whitespace) {
                *k += 1;
            }
        };
        skip(&mut k);
        if boundary && tag.get(k) == Some(&b'=') {
            k += 1;
            skip(&mut k);
            if let Some(&quote) = tag.get(k).filter(|q| **q == b'"' || **q == b'\'') {
                let start = k + 1;
                let len = memchr::memchr(quote, &tag[start..])?;
                return Some((start, &tag[start..start + len]));
            }
        }
        from = at + name.len();
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_the_file_cannot_hold_is_found_with_its_line() {
        let doc = b"<COLLADA>\n<float_array id='p' count=\"9\">0 0 0 1 0 0 0 1 0</float_array>\n\
                    <triangles count=\"4000000000\"><vcount>3</vcount></triangles></COLLADA>";
        assert_eq!(count_past_the_file(doc), Some((3, 4_000_000_000)));
        let fine = b"<COLLADA><float_array count='9'>0 0 0 1 0 0 0 1 0</float_array><vcount>3</vcount></COLLADA>";
        assert_eq!(count_past_the_file(fine), None);
        let huge = b"<COLLADA><accessor count=\"99999999999999999999999\"/></COLLADA>";
        assert_eq!(count_past_the_file(huge), Some((1, u64::MAX)));
        // an input's offset multiplies the indices a primitive needs (the fuzz target's 14 GB)
        let offset = b"<COLLADA>\n<triangles count=\"1\"><input semantic=\"VERTEX\" \
                       offset=\"1161710376\"/><p>0 1 2</p></triangles></COLLADA>";
        assert_eq!(count_past_the_file(offset), Some((2, 3 * 1_161_710_377)));
        let two_inputs = b"<COLLADA><triangles count='2'><input semantic='VERTEX' offset='0'/>\
                           <input semantic='NORMAL' offset='1'/><p>0 0 1 1 2 2 0 0 2 2 3 3</p>\
                           </triangles></COLLADA>";
        assert_eq!(count_past_the_file(two_inputs), None);
    }

    #[test]
    fn units_and_up_axes_are_read_and_the_unit_taken_out() {
        let doc = r#"<?xml version="1.0"?><COLLADA version="1.4.1"><asset>
            <unit name="millimeter" meter = '0.001'/><up_axis> Y_UP </up_axis></asset>
            <library_geometries/></COLLADA>"#;
        let (asset, neutral) = read_asset(doc.as_bytes()).unwrap();
        assert_eq!(
            asset,
            Asset {
                meter: 0.001,
                up: UpAxis::Y
            }
        );
        let neutral = String::from_utf8(neutral).unwrap();
        assert!(neutral.contains("meter = '1'/>"), "{neutral}");
        assert_eq!(neutral.len(), doc.len() - 4);
        // nothing said: metres, Z up, the text as it is
        let plain = "<COLLADA><asset><created>x</created></asset></COLLADA>";
        let (asset, same) = read_asset(plain.as_bytes()).unwrap();
        assert!(asset.is_identity());
        assert_eq!(same, plain.as_bytes());
        assert!(read_asset(b"solid stl").is_none());
        // not UTF-8 elsewhere (a Latin-1 author): the asset is still read and neutralised
        let mut latin =
            b"<COLLADA><asset><contributor><author>Jos\xe9</author></contributor>".to_vec();
        latin.extend_from_slice(b"<unit meter=\"0.01\"/></asset></COLLADA>");
        let (asset, neutral) = read_asset(&latin).unwrap();
        assert_eq!(asset.meter, 0.01);
        assert!(memchr::memmem::find(&neutral, b"meter=\"1\"").is_some());
    }

    #[test]
    fn the_up_axis_becomes_z() {
        // the file's up direction ends up along +Z, and the turn is a rotation (det +1)
        for (up, file_up) in [(UpAxis::Y, [0.0, 1.0, 0.0]), (UpAxis::X, [1.0, 0.0, 0.0])] {
            let a = Asset { meter: 1.0, up };
            assert_eq!(a.turn(file_up), [0.0, 0.0, 1.0]);
            let m = [
                a.turn([1.0, 0.0, 0.0]),
                a.turn([0.0, 1.0, 0.0]),
                a.turn([0.0, 0.0, 1.0]),
            ];
            let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
            assert_eq!(det, 1.0);
        }
        let mm = Asset {
            meter: 0.001,
            up: UpAxis::Z,
        };
        assert_eq!(mm.point([1000.0, 0.0, 2000.0]), [1.0, 0.0, 2.0]);
    }
}
