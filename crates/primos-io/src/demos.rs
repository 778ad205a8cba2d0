//! Datasets of demonstrations from CSV and JSON files (SPEC §1): DoFs matched by name across
//! files (order of the first file), `--columns` selection, sessions read as their used data.

use std::collections::HashMap;

use super::amc::SkeletonText;
use super::csv::parse_csv;
use super::demos_json::{parse_demos_json, stem};
use super::error::{IoError, Location, Problem, Result, name_list};
pub use super::file_demos::FileDemos;
use super::folder::{Folder, MemoryFolder};
use super::read_options::ReadOptions;
use primos_math::Dataset;

/// A file's name and contents: what the browser hands us, and what the CLI reads from disk.
#[derive(Debug, Clone)]
pub struct Source {
    /// Shown in messages (a path or a file name).
    pub file: String,
    pub bytes: Vec<u8>,
}

fn is_json(file: &str) -> bool {
    file.to_ascii_lowercase().ends_with(".json")
}

/// Parses one file: a bag (`.mcap`; `.db3` and `.bag` refused in words), JSON by its
/// extension, otherwise CSV.
pub(crate) fn parse_file(file: &str, bytes: &[u8], options: &ReadOptions) -> Result<FileDemos> {
    if super::amc::is_amc_file(file) || super::bvh::is_bvh_file(file) {
        return parse_motion(file, bytes, options);
    }
    if super::rosbag::is_bag_file(file) {
        return super::rosbag::read_mcap_bag(file, bytes, options.topic.as_deref());
    }
    if is_json(file) && super::session::is_session(bytes) {
        // a session: the demonstrations its fit used
        let session = super::session::parse_session_data(file, bytes)?;
        let dataset = session.used_dataset().ok_or_else(|| {
            super::IoError::content(
                file,
                Default::default(),
                Problem::MissingField("demonstrations"),
            )
        })??;
        return Ok(FileDemos {
            file: file.to_string(),
            dofs: dataset.dofs().to_vec(),
            demos: dataset.demos().to_vec(),
        });
    }
    if is_json(file) {
        let (dofs, demos) = parse_demos_json(file, bytes)?;
        Ok(FileDemos {
            file: file.to_string(),
            dofs,
            demos,
        })
    } else {
        let c = parse_csv(file, &stem(file), bytes)?;
        Ok(FileDemos {
            file: file.to_string(),
            dofs: c.dofs,
            demos: vec![c.demo],
        })
    }
}

/// An AMC on its skeleton (`options.skeleton`, which the callers fill from `--skeleton` or the
/// ASF beside it) or a BVH's motion (SPEC §12).
fn parse_motion(file: &str, bytes: &[u8], options: &ReadOptions) -> Result<FileDemos> {
    let text = std::str::from_utf8(bytes)
        .map_err(|_| IoError::content(file, Location::default(), Problem::NotUtf8))?;
    if super::bvh::is_bvh_file(file) {
        return super::bvh::parse_bvh(file, text)?.demonstration(file);
    }
    let Some(skeleton) = &options.skeleton else {
        return Err(IoError::content(
            file,
            Location::default(),
            Problem::Motion(
                "an AMC motion needs its skeleton: put the ASF in the same folder, or name it \
                 with --skeleton FILE.asf"
                    .into(),
            ),
        ));
    };
    let fps = options.fps.unwrap_or(super::amc::CMU_FPS);
    super::amc::parse_amc(file, text, skeleton, fps)
}

/// The options for parsing `file`: an AMC without `--skeleton` gets the ASF among `asfs` that
/// [`super::amc::skeleton_for`] picks by name.
pub(crate) fn options_for<'a>(
    file: &str,
    options: &'a ReadOptions,
    asfs: &[SkeletonText],
) -> std::borrow::Cow<'a, ReadOptions> {
    if options.skeleton.is_some() || !super::amc::is_amc_file(file) {
        return std::borrow::Cow::Borrowed(options);
    }
    let names: Vec<&str> = asfs.iter().map(|a| a.file.as_str()).collect();
    match super::amc::skeleton_for(file, &names).and_then(|n| asfs.iter().find(|a| a.file == n)) {
        Some(asf) => {
            let mut o = options.clone();
            o.skeleton = Some(asf.clone());
            std::borrow::Cow::Owned(o)
        }
        None => std::borrow::Cow::Borrowed(options),
    }
}

/// `true` for a file named `contexts.csv` (any folder, any case), which is never a demonstration
/// (SPEC §1): left out of folders, lists of files, picks and drops alike.
pub fn is_contexts_file(file: &str) -> bool {
    std::path::Path::new(file)
        .file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.eq_ignore_ascii_case("contexts.csv"))
}

/// The sources that are demonstrations: all but a `contexts.csv`; an error when that is all.
fn demonstration_sources(sources: &[Source]) -> Result<Vec<&Source>> {
    let kept: Vec<&Source> = sources
        .iter()
        .filter(|s| !is_contexts_file(&s.file) && !super::amc::is_asf_file(&s.file))
        .collect();
    match sources.first() {
        Some(first) if kept.is_empty() => Err(IoError::content(
            &first.file,
            Location::default(),
            Problem::OnlyContexts,
        )),
        _ => Ok(kept),
    }
}

/// Parses a dataset folder: a LeRobot dataset or a rosbag2 bag (SPEC §11).
pub(crate) fn parse_folder(folder: &dyn Folder, options: &ReadOptions) -> Result<FileDemos> {
    if super::lerobot::is_lerobot(folder) {
        super::lerobot::read_lerobot(folder, options)
    } else if super::rosbag::is_bag_folder(folder) {
        super::rosbag::read_bag_folder(folder, options.topic.as_deref())
    } else {
        Err(IoError::content(
            folder.name(),
            Location::default(),
            Problem::EmptyFolder,
        ))
    }
}

/// A file of a dataset folder: its path relative to the folder, its bytes.
type RelativeFile = (String, Vec<u8>);

/// What sources make: a file, or a dataset folder among them.
enum Item<'a> {
    File(&'a Source),
    Folder(MemoryFolder),
}

/// Sources as files and dataset folders: the files under a `…/meta/info.json` make a LeRobot
/// dataset and those beside a `…/metadata.yaml` a bag, by their paths (a browser keeps a picked
/// folder's relative paths); every other source is a file of its own.
fn items<'a>(sources: &[&'a Source]) -> Vec<Item<'a>> {
    let root_of = |file: &str| -> Option<String> {
        let f = file.replace('\\', "/");
        if f == super::lerobot::INFO || f.ends_with(&format!("/{}", super::lerobot::INFO)) {
            return Some(f[..f.len() - super::lerobot::INFO.len()].to_string());
        }
        let name = super::rosbag::METADATA;
        (f == name || f.ends_with(&format!("/{name}")))
            .then(|| f[..f.len() - name.len()].to_string())
    };
    let mut roots: Vec<String> = sources.iter().filter_map(|s| root_of(&s.file)).collect();
    // the longest first: a folder inside another dataset belongs to the inner one
    roots.sort_by_key(|r| std::cmp::Reverse(r.len()));
    let mut folders: Vec<(String, Vec<RelativeFile>)> =
        roots.iter().map(|r| (r.clone(), Vec::new())).collect();
    let mut out = Vec::new();
    for s in sources {
        let f = s.file.replace('\\', "/");
        match folders.iter_mut().find(|(r, _)| f.starts_with(r.as_str())) {
            Some((root, files)) => files.push((f[root.len()..].to_string(), s.bytes.clone())),
            None => out.push(Item::File(s)),
        }
    }
    for (root, files) in folders.into_iter().rev() {
        let name = match root.trim_end_matches('/') {
            "" => "the dataset",
            r => r,
        };
        out.push(Item::Folder(MemoryFolder::new(name, files)));
    }
    out
}

fn parse_item(item: &Item, options: &ReadOptions, asfs: &[SkeletonText]) -> Result<FileDemos> {
    match item {
        Item::File(s) => parse_file(&s.file, &s.bytes, &options_for(&s.file, options, asfs)),
        Item::Folder(f) => parse_folder(f, options),
    }
}

/// The skeletons (ASF) among sources, for the AMC motions beside them.
fn skeletons(sources: &[Source]) -> Result<Vec<SkeletonText>> {
    sources
        .iter()
        .filter(|s| super::amc::is_asf_file(&s.file))
        .map(|s| {
            let text = String::from_utf8(s.bytes.clone())
                .map_err(|_| IoError::content(&s.file, Location::default(), Problem::NotUtf8))?;
            Ok(SkeletonText {
                file: s.file.clone(),
                text,
            })
        })
        .collect()
}

/// Builds one dataset from several files: DoFs matched by name in the first file's order, then
/// restricted to `columns` (in the order given) when present. A `contexts.csv` among them is
/// left out.
pub fn dataset_from_sources(sources: &[Source], columns: Option<&[String]>) -> Result<Dataset> {
    dataset_from_sources_with(sources, columns, &ReadOptions::default())
}

/// [`dataset_from_sources`] with the LeRobot and bag readers' options; the files of a dataset
/// folder are grouped by their paths (see [`items`]).
pub fn dataset_from_sources_with(
    sources: &[Source],
    columns: Option<&[String]>,
    options: &ReadOptions,
) -> Result<Dataset> {
    let asfs = skeletons(sources)?;
    let sources = demonstration_sources(sources)?;
    let items = items(&sources);
    // files parse independently: in parallel where threads exist
    let files = primos_math::parallel::map(&items, |i| parse_item(i, options, &asfs))
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
    dataset_from_files(files, columns)
}

/// [`dataset_from_sources`] that reads every file before it fails, and gives every bad file's
/// error (the editor lists them all), not only the first.
pub fn dataset_from_every_source(
    sources: &[Source],
    options: &ReadOptions,
) -> std::result::Result<Dataset, Vec<IoError>> {
    let asfs = skeletons(sources).map_err(|e| vec![e])?;
    let sources = demonstration_sources(sources).map_err(|e| vec![e])?;
    let items = items(&sources);
    let parsed = primos_math::parallel::map(&items, |i| parse_item(i, options, &asfs));
    let mut files = Vec::with_capacity(parsed.len());
    let mut errors = Vec::new();
    for p in parsed {
        match p {
            Ok(f) => files.push(f),
            Err(e) => errors.push(e),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    dataset_from_files(files, None).map_err(|e| vec![e])
}

/// [`dataset_from_sources`] for files already parsed (in the order given).
pub(crate) fn dataset_from_files(
    files: Vec<FileDemos>,
    columns: Option<&[String]>,
) -> Result<Dataset> {
    let Some(first) = files.first() else {
        return Err(IoError::content(
            "(no files)",
            Location::default(),
            Problem::EmptyFolder,
        ));
    };
    let dofs = first.dofs.clone();
    let first_file = first.file.clone();
    // names to columns: matching stays linear in the DoFs (a file of 10⁵ columns)
    let index: HashMap<&str, usize> = dofs
        .iter()
        .enumerate()
        .map(|(i, n)| (n.as_str(), i))
        .collect();
    let mut demos = Vec::new();
    // where each demonstration came from, for its name
    let mut sources: Vec<String> = Vec::new();
    for f in files {
        sources.resize(sources.len() + f.demos.len(), f.file.clone());
        if f.dofs == dofs {
            demos.extend(f.demos);
            continue;
        }
        let here: HashMap<&str, usize> = f
            .dofs
            .iter()
            .enumerate()
            .map(|(i, n)| (n.as_str(), i))
            .collect();
        let mut order = Vec::with_capacity(dofs.len());
        let missing: Vec<&str> = dofs
            .iter()
            .filter(|n| !here.contains_key(n.as_str()))
            .map(String::as_str)
            .collect();
        let extra: Vec<&str> = f
            .dofs
            .iter()
            .filter(|n| !index.contains_key(n.as_str()))
            .map(String::as_str)
            .collect();
        if !missing.is_empty() || !extra.is_empty() {
            let mut details = Vec::new();
            if !missing.is_empty() {
                details.push(format!("missing {}", name_list(missing)));
            }
            if !extra.is_empty() {
                details.push(format!("extra {}", name_list(extra)));
            }
            return Err(IoError::content(
                &f.file,
                Location::default(),
                Problem::DofMismatch {
                    first_file: first_file.clone(),
                    details: details.join("; "),
                },
            ));
        }
        for n in &dofs {
            order.push(here.get(n.as_str()).copied().unwrap_or_default());
        }
        let identity = order.iter().enumerate().all(|(i, &j)| i == j);
        for d in f.demos {
            demos.push(if identity { d } else { d.select(&order) });
        }
    }
    let demos = unique_names(demos, &sources)?;
    let (dofs, demos) = match columns {
        None => (dofs, demos),
        Some(cols) => {
            let mut idx = Vec::with_capacity(cols.len());
            let mut asked: HashMap<&str, usize> = HashMap::with_capacity(cols.len());
            for (ci, c) in cols.iter().enumerate() {
                if let Some(&j) = asked.get(c.as_str()) {
                    return Err(IoError::content(
                        "--columns",
                        Location::default(),
                        Problem::DuplicateColumn {
                            name: c.clone(),
                            first: j + 1,
                            second: ci + 1,
                        },
                    ));
                }
                asked.insert(c.as_str(), ci);
                let Some(&i) = index.get(c.as_str()) else {
                    return Err(IoError::content(
                        &first_file,
                        Location::default(),
                        Problem::UnknownColumn {
                            name: c.clone(),
                            available: name_list(dofs.iter().map(String::as_str)),
                        },
                    ));
                };
                idx.push(i);
            }
            let demos = demos.iter().map(|d| d.select(&idx)).collect();
            (cols.to_vec(), demos)
        }
    };
    Dataset::new(dofs, demos)
        .map_err(|e| IoError::content(&first_file, Location::default(), Problem::Invalid(e)))
}

/// Names pick demonstrations out (`--exclude`, a `contexts.csv`'s `demo` column), so each names
/// one: a name two demonstrations share is qualified by where each came from (`a/walk` and
/// `b/walk` for two `walk.csv`; `set_a/episode_000000` for an episode of the LeRobot folder
/// `set_a`), by as many folders as it takes (at most [`MAX_QUALIFIERS`]); a name still shared
/// then is refused, naming both files.
fn unique_names(
    demos: Vec<primos_math::Demonstration>,
    sources: &[String],
) -> Result<Vec<primos_math::Demonstration>> {
    let mut count: HashMap<&str, usize> = HashMap::with_capacity(demos.len());
    for d in &demos {
        *count.entry(d.name()).or_default() += 1;
    }
    let shared: std::collections::HashSet<String> = count
        .into_iter()
        .filter(|&(_, n)| n > 1)
        .map(|(name, _)| name.to_string())
        .collect();
    if shared.is_empty() {
        return Ok(demos);
    }
    let named = |level: usize| -> Vec<String> {
        demos
            .iter()
            .zip(sources)
            .map(|(d, source)| match shared.contains(d.name()) {
                true => qualified(d.name(), source, level),
                false => d.name().to_string(),
            })
            .collect()
    };
    let mut names = named(1);
    for level in 2..=MAX_QUALIFIERS {
        if first_repeat(&names).is_none() {
            break;
        }
        names = named(level);
    }
    if let Some((first, second)) = first_repeat(&names) {
        return Err(IoError::content(
            &sources[second],
            Location::default(),
            Problem::NameTwice {
                name: names[second].clone(),
                first: sources[first].clone(),
            },
        ));
    }
    Ok(demos
        .into_iter()
        .zip(names)
        .map(|(d, name)| d.with_name(name))
        .collect())
}

/// The most folders a shared name is qualified by.
const MAX_QUALIFIERS: usize = 4;

/// The first name given twice: the indices of its first and second place.
fn first_repeat(names: &[String]) -> Option<(usize, usize)> {
    let mut seen: HashMap<&str, usize> = HashMap::with_capacity(names.len());
    names
        .iter()
        .enumerate()
        .find_map(|(i, n)| seen.insert(n.as_str(), i).map(|first| (first, i)))
}

/// `name` qualified by the last `level` parts of where it came from: the folders a file is in,
/// and the file itself where it holds several demonstrations (`a/walk.csv` → `a/walk`;
/// `set_a/episode_000000`; `takes/d0`, then `x/takes/d0`, for `x/takes.json`).
fn qualified(name: &str, source: &str, level: usize) -> String {
    let path = std::path::Path::new(source);
    let mut parts: Vec<String> = path
        .parent()
        .into_iter()
        .flat_map(|p| p.components())
        .filter_map(|c| match c {
            std::path::Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
            _ => None,
        })
        .collect();
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    if let Some(stem) = stem
        && stem != name
    {
        parts.push(stem);
    }
    let from = parts.len().saturating_sub(level);
    let mut out = parts.split_off(from);
    out.push(name.to_string());
    out.join("/")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demos_json::demos_to_json;

    #[test]
    fn a_name_two_files_share_is_qualified_by_their_folders() {
        let csv = "t,x\n0,1\n1,2\n";
        let ds = dataset_from_sources(
            &[
                src("a/walk.csv", csv),
                src("b/walk.csv", csv),
                src("b/run.csv", csv),
            ],
            None,
        )
        .unwrap();
        let names: Vec<&str> = ds.demos().iter().map(|d| d.name()).collect();
        assert_eq!(names, ["a/walk", "b/walk", "run"]);
        // files of several demonstrations: by the file, then by its folder too
        let two = r#"{"format":"primos.demonstrations","version":1,"dofs":["x"],
            "demonstrations":[{"name":"d0","t":[0,1],"q":[[1],[2]]}]}"#;
        let ds = dataset_from_sources(&[src("a/takes.json", two), src("b/takes.json", two)], None)
            .unwrap();
        let names: Vec<&str> = ds.demos().iter().map(|d| d.name()).collect();
        assert_eq!(names, ["a/takes/d0", "b/takes/d0"]);
        let e = dataset_from_sources(&[src("a/walk.csv", csv), src("a/walk.csv", csv)], None)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "a/walk.csv: two demonstrations are named 'a/walk' (the other from a/walk.csv), even \
             named by their folders: names pick demonstrations out (--exclude, contexts.csv); \
             rename one"
        );
        assert_eq!(
            qualified("episode_000001", "data/set_a", 1),
            "set_a/episode_000001"
        );
        assert_eq!(qualified("d0", "x/takes.json", 1), "takes/d0");
        assert_eq!(qualified("d0", "x/takes.json", 2), "x/takes/d0");
        assert_eq!(qualified("d0", "x/takes.json", 9), "x/takes/d0");
        assert_eq!(qualified("walk", "walk.csv", 1), "walk");
    }

    fn src(file: &str, text: &str) -> Source {
        Source {
            file: file.into(),
            bytes: text.as_bytes().to_vec(),
        }
    }

    #[test]
    fn matches_dofs_by_name_and_selects_columns() {
        let ds = dataset_from_sources(
            &[
                src("a.csv", "t,x,y\n0,1,2\n1,3,4\n"),
                src("b.csv", "y,t,x\n20,0,10\n40,1,30\n"),
            ],
            None,
        )
        .unwrap();
        assert_eq!(ds.dofs(), &["x", "y"]);
        assert_eq!(ds.demos()[1].q()[(1, 0)], 30.0);
        assert_eq!(ds.demos()[1].name(), "b");
        let cols = vec!["y".to_string()];
        let ds =
            dataset_from_sources(&[src("a.csv", "t,x,y\n0,1,2\n1,3,4\n")], Some(&cols)).unwrap();
        assert_eq!(ds.dofs(), &["y"]);
        assert_eq!(ds.demos()[0].q()[(1, 0)], 4.0);
        let bad = vec!["z".to_string()];
        let e = dataset_from_sources(&[src("a.csv", "t,x\n0,1\n1,2\n")], Some(&bad))
            .unwrap_err()
            .to_string();
        assert!(e.contains("'z'") && e.contains("DoFs: x"), "{e}");
        let twice = vec!["x".to_string(), "x".to_string()];
        let e = dataset_from_sources(&[src("a.csv", "t,x\n0,1\n1,2\n")], Some(&twice))
            .unwrap_err()
            .to_string();
        assert!(e.contains("appears twice"), "{e}");
    }

    #[test]
    fn a_contexts_file_among_the_sources_is_left_out() {
        let contexts = "demo,target_x\ndemo_000,0.5\n";
        let sources = [
            src("run/contexts.csv", contexts),
            src("run/a.csv", "t,x\n0,1\n1,2\n"),
            src("run/Contexts.CSV", contexts),
        ];
        let ds = dataset_from_sources(&sources, None).unwrap();
        assert_eq!(ds.len(), 1);
        assert_eq!(ds.demos()[0].name(), "a");
        assert_eq!(
            dataset_from_every_source(&sources, &Default::default())
                .unwrap()
                .len(),
            1
        );
        // a file that only looks alike is read
        let e = dataset_from_sources(&[src("my_contexts.csv", contexts)], None).unwrap_err();
        assert!(e.to_string().contains("is not a number"), "{e}");
        // contexts alone: said in words, naming the file
        let e = dataset_from_sources(&sources[..1], None)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "run/contexts.csv: a file named contexts.csv holds contexts, not a demonstration: \
             give the demonstrations too"
        );
        let errors = dataset_from_every_source(&sources[..1], &Default::default()).unwrap_err();
        assert_eq!(errors.len(), 1);
    }

    #[test]
    fn json_dof_names_are_checked_like_a_header() {
        let doc = |dofs: &str| {
            format!(
                r#"{{"format":"primos.demonstrations","version":1,"dofs":{dofs},"demonstrations":[{{"name":"d","q":[[1,2],[3,4]]}}]}}"#
            )
        };
        let fail = |dofs: &str| {
            dataset_from_sources(&[src("d.json", &doc(dofs))], None)
                .unwrap_err()
                .to_string()
        };
        assert!(dataset_from_sources(&[src("d.json", &doc(r#"["a","b"]"#))], None).is_ok());
        // the error points at the entry: column 59 is the second name's opening quote
        assert_eq!(
            fail(r#"["a","a"]"#),
            "d.json: line 1, column 59: the DoF name 'a' appears twice in \"dofs\" (entries 1 and 2)"
        );
        assert!(fail(r#"["a"," "]"#).contains("DoF 2 of \"dofs\" has no name"));
    }

    #[test]
    fn without_a_time_column_t_k_is_k() {
        // SPEC §1: t_k = k for k = 1…T, in CSV and in JSON without "t"
        let ds = dataset_from_sources(&[src("a.csv", "x\n5\n6\n7\n")], None).unwrap();
        assert_eq!(ds.demos()[0].t(), &[1.0, 2.0, 3.0]);
        let json = r#"{"format":"primos.demonstrations","version":1,"dofs":["a"],"demonstrations":[{"name":"d","q":[[1],[2]]}]}"#;
        let ds = dataset_from_sources(&[src("d.json", json)], None).unwrap();
        assert_eq!(ds.demos()[0].t(), &[1.0, 2.0]);
    }

    #[test]
    fn differing_dofs_are_an_error_naming_both_files() {
        let e = dataset_from_sources(
            &[
                src("a.csv", "t,x\n0,1\n1,2\n"),
                src("b.csv", "t,z\n0,1\n1,2\n"),
            ],
            None,
        )
        .unwrap_err()
        .to_string();
        assert_eq!(
            e,
            "b.csv: the DoF names differ from those of a.csv: missing x; extra z"
        );
    }

    #[test]
    fn json_round_trip_is_bit_exact() {
        let ds = dataset_from_sources(
            &[src(
                "a.csv",
                "t,x,y\n0,0.1,0.2\n0.3333333333333333,1e-300,-0.0\n",
            )],
            None,
        )
        .unwrap();
        let text = demos_to_json(&ds).unwrap();
        let back = dataset_from_sources(&[src("d.json", &text)], None).unwrap();
        assert_eq!(back, ds);
        for (a, b) in ds.demos()[0].q().iter().zip(back.demos()[0].q().iter()) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    #[test]
    fn json_errors_point_at_values() {
        let e = |t: &str| {
            parse_demos_json("d.json", t.as_bytes())
                .unwrap_err()
                .to_string()
        };
        assert!(
            e(r#"{"format":"other","version":1}"#).contains("'other' but 'primos.demonstrations'")
        );
        assert!(e(r#"{"format":"primos.demonstrations","version":2}"#).contains("newer"));
        let ragged = "{\"format\":\"primos.demonstrations\",\"version\":1,\"dofs\":[\"a\",\"b\"],\n\"demonstrations\":[{\"t\":[0,1],\"q\":[[1,2],\n  [3]]}]}";
        assert_eq!(
            e(ragged),
            "d.json: line 3, column 3: \"q row\" has 1 value(s) but 2 are expected"
        );
        let time = r#"{"format":"primos.demonstrations","version":1,"dofs":["a"],"demonstrations":[{"t":[0,0],"q":[[1],[2]]}]}"#;
        assert!(
            e(time).contains("line 1, column 86: time is not strictly increasing"),
            "{}",
            e(time)
        );
        assert!(e("{\"format\": 3}").contains("\"format\" must be a string"));
        assert!(e("[1,2").contains("line 1, column 5"));
    }
}
