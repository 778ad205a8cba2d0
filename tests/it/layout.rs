//! The tree's shape, checked from the repository itself: no import cycle between the files of
//! any crate (between crates the compiler forbids them), and `docs/ARCHITECTURE.md` naming every
//! command, editor panel, fuzz target and integration-test module there is.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn repository() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The `src` folders of the workspace: the root package's and every crate's.
fn source_folders() -> Vec<PathBuf> {
    let root = repository();
    let mut folders = vec![root.join("src")];
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root.join("crates"))
        .expect("crates/ is there")
        .map(|e| e.expect("an entry of crates/").path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    crates.sort();
    folders.extend(crates);
    folders
}

/// Every `.rs` file under `dir`, by its module path (`lib.rs`, `main.rs` and `mod.rs` name their
/// folder's module).
fn modules(dir: &Path) -> BTreeMap<Vec<String>, PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).expect("a source folder") {
            let p = e.expect("an entry").path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(dir, &mut files);
    files
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(dir)
                .expect("below the folder")
                .with_extension("");
            let mut parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if matches!(
                parts.last().map(String::as_str),
                Some("lib" | "main" | "mod")
            ) {
                parts.pop();
            }
            (parts, p)
        })
        .collect()
}

/// The text of a file without comments and without the `#[cfg(test)]` modules (names their
/// tests use are not the file's imports).
fn production_text(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i].trim_start();
        if line.starts_with("#[cfg(test)]") {
            let next = lines[i + 1..].iter().position(|l| !l.trim().is_empty());
            if let Some(j) = next.map(|j| i + 1 + j)
                && is_inline_module(lines[j])
            {
                let mut depth = 0i64;
                let mut k = j;
                loop {
                    depth += lines[k].matches('{').count() as i64;
                    depth -= lines[k].matches('}').count() as i64;
                    if depth <= 0 || k + 1 == lines.len() {
                        break;
                    }
                    k += 1;
                }
                i = k + 1;
                continue;
            }
        }
        out.push(lines[i].split("//").next().unwrap_or(""));
        i += 1;
    }
    out.join("\n")
}

fn is_inline_module(line: &str) -> bool {
    let words: Vec<&str> = line.split_whitespace().collect();
    let at = words.iter().position(|w| *w == "mod");
    at.is_some_and(|at| words.get(at + 2).is_some_and(|w| w.starts_with('{')))
}

/// The module paths a file's text names: `crate::…`, `super::…`, `self::…` (each as far as it
/// goes), and every item of a `use …::{a, b::c}` group.
fn named_paths(text: &str) -> Vec<Vec<String>> {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    let mut paths = Vec::new();
    let bytes: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < bytes.len() {
        let starts = ["crate::", "super::", "self::"]
            .iter()
            .find(|s| text_at(&bytes, i).starts_with(**s))
            .filter(|_| i == 0 || !ident(bytes[i - 1]));
        if starts.is_none() {
            i += 1;
            continue;
        }
        let mut parts = Vec::new();
        let mut j = i;
        loop {
            let start = j;
            while j < bytes.len() && ident(bytes[j]) {
                j += 1;
            }
            if j == start {
                break;
            }
            parts.push(bytes[start..j].iter().collect::<String>());
            if text_at(&bytes, j).starts_with("::") {
                j += 2;
            } else {
                break;
            }
        }
        // a use group: every item is a path of its own
        if text_at(&bytes, j).starts_with('{') {
            let mut depth = 0;
            let mut k = j;
            while k < bytes.len() {
                match bytes[k] {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    _ => {}
                }
                k += 1;
            }
            let inner: String = bytes[j + 1..k.min(bytes.len())].iter().collect();
            for item in top_level_items(&inner) {
                let first = item.split(" as ").next().unwrap_or("").trim();
                let head: Vec<String> = first
                    .split("::")
                    .take_while(|p| !p.starts_with('{') && !p.is_empty())
                    .map(|p| p.trim().to_string())
                    .collect();
                if !head.is_empty() && head[0] != "self" {
                    let mut p = parts.clone();
                    p.extend(head);
                    paths.push(p);
                }
            }
        }
        // `crate::a` names a; a bare `super::{…}` names only its group's items
        if parts.len() > 1 {
            paths.push(parts);
        }
        i = j.max(i + 1);
    }
    paths
}

fn text_at(chars: &[char], i: usize) -> String {
    chars[i.min(chars.len())..(i + 8).min(chars.len())]
        .iter()
        .collect()
}

/// The comma-separated items of a use group, nested groups kept whole.
fn top_level_items(inner: &str) -> Vec<String> {
    let mut items = Vec::new();
    let (mut depth, mut current) = (0, String::new());
    for c in inner.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(std::mem::take(&mut current));
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    items.push(current);
    items
        .into_iter()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

/// The file of the longest prefix of `path` that is a module.
fn resolve<'a>(files: &'a BTreeMap<Vec<String>, PathBuf>, path: &[String]) -> Option<&'a PathBuf> {
    (0..=path.len()).rev().find_map(|k| files.get(&path[..k]))
}

/// Each file's imports of the other files of its crate.
fn import_graph(files: &BTreeMap<Vec<String>, PathBuf>) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let mut edges: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for (module, file) in files {
        let text = production_text(&std::fs::read_to_string(file).expect("a source file"));
        for path in named_paths(&text) {
            let target: Vec<String> = match path[0].as_str() {
                "crate" => path[1..].to_vec(),
                _ => {
                    let mut base = module.clone();
                    let mut rest = &path[..];
                    if rest[0] == "self" {
                        rest = &rest[1..];
                    }
                    while rest.first().is_some_and(|p| p == "super") {
                        base.pop();
                        rest = &rest[1..];
                    }
                    base.extend(rest.iter().cloned());
                    base
                }
            };
            if let Some(to) = resolve(files, &target)
                && to != file
            {
                edges.entry(file.clone()).or_default().insert(to.clone());
            }
        }
    }
    edges
}

/// The strongly connected sets of two or more files (Tarjan).
fn cycles(edges: &BTreeMap<PathBuf, BTreeSet<PathBuf>>, nodes: &[PathBuf]) -> Vec<Vec<PathBuf>> {
    struct Walk<'a> {
        edges: &'a BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        index: BTreeMap<&'a PathBuf, usize>,
        low: BTreeMap<&'a PathBuf, usize>,
        stack: Vec<&'a PathBuf>,
        found: Vec<Vec<PathBuf>>,
    }
    impl<'a> Walk<'a> {
        fn visit(&mut self, v: &'a PathBuf) {
            let at = self.index.len();
            self.index.insert(v, at);
            self.low.insert(v, at);
            self.stack.push(v);
            for w in self.edges.get(v).into_iter().flatten() {
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let low = self.low[v].min(self.low[w]);
                    self.low.insert(v, low);
                } else if self.stack.contains(&w) {
                    let low = self.low[v].min(self.index[w]);
                    self.low.insert(v, low);
                }
            }
            if self.low[v] == self.index[v] {
                let mut set = Vec::new();
                while let Some(w) = self.stack.pop() {
                    set.push(w.clone());
                    if w == v {
                        break;
                    }
                }
                if set.len() > 1 {
                    set.sort();
                    self.found.push(set);
                }
            }
        }
    }
    let mut walk = Walk {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        found: Vec::new(),
    };
    for v in nodes {
        if !walk.index.contains_key(v) {
            walk.visit(v);
        }
    }
    walk.found
}

#[test]
fn no_file_of_any_crate_imports_one_that_imports_it_back() {
    let mut all = Vec::new();
    for folder in source_folders() {
        let files = modules(&folder);
        let nodes: Vec<PathBuf> = files.values().cloned().collect();
        let found = cycles(&import_graph(&files), &nodes);
        all.extend(found);
    }
    let root = repository();
    let shown: Vec<String> = all
        .iter()
        .map(|set| {
            let names: Vec<String> = set
                .iter()
                .map(|p| p.strip_prefix(&root).unwrap_or(p).display().to_string())
                .collect();
            names.join(" ⇄ ")
        })
        .collect();
    assert!(shown.is_empty(), "import cycles:\n{}", shown.join("\n"));
}

#[test]
fn the_cycle_finder_finds_a_cycle_and_passes_a_tree() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    std::fs::write(src.join("lib.rs"), "mod a;\nmod b;\nmod c;\n").unwrap();
    std::fs::write(src.join("a.rs"), "use crate::b::B;\npub struct A;\n").unwrap();
    std::fs::write(src.join("c.rs"), "use super::{a::A, b};\n").unwrap();
    // b → a closes the cycle a → b → a; c imports both and is in none
    std::fs::write(
        src.join("b.rs"),
        "pub struct B;\nfn f() -> crate::a::A { todo!() }\n#[cfg(test)]\nmod tests {\n    use crate::c;\n}\n",
    )
    .unwrap();
    let files = modules(src);
    let nodes: Vec<PathBuf> = files.values().cloned().collect();
    let found = cycles(&import_graph(&files), &nodes);
    assert_eq!(found, vec![vec![src.join("a.rs"), src.join("b.rs")]]);
    std::fs::write(src.join("b.rs"), "pub struct B;\n").unwrap();
    let files = modules(src);
    assert!(cycles(&import_graph(&files), &nodes).is_empty());
}

/// The names between backticks in `docs/ARCHITECTURE.md`.
fn architecture_names() -> BTreeSet<String> {
    let text = std::fs::read_to_string(repository().join("docs/ARCHITECTURE.md"))
        .expect("docs/ARCHITECTURE.md");
    text.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The stems of the `.rs` files in `dir` (not `mod.rs`, `main.rs`, `lib.rs`).
fn stems(dir: &Path) -> Vec<String> {
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .expect("a folder of the tree")
        .filter_map(|e| {
            let p = e.ok()?.path();
            let stem = p.file_stem()?.to_string_lossy().into_owned();
            (p.extension()? == "rs" && !matches!(stem.as_str(), "mod" | "main" | "lib"))
                .then_some(stem)
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_architecture_names_every_command_panel_fuzz_target_and_test_module() {
    let root = repository();
    let named = architecture_names();
    let mut missing = Vec::new();
    // the commands: `primos --help` lists them
    let help = String::from_utf8(
        std::process::Command::new(env!("CARGO_BIN_EXE_primos"))
            .arg("--help")
            .output()
            .expect("primos --help runs")
            .stdout,
    )
    .expect("UTF-8 help");
    let commands: Vec<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  ") || l.is_empty())
        // a command's line starts with two spaces and its name; its description's next lines
        // are indented further
        .filter(|l| l.len() > 2 && !l[2..].starts_with(' '))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect();
    assert!(
        commands.len() >= 8,
        "commands read off --help: {commands:?}"
    );
    for c in commands {
        if !named.contains(&format!("primos {c}")) && !named.contains(&c) {
            missing.push(format!("command `{c}`"));
        }
    }
    let lists = [
        ("panel", root.join("crates/primos-app/src/panels")),
        ("fuzz target", root.join("fuzz/fuzz_targets")),
        ("test module", root.join("tests/it")),
    ];
    for (what, dir) in lists {
        for stem in stems(&dir) {
            if !named.contains(&stem) {
                missing.push(format!("{what} `{stem}`"));
            }
        }
    }
    for folder in source_folders() {
        let Some(name) = folder.parent().and_then(|p| p.file_name()) else {
            continue;
        };
        let name = name.to_string_lossy();
        if folder.parent() != Some(root.as_path()) && !named.contains(name.as_ref()) {
            missing.push(format!("crate `{name}`"));
        }
    }
    assert!(
        missing.is_empty(),
        "docs/ARCHITECTURE.md does not name: {}",
        missing.join(", ")
    );
}

#[test]
fn every_crate_forbids_unsafe_code() {
    let mut missing = Vec::new();
    for folder in source_folders() {
        for root in ["lib.rs", "main.rs"] {
            let file = folder.join(root);
            if let Ok(text) = std::fs::read_to_string(&file)
                && !text.contains("#![forbid(unsafe_code)]")
            {
                missing.push(file.display().to_string());
            }
        }
    }
    assert!(
        missing.is_empty(),
        "without #![forbid(unsafe_code)]: {missing:?}"
    );
}
