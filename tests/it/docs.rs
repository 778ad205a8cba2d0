//! The documentation cannot rot: every command of a ```sh block in the README and `docs/` runs on
//! a clone — in a fresh folder per file, the repository's `examples/` and `assets/` beside it,
//! `primos` the binary under test — and exits 0. Commands a headless test cannot run (the
//! editor's window, installs, the test suite itself, builds) are the fixed list below, each
//! named in the output; anything else in a ```sh block runs.

use std::path::{Path, PathBuf};

/// The commands not run here (a prefix of the line): the editor opens a window, the rest
/// install, build or test the repository itself.
const NOT_RUN: [&str; 12] = [
    "primos editor",
    "cargo ",
    "tests/run",
    "trunk ",
    "rustup ",
    "npm ",
    ".ci/run",
    "web/test/run",
    "python3 -m http.server",
    "git clone",
    "cd primos",
    "pip install",
];

/// The files whose ```sh blocks are run, by their own test below.
const DOCUMENTS: [&str; 9] = [
    "README.md",
    "docs/CLI.md",
    "docs/DEVELOPMENT.md",
    "docs/EDITOR.md",
    "docs/FORMATS.md",
    "docs/MATH.md",
    "docs/PERFORMANCE.md",
    "docs/ROBOTS.md",
    "docs/WEB.md",
];

fn repository() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The commands of the ```sh blocks of `text`, with their line numbers: continuation lines
/// (`\` at the end) joined, comment lines and trailing comments dropped.
fn shell_commands(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut pending: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim();
        if trimmed.starts_with("```") {
            in_sh = !in_sh && trimmed == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let (start, mut command) = pending.take().unwrap_or((i + 1, String::new()));
        let code = without_comment(trimmed);
        match code.strip_suffix('\\') {
            Some(head) => {
                command.push_str(head.trim_end());
                command.push(' ');
                pending = Some((start, command));
            }
            None => {
                command.push_str(code.trim_end());
                if !command.trim().is_empty() {
                    out.push((start, command.trim().to_string()));
                }
            }
        }
    }
    out
}

/// `line` without a `#` comment outside quotes.
fn without_comment(line: &str) -> &str {
    let mut quote = None;
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '#') if i == 0 || line[..i].ends_with(char::is_whitespace) => return &line[..i],
            _ => {}
        }
    }
    line
}

/// A folder of links named `primos` to the binary under test, for the commands' PATH.
fn bin_dir(dir: &Path) -> PathBuf {
    let bin = dir.join(".bin");
    std::fs::create_dir_all(&bin).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(env!("CARGO_BIN_EXE_primos"), bin.join("primos")).unwrap();
    bin
}

/// Runs the ```sh commands of `document` in a fresh folder; panics naming every failure.
fn run_document(document: &str) {
    let root = repository();
    let text = std::fs::read_to_string(root.join(document)).unwrap();
    let commands = shell_commands(&text);
    let dir = tempfile::tempdir().unwrap();
    #[cfg(unix)]
    for shared in ["examples", "assets"] {
        std::os::unix::fs::symlink(root.join(shared), dir.path().join(shared)).unwrap();
    }
    let path = format!(
        "{}:{}",
        bin_dir(dir.path()).display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let (mut ran, mut failures) = (0, Vec::new());
    for (line, command) in &commands {
        let command = match command.strip_prefix("cargo run --release -- ") {
            Some(rest) => format!("primos {rest}"),
            None => command.clone(),
        };
        if command == "primos" || NOT_RUN.iter().any(|p| command.starts_with(p)) {
            eprintln!("{document}:{line}: not run here: {command}");
            continue;
        }
        let out = std::process::Command::new("sh")
            .args(["-c", &command])
            .current_dir(dir.path())
            .env("PATH", &path)
            .output()
            .unwrap();
        ran += 1;
        if !out.status.success() {
            failures.push(format!(
                "{document}:{line}: `{command}` exited {:?}:\n{}",
                out.status.code(),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
    }
    eprintln!("{document}: {ran} commands run");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_reader_joins_continuations_drops_comments_and_reads_sh_blocks_only() {
    let text = "```text\nprimos no\n```\n```sh\n# a comment\nprimos a \\\n  --b \"x # y\" # said\n\nprimos c\n```\n```json\n{}\n```\n";
    assert_eq!(
        shell_commands(text),
        [
            (6, "primos a --b \"x # y\"".to_string()),
            (9, "primos c".to_string())
        ]
    );
}

#[test]
fn every_document_with_commands_is_run_and_the_readme_has_some() {
    let root = repository();
    let mut with_commands = Vec::new();
    let mut files: Vec<String> = vec!["README.md".into()];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        if name.ends_with(".md") {
            files.push(format!("docs/{name}"));
        }
    }
    for f in files {
        let text = std::fs::read_to_string(root.join(&f)).unwrap();
        if !shell_commands(&text).is_empty() {
            with_commands.push(f);
        }
    }
    for f in &with_commands {
        assert!(
            DOCUMENTS.contains(&f.as_str()),
            "{f} has ```sh commands but no test runs them"
        );
    }
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let run = shell_commands(&readme)
        .into_iter()
        .filter(|(_, c)| c.starts_with("primos ") && !c.starts_with("primos editor"))
        .count();
    assert!(run >= 3, "the README shows {run} commands that run");
    // no command of the documentation needs what only this checkout has beside it
    for f in DOCUMENTS {
        let text = std::fs::read_to_string(root.join(f)).unwrap_or_default();
        for (line, c) in shell_commands(&text) {
            assert!(!c.contains("../shared"), "{f}:{line}: {c}");
        }
    }
}

#[test]
fn readme_commands_run() {
    run_document("README.md");
}

#[test]
fn cli_manual_commands_run() {
    run_document("docs/CLI.md");
}

#[test]
fn editor_manual_commands_run() {
    run_document("docs/EDITOR.md");
}

#[test]
fn formats_manual_commands_run() {
    run_document("docs/FORMATS.md");
}

#[test]
fn robots_manual_commands_run() {
    run_document("docs/ROBOTS.md");
}

#[test]
fn development_web_math_and_performance_commands_run() {
    for d in [
        "docs/DEVELOPMENT.md",
        "docs/WEB.md",
        "docs/MATH.md",
        "docs/PERFORMANCE.md",
    ] {
        if repository().join(d).exists() {
            run_document(d);
        }
    }
}
