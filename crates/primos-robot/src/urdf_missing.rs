//! What a URDF lacks, and where. urdf-rs refuses a document without a required element or
//! attribute in serde's words, "missing field `geometry`", with no line; this finds the first
//! element that lacks it and says so in the file's own terms (SPEC §10).

/// The children and attributes each URDF element must have (urdf-rs's required fields).
const REQUIRED: &[(&str, &[&str], &[&str])] = &[
    ("link", &[], &["name"]),
    ("inertial", &["mass", "inertia"], &[]),
    ("mass", &[], &["value"]),
    ("inertia", &[], &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("limit", &[], &["velocity"]),
    ("axis", &[], &["xyz"]),
    ("color", &[], &["rgba"]),
    ("texture", &[], &["filename"]),
    ("safety_controller", &[], &["k_velocity"]),
    ("joint", &["parent", "child"], &["name", "type"]),
    ("parent", &[], &["link"]),
    ("child", &[], &["link"]),
    ("visual", &["geometry"], &[]),
    ("collision", &["geometry"], &[]),
    ("mesh", &[], &["filename"]),
    ("box", &[], &["size"]),
    ("cylinder", &[], &["radius", "length"]),
    ("capsule", &[], &["radius", "length"]),
    ("sphere", &[], &["radius"]),
    ("material", &[], &["name"]),
    ("mimic", &[], &["joint"]),
];

/// urdf-rs's `reason` in words a user can act on: for a missing field, the line of the first
/// element that lacks it ("line 7: <visual> has no <geometry>"); serde's "custom: " dropped.
pub fn explain(text: &str, reason: &str) -> String {
    let reason = reason.strip_prefix("custom: ").unwrap_or(reason);
    let Some(field) = reason
        .split_once("missing field `")
        .and_then(|(_, rest)| rest.split_once('`'))
        .map(|(field, _)| field)
    else {
        return reason.to_string();
    };
    match lacking(text, field) {
        Some(said) => said,
        None => format!("an element has no '{field}', which it must have"),
    }
}

/// The first element that must have `field` (a child element or an attribute) and lacks it.
fn lacking(text: &str, field: &str) -> Option<String> {
    let doc = roxmltree::Document::parse(text).ok()?;
    doc.descendants().filter(|n| n.is_element()).find_map(|n| {
        let tag = n.tag_name().name();
        let (_, children, attributes) = REQUIRED.iter().find(|(t, ..)| *t == tag)?;
        let line = doc.text_pos_at(n.range().start).row;
        if children.contains(&field)
            && !n
                .children()
                .any(|c| c.is_element() && c.tag_name().name() == field)
        {
            return Some(format!("line {line}: <{tag}> has no <{field}>"));
        }
        (attributes.contains(&field) && n.attribute(field).is_none())
            .then(|| format!("line {line}: <{tag}> has no {field}=\"…\""))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_field_is_found_on_its_line() {
        let urdf =
            "<robot name=\"r\">\n<link name=\"a\">\n  <visual>\n  </visual>\n</link>\n</robot>";
        assert_eq!(
            explain(urdf, "custom: missing field `geometry`"),
            "line 3: <visual> has no <geometry>"
        );
        let urdf = "<robot name=\"r\">\n<link name=\"a\"/>\n<link/>\n</robot>";
        assert_eq!(
            explain(urdf, "missing field `name`"),
            "line 3: <link> has no name=\"…\""
        );
        assert_eq!(
            explain("<robot/>", "custom: missing field `frobs`"),
            "an element has no 'frobs', which it must have"
        );
        assert_eq!(
            explain("<robot/>", "custom: unexpected end"),
            "unexpected end"
        );
    }
}
