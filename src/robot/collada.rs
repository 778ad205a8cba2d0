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
    let text = std::str::from_utf8(bytes).ok()?;
    let root = text.find("<COLLADA")?;
    let start = root + text[root..].find("<asset")?;
    let end = start + text[start..].find("</asset>")?;
    let asset_text = &text[start..end];
    let mut asset = Asset::default();
    let mut out = None;
    if let Some(u) = asset_text.find("<unit") {
        let unit_end = asset_text[u..]
            .find('>')
            .map_or(asset_text.len(), |e| u + e);
        let tag = &asset_text[u..unit_end];
        if let Some((value_at, value)) = attribute(tag, "meter") {
            if let Ok(m) = value.trim().parse::<f32>()
                && m.is_finite()
                && m > 0.0
            {
                asset.meter = m;
            }
            let at = start + u + value_at;
            let mut neutral = String::with_capacity(text.len());
            neutral.push_str(&text[..at]);
            neutral.push('1');
            neutral.push_str(&text[at + value.len()..]);
            out = Some(neutral.into_bytes());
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

/// `name="value"` in a tag: the value's offset in the tag and the value.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<(usize, &'a str)> {
    let mut from = 0;
    while let Some(i) = tag[from..].find(name) {
        let at = from + i;
        let after = tag[at + name.len()..].trim_start();
        let boundary = at == 0 || tag[..at].ends_with(char::is_whitespace);
        if boundary && let Some(rest) = after.strip_prefix('=') {
            let rest = rest.trim_start();
            let quote = rest.chars().next()?;
            if quote == '"' || quote == '\'' {
                let value_start = tag.len() - rest.len() + 1;
                let len = rest[1..].find(quote)?;
                return Some((value_start, &tag[value_start..value_start + len]));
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
