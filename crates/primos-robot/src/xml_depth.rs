//! How deeply an XML document nests, read in one streaming pass over its bytes before any
//! parser sees it: the URDF and COLLADA parsers recurse per element, so 20 000 nested elements
//! overflow the stack and abort the process. A document deeper than [`MAX_XML_DEPTH`] is
//! refused in words instead.

/// The deepest element nesting a URDF or COLLADA file may have: real descriptions nest a few
/// dozen levels (a chain of links is flat in URDF; COLLADA scenes nest nodes per joint).
pub const MAX_XML_DEPTH: usize = 1000;

/// The line (1-based) of the first element that opens past `limit` levels, if one does.
/// Comments, processing instructions, CDATA and declarations do not nest; quoted attribute
/// values may hold `>`.
pub fn too_deep(bytes: &[u8], limit: usize) -> Option<usize> {
    let mut depth = 0usize;
    let mut line = 1usize;
    let mut i = 0;
    let n = bytes.len();
    let skip_to = |from: usize, end: &[u8]| -> usize {
        memchr::memmem::find(&bytes[from..], end).map_or(n, |k| from + k + end.len())
    };
    while i < n {
        match bytes[i] {
            b'\n' => {
                line += 1;
                i += 1;
            }
            b'<' => {
                let rest = &bytes[i + 1..];
                let end = if rest.starts_with(b"!--") {
                    skip_to(i + 4, b"-->")
                } else if rest.starts_with(b"![CDATA[") {
                    skip_to(i + 9, b"]]>")
                } else if rest.starts_with(b"?") {
                    skip_to(i + 2, b"?>")
                } else if rest.starts_with(b"!") {
                    skip_to(i + 2, b">")
                } else if rest.starts_with(b"/") {
                    depth = depth.saturating_sub(1);
                    skip_to(i + 2, b">")
                } else {
                    // an opening tag: to its '>' outside quotes; "/>" closes it at once
                    let mut j = i + 1;
                    let mut quote = None;
                    while j < n {
                        match (bytes[j], quote) {
                            (b'"' | b'\'', None) => quote = Some(bytes[j]),
                            (q, Some(open)) if q == open => quote = None,
                            (b'>', None) => break,
                            _ => {}
                        }
                        j += 1;
                    }
                    if j < n && j > i + 1 && bytes[j - 1] != b'/' {
                        depth += 1;
                        if depth > limit {
                            return Some(line);
                        }
                    }
                    j + 1
                };
                line += bytes[i..end.min(n)].iter().filter(|&&b| b == b'\n').count();
                i = end;
            }
            _ => i += 1,
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_is_counted_by_hand() {
        let doc = b"<?xml version=\"1.0\"?>\n<!-- <a><a><a> -->\n<robot name=\"x>y\">\n  <link name=\"a\"/>\n  <link><visual><geometry/></visual></link>\n</robot>\n";
        // robot, link, visual: three levels (geometry closes itself; the comment is no element)
        assert_eq!(too_deep(doc, 3), None);
        assert_eq!(too_deep(doc, 2), Some(5));
        assert_eq!(too_deep(b"<a><![CDATA[<b><c>]]></a>", 1), None);
    }

    #[test]
    fn twenty_thousand_nested_elements_are_found_without_recursion() {
        let deep = format!(
            "<robot>\n{}{}</robot>",
            "<a>".repeat(20_000),
            "</a>".repeat(20_000)
        );
        assert_eq!(too_deep(deep.as_bytes(), MAX_XML_DEPTH), Some(2));
        let flat = format!("<robot>{}</robot>", "<link name=\"l\"/>".repeat(20_000));
        assert_eq!(too_deep(flat.as_bytes(), MAX_XML_DEPTH), None);
    }
}
