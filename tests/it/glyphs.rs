//! Every character the code draws has a glyph in the fonts the editor loads: the text of every
//! string literal in the library crates (the editor's own words and the messages of the crates
//! below it, which its message bar shows), tests excepted, against the character maps of the
//! fonts a browser loads (Ubuntu-Light and egui's icons, `launch::web::fonts`) — natively
//! egui's proportional text starts with the same two.

use std::path::{Path, PathBuf};

/// The string literals of Rust source `text` (plain, byte and raw strings, escapes left as
/// written), with the line each starts on; comments, character literals and lifetimes skipped.
fn string_literals(text: &str) -> Vec<(usize, String)> {
    let chars: Vec<char> = text.chars().collect();
    let (mut out, mut i, mut line) = (Vec::new(), 0, 1);
    let at = |i: usize| chars.get(i).copied().unwrap_or('\0');
    while i < chars.len() {
        let c = chars[i];
        if c == '\n' {
            line += 1;
        }
        if c == '/' && at(i + 1) == '/' {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
            continue;
        }
        if c == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < chars.len() {
                match (chars[i], at(i + 1)) {
                    ('/', '*') => (depth, i) = (depth + 1, i + 2),
                    ('*', '/') => (depth, i) = (depth - 1, i + 2),
                    ('\n', _) => (line, i) = (line + 1, i + 1),
                    _ => i += 1,
                }
                if depth == 0 {
                    break;
                }
            }
            continue;
        }
        // a raw string: r"…", r#"…"#, br"…"
        let raw_start = match (c, at(i + 1)) {
            ('r', '"' | '#') => Some(i + 1),
            ('b', 'r') if matches!(at(i + 2), '"' | '#') => Some(i + 2),
            _ => None,
        };
        let ident_before = i > 0 && (chars[i - 1].is_alphanumeric() || chars[i - 1] == '_');
        if let (Some(mut j), false) = (raw_start, ident_before) {
            let mut hashes = 0;
            while at(j) == '#' {
                hashes += 1;
                j += 1;
            }
            if at(j) == '"' {
                let (start, first) = (j + 1, line);
                let close: String = std::iter::once('"')
                    .chain(std::iter::repeat_n('#', hashes))
                    .collect();
                let mut k = start;
                while k < chars.len()
                    && !chars[k..]
                        .iter()
                        .take(close.len())
                        .copied()
                        .eq(close.chars())
                {
                    if chars[k] == '\n' {
                        line += 1;
                    }
                    k += 1;
                }
                out.push((first, chars[start..k.min(chars.len())].iter().collect()));
                i = k + close.len();
                continue;
            }
        }
        if c == '"' {
            let (first, mut k, mut s) = (line, i + 1, String::new());
            while k < chars.len() && chars[k] != '"' {
                if chars[k] == '\\' {
                    s.push(chars[k]);
                    k += 1;
                }
                if at(k) == '\n' {
                    line += 1;
                }
                s.push(at(k));
                k += 1;
            }
            out.push((first, s));
            i = k + 1;
            continue;
        }
        if c == '\'' {
            // a character literal ('x', '\n', '\u{2192}') or a lifetime ('a): skip both
            let end = match at(i + 1) {
                '\\' => (i + 2..chars.len().min(i + 12)).find(|&k| chars[k] == '\''),
                _ if at(i + 2) == '\'' => Some(i + 2),
                _ => None,
            };
            i = end.map_or(i + 1, |e| e + 1);
            continue;
        }
        i += 1;
    }
    out
}

/// The source of `file` up to its test module (`#[cfg(test)]` at the start of a line).
fn without_tests(text: &str) -> &str {
    match text.find("\n#[cfg(test)]") {
        Some(at) => &text[..at],
        None => text,
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_reader_finds_strings_in_code_and_not_in_comments_or_characters() {
    let found = string_literals(
        "// \"no\"\nlet a = \"one\"; /* \"no\" /* nested */ \"no\" */ let c = '\"';\n\
         let r = r#\"two \"quoted\"\"#; let l: &'a str = \"thr\\\"ee\";\nlet m = \"a\nb\";",
    );
    let texts: Vec<&str> = found.iter().map(|(_, s)| s.as_str()).collect();
    assert_eq!(texts, ["one", "two \"quoted\"", "thr\\\"ee", "a\nb"]);
    assert_eq!(
        found.iter().map(|(l, _)| *l).collect::<Vec<_>>(),
        [2, 3, 3, 4]
    );
}

#[test]
fn every_character_the_code_draws_is_in_the_fonts_the_editor_loads() {
    let fonts = [
        epaint_default_fonts::UBUNTU_LIGHT,
        epaint_default_fonts::EGUI_ICONS,
    ];
    let faces: Vec<ttf_parser::Face> = fonts
        .iter()
        .map(|bytes| ttf_parser::Face::parse(bytes, 0).expect("a font egui ships"))
        .collect();
    let drawn = |c: char| faces.iter().any(|f| f.glyph_index(c).is_some());
    // the check can fail: a character Ubuntu-Light lacks
    assert!(drawn('α') && drawn('…') && drawn('±') && !drawn('→'));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(&root.join("crates"), &mut files);
    files.sort();
    let mut missing = Vec::new();
    let mut scanned = 0;
    for file in files
        .iter()
        .filter(|f| f.components().any(|c| c.as_os_str() == "src"))
    {
        let text = std::fs::read_to_string(file).unwrap();
        for (line, literal) in string_literals(without_tests(&text)) {
            scanned += 1;
            for c in literal.chars().filter(|c| !c.is_ascii() && !drawn(*c)) {
                let shown = file
                    .strip_prefix(root)
                    .unwrap_or(file)
                    .display()
                    .to_string();
                missing.push(format!(
                    "{shown}:{line}: '{c}' (U+{:04X}) in \"{literal}\"",
                    c as u32
                ));
            }
        }
    }
    assert!(scanned > 1000, "only {scanned} string literals found");
    assert!(
        missing.is_empty(),
        "characters without a glyph in Ubuntu-Light or egui's icons:\n{}",
        missing.join("\n")
    );
}
