//! LeRobot datasets (SPEC §11): a folder with `meta/info.json`, v2.1 (one Parquet file per
//! episode, episodes in `meta/episodes.jsonl`) or v3.0 (many episodes per Parquet file, episodes
//! in `meta/episodes/chunk-CCC/file-FFF.parquet`). Each episode is a demonstration
//! `episode_NNNNNN`: t its `timestamp`, the values a float vector feature (`observation.state`
//! unless `--lerobot-key`), the DoFs the feature's `names`. Only the files the metadata names are
//! read (a browser fetches them by name), each parsed and dropped before the next.

use std::collections::BTreeMap;

use nalgebra::DMatrix;
use serde_json::Value;

use super::error::{IoError, Location, Problem, Result, name_list};
use super::file_demos::FileDemos;
use super::folder::Folder;
use super::parquet_table::ParquetFile;
use super::read_options::ReadOptions;
use primos_math::Demonstration;

/// The metadata file that makes a folder a LeRobot dataset.
pub const INFO: &str = "meta/info.json";

/// `true` when `folder` is a LeRobot dataset.
pub fn is_lerobot(folder: &dyn Folder) -> bool {
    folder.has(INFO)
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Version {
    /// v2.0 / v2.1: one file per episode
    V2,
    /// v3.0: many episodes per file
    V3,
}

/// What `meta/info.json` says.
struct Info {
    version: Version,
    data_path: String,
    chunks_size: u64,
    total_episodes: Option<u64>,
    /// the DoF names of the feature read
    dofs: Vec<String>,
}

/// One episode to read: its index, task and where its rows are.
#[derive(Debug, Clone)]
struct Episode {
    index: u64,
    task: Option<String>,
    /// Its frames, as the episodes table says (compared with its data's rows).
    length: Option<u64>,
    /// v3.0: (chunk, file) of its data file
    data: (u64, u64),
}

fn content(file: String, problem: Problem) -> IoError {
    IoError::Content {
        file,
        location: Location::default(),
        problem,
    }
}

/// Reads the demonstrations of a LeRobot dataset.
pub fn read_lerobot(folder: &dyn Folder, options: &ReadOptions) -> Result<FileDemos> {
    let info = read_info(folder, options.lerobot_key())?;
    let all = match info.version {
        Version::V2 => episodes_v2(folder)?,
        Version::V3 => episodes_v3(folder, &info, false)?.0,
    };
    let episodes = select(folder, all, options)?;
    let key = options.lerobot_key();
    let demos = match info.version {
        Version::V2 => {
            let read = primos_math::parallel::map(&episodes, |e| {
                let rel = data_paths(&info, std::slice::from_ref(e)).remove(0);
                let table = folder.parquet(&rel)?;
                check_episode_rows(&table, e)?;
                let t = times(&table)?;
                let rows = 0..t.len();
                demonstrations(&table, key, &t, &[(e, rows)], &info.dofs)
            });
            let mut demos = Vec::with_capacity(episodes.len());
            for r in read {
                demos.extend(r?);
            }
            demos
        }
        Version::V3 => read_v3(folder, &info, &episodes, key)?,
    };
    Ok(FileDemos {
        file: folder.name().to_string(),
        dofs: info.dofs,
        demos,
    })
}

/// The `robot_type` that the bytes of a `meta/info.json` name (`so101_follower`, …), if they are
/// JSON and name one: what recorded the data, and so the units of its values (SPEC §11).
pub fn robot_type(info_json: &[u8]) -> Option<String> {
    let doc: Value = serde_json::from_slice(info_json).ok()?;
    let name = doc.get("robot_type")?.as_str()?.trim();
    (!name.is_empty()).then(|| name.to_string())
}

/// The one `robot_type` of the LeRobot datasets among `sources` (their `meta/info.json` files):
/// `None` when there is none, or when two datasets name different robots.
pub fn robot_type_of_sources(sources: &[crate::Source]) -> Option<String> {
    let mut found = sources
        .iter()
        .filter(|s| s.file.ends_with(INFO))
        .map(|s| robot_type(&s.bytes));
    let first = found.next()??;
    found.all(|t| t.as_deref() == Some(&first)).then_some(first)
}

/// `meta/info.json`: the version, the data files' template and the feature's DoF names.
fn read_info(folder: &dyn Folder, key: &str) -> Result<Info> {
    let file = folder.shown(INFO);
    let bytes = folder.read(INFO)?;
    let doc: Value = serde_json::from_slice(&bytes)
        .map_err(|e| content(file.clone(), Problem::Syntax(e.to_string())))?;
    let found = doc
        .get("codebase_version")
        .and_then(Value::as_str)
        .ok_or_else(|| content(file.clone(), Problem::MissingField("codebase_version")))?;
    let version = match found {
        "v2.0" | "v2.1" => Version::V2,
        "v3.0" => Version::V3,
        other => {
            return Err(content(
                file,
                Problem::LeRobotVersion {
                    found: other.to_string(),
                },
            ));
        }
    };
    let data_path = match doc.get("data_path").and_then(Value::as_str) {
        Some(p) => p.to_string(),
        None if version == Version::V2 => {
            "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet".to_string()
        }
        None => "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet".to_string(),
    };
    let chunks_size = doc
        .get("chunks_size")
        .and_then(Value::as_u64)
        .unwrap_or(1000);
    let total_episodes = doc.get("total_episodes").and_then(Value::as_u64);
    let features = doc
        .get("features")
        .and_then(Value::as_object)
        .ok_or_else(|| content(file.clone(), Problem::MissingField("features")))?;
    let float_vectors: Vec<&str> = features
        .iter()
        .filter(|(_, f)| vector_width(f).is_some())
        .map(|(k, _)| k.as_str())
        .collect();
    let Some(width) = features.get(key).and_then(vector_width) else {
        return Err(content(
            file,
            Problem::UnknownFeature {
                key: key.to_string(),
                available: match float_vectors.is_empty() {
                    true => "none".to_string(),
                    false => name_list(float_vectors),
                },
            },
        ));
    };
    let dofs = dof_names(key, features.get(key).and_then(|f| f.get("names")), width)
        .map_err(|why| content(file, Problem::Table(why)))?;
    Ok(Info {
        version,
        data_path,
        chunks_size,
        total_episodes,
        dofs,
    })
}

/// The length of a float vector feature (dtype float32/float64, shape `[n]`), else `None`.
fn vector_width(feature: &Value) -> Option<usize> {
    let dtype = feature.get("dtype")?.as_str()?;
    if !matches!(dtype, "float32" | "float64") {
        return None;
    }
    match feature.get("shape")?.as_array()?.as_slice() {
        [n] => n
            .as_u64()
            .and_then(|n| usize::try_from(n).ok())
            .filter(|&n| n > 0),
        _ => None,
    }
}

/// The DoF names of feature `key` from its `names`: a list (nested lists flattened), an object of
/// lists (`{"motors": […]}`, concatenated) or null (`KEY_0`, `KEY_1`, …).
fn dof_names(key: &str, names: Option<&Value>, width: usize) -> Result<Vec<String>, String> {
    fn strings(v: &Value, out: &mut Vec<String>) -> bool {
        match v {
            Value::String(s) => {
                out.push(s.clone());
                true
            }
            Value::Array(a) => a.iter().all(|x| strings(x, out)),
            Value::Object(o) => o.values().all(|x| strings(x, out)),
            _ => false,
        }
    }
    let max = primos_math::sizes::MAX_DOFS;
    if width > max {
        return Err(format!(
            "feature '{key}' has shape [{width}]: more DoFs than primos reads ({max})"
        ));
    }
    let names = match names {
        None | Some(Value::Null) => return Ok((0..width).map(|i| format!("{key}_{i}")).collect()),
        Some(v) => {
            let mut out = Vec::new();
            if !strings(v, &mut out) {
                return Err(format!(
                    "the names of feature '{key}' are not text (a list, or {{\"motors\": [...]}})"
                ));
            }
            out
        }
    };
    if names.len() != width {
        return Err(format!(
            "feature '{key}' has shape [{width}] but {} names",
            names.len()
        ));
    }
    // what primos writes of them (models, CSV headers) must read back: no empty name, none twice
    if let Some(i) = names.iter().position(|n| n.trim().is_empty()) {
        return Err(format!("feature '{key}': DoF {i} has an empty name"));
    }
    let mut seen = std::collections::HashSet::new();
    if let Some(twice) = names.iter().find(|n| !seen.insert(n.trim())) {
        return Err(format!("feature '{key}' names the DoF '{twice}' twice"));
    }
    Ok(names)
}

/// `template` with each `{name}` or `{name:0Nd}` replaced by its value.
fn fill(template: &str, values: &[(&str, u64)]) -> String {
    let mut out = String::with_capacity(template.len() + 8);
    let mut rest = template;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let Some(close) = rest[open..].find('}') else {
            out.push_str(&rest[open..]);
            return out;
        };
        let field = &rest[open + 1..open + close];
        let (name, format) = field.split_once(':').unwrap_or((field, ""));
        match values.iter().find(|(n, _)| *n == name) {
            Some(&(_, v)) => {
                // no file name is longer than 255 bytes: a wider field names no file (and the
                // missing file is said), where the width asked for could not be formatted
                let width: usize = format
                    .trim_start_matches('0')
                    .trim_end_matches('d')
                    .parse::<usize>()
                    .unwrap_or(0)
                    .min(255);
                out.push_str(&format!("{v:0width$}"));
            }
            None => out.push_str(&rest[open..open + close + 1]),
        }
        rest = &rest[open + close + 1..];
    }
    out.push_str(rest);
    out
}

/// A v2.1 episode's file holds that episode's rows: its own `episode_index` column (where it has
/// one) says so — a `data_path` that does not name `{episode_index}` would give one file's rows
/// under every episode's name.
fn check_episode_rows(table: &ParquetFile, e: &Episode) -> Result<()> {
    let Some(indices) = table.ints("episode_index")? else {
        return Ok(());
    };
    match indices
        .iter()
        .find(|&&i| u64::try_from(i).ok() != Some(e.index))
    {
        Some(other) => Err(content(
            table.file().to_string(),
            Problem::Table(format!(
                "it holds rows of episode {other}, but is read as episode {}'s (does the \
                 data_path of meta/info.json name {{episode_index}}?)",
                e.index
            )),
        )),
        None => Ok(()),
    }
}

/// v2.1's episodes: `meta/episodes.jsonl`, a JSON object per line.
fn episodes_v2(folder: &dyn Folder) -> Result<Vec<Episode>> {
    const FILE: &str = "meta/episodes.jsonl";
    let file = folder.shown(FILE);
    let bytes = folder.read(FILE)?;
    let text = std::str::from_utf8(&bytes).map_err(|_| content(file.clone(), Problem::NotUtf8))?;
    let mut episodes = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let at = |problem| IoError::content(&file, Location::line(n + 1), problem);
        let doc: Value =
            serde_json::from_str(line).map_err(|e| at(Problem::Syntax(e.to_string())))?;
        let index = doc
            .get("episode_index")
            .and_then(Value::as_u64)
            .ok_or_else(|| at(Problem::MissingField("episode_index")))?;
        if episodes.iter().any(|e: &Episode| e.index == index) {
            return Err(at(Problem::Table(format!(
                "episode {index} is listed twice"
            ))));
        }
        let task = doc.get("tasks").and_then(Value::as_array).map(|tasks| {
            tasks
                .iter()
                .filter_map(Value::as_str)
                .collect::<Vec<_>>()
                .join("; ")
        });
        episodes.push(Episode {
            index,
            task: task.filter(|t| !t.is_empty()),
            length: doc.get("length").and_then(Value::as_u64),
            data: (0, 0),
        });
    }
    Ok(episodes)
}

/// v3.0's episodes: the rows of `meta/episodes/chunk-CCC/file-FFF.parquet`, file after file
/// (the file index wrapping at `chunks_size` into the next chunk) until `total_episodes`. With
/// `stop_at_missing`, a file that is not there ends the list and is given back (what a browser
/// fetches next); otherwise reading it fails in words.
fn episodes_v3(
    folder: &dyn Folder,
    info: &Info,
    stop_at_missing: bool,
) -> Result<(Vec<Episode>, Option<String>)> {
    let mut episodes = Vec::new();
    let (mut chunk, mut file) = (0u64, 0u64);
    loop {
        let rel = format!("meta/episodes/chunk-{chunk:03}/file-{file:03}.parquet");
        if !folder.has(&rel) {
            if info.total_episodes.is_none() && !episodes.is_empty() {
                break;
            }
            if stop_at_missing {
                return Ok((episodes, Some(rel)));
            }
        }
        let table = folder.parquet(&rel)?;
        let column = |name: &str| -> Result<Vec<i64>> {
            table.ints(name)?.ok_or_else(|| {
                content(
                    table.file().to_string(),
                    Problem::Table(format!("there is no column '{name}'")),
                )
            })
        };
        let index = column("episode_index")?;
        let data_chunk = column("data/chunk_index")?;
        let data_file = column("data/file_index")?;
        let tasks = table.string_lists("tasks")?;
        let lengths = table.ints("length")?;
        for r in 0..index.len() {
            let whole = |v: i64| u64::try_from(v).unwrap_or(u64::MAX);
            episodes.push(Episode {
                index: whole(index[r]),
                task: tasks
                    .as_ref()
                    .map(|t| t.row(r).join("; "))
                    .filter(|t| !t.is_empty()),
                length: lengths.as_ref().and_then(|l| l.get(r)).map(|&v| whole(v)),
                data: (whole(data_chunk[r]), whole(data_file[r])),
            });
        }
        if index.is_empty()
            || info
                .total_episodes
                .is_some_and(|n| episodes.len() as u64 >= n)
        {
            break;
        }
        file += 1;
        if file >= info.chunks_size.max(1) {
            (chunk, file) = (chunk + 1, 0);
        }
    }
    Ok((episodes, None))
}

/// The relative paths of the data files that hold `episodes`, each once, in order.
fn data_paths(info: &Info, episodes: &[Episode]) -> Vec<String> {
    let mut paths: Vec<String> = Vec::new();
    for e in episodes {
        let chunk = e.index / info.chunks_size.max(1);
        let rel = match info.version {
            Version::V2 => fill(
                &info.data_path,
                &[
                    ("episode_chunk", chunk),
                    ("episode_index", e.index),
                    ("chunk_index", chunk),
                ],
            ),
            Version::V3 => fill(
                &info.data_path,
                &[("chunk_index", e.data.0), ("file_index", e.data.1)],
            ),
        };
        if !paths.contains(&rel) {
            paths.push(rel);
        }
    }
    paths
}

/// The files a reader of `folder` needs next that it does not have (none when it has all it
/// reads): what a browser fetches, by the metadata's names, round after round, with no folder
/// listing. A round's answer may depend on the files of the one before (the episodes' list).
pub fn wanted_files(folder: &dyn Folder, options: &ReadOptions) -> Result<Vec<String>> {
    const EPISODES_V2: &str = "meta/episodes.jsonl";
    if !folder.has(INFO) {
        return Ok(vec![INFO.to_string()]);
    }
    let info = read_info(folder, options.lerobot_key())?;
    let all = match info.version {
        Version::V2 if !folder.has(EPISODES_V2) => return Ok(vec![EPISODES_V2.to_string()]),
        Version::V2 => episodes_v2(folder)?,
        Version::V3 => match episodes_v3(folder, &info, true)? {
            (_, Some(missing)) => return Ok(vec![missing]),
            (all, None) => all,
        },
    };
    let episodes = select(folder, all, options)?;
    Ok(data_paths(&info, &episodes)
        .into_iter()
        .filter(|p| !folder.has(p))
        .collect())
}

/// The episodes `--episodes` and `--task` keep, by index; an error when none is left.
fn select(folder: &dyn Folder, all: Vec<Episode>, options: &ReadOptions) -> Result<Vec<Episode>> {
    let total = all.len();
    let tasks: Vec<String> = {
        let mut t: Vec<String> = all.iter().filter_map(|e| e.task.clone()).collect();
        t.sort();
        t.dedup();
        t
    };
    let mut kept: Vec<Episode> = all
        .into_iter()
        .filter(|e| options.keeps_episode(e.index))
        .filter(|e| {
            options.task.as_ref().is_none_or(|want| {
                e.task
                    .as_deref()
                    .is_some_and(|t| t == want || t.split("; ").any(|one| one == want))
            })
        })
        .collect();
    kept.sort_by_key(|e| e.index);
    if kept.is_empty() {
        let why = match (&options.task, total) {
            (_, 0) => "the metadata lists no episode".to_string(),
            (Some(task), _) => format!(
                "no episode chosen has the task '{task}' (the tasks: {})",
                name_list(tasks.iter().map(String::as_str))
            ),
            (None, _) => format!("--episodes keeps none of the {total} episodes"),
        };
        return Err(content(folder.shown(INFO), Problem::NoEpisodes { why }));
    }
    Ok(kept)
}

fn missing_column(table: &ParquetFile, name: &str) -> IoError {
    content(
        table.file().to_string(),
        Problem::Table(format!(
            "there is no column '{name}' (the columns: {})",
            name_list(table.names().iter().map(String::as_str))
        )),
    )
}

/// A table's `timestamp` column, one time per row.
fn times(table: &ParquetFile) -> Result<Vec<f64>> {
    let t = table
        .float_lists("timestamp")?
        .ok_or_else(|| missing_column(table, "timestamp"))?;
    if t.values.len() != t.rows() {
        return Err(content(
            table.file().to_string(),
            Problem::Table("the column 'timestamp' holds lists, not one time per row".into()),
        ));
    }
    Ok(t.values)
}

/// The demonstrations of `episodes` (each with its rows of the table, runs that do not
/// overlap) from the times `t` and feature `key`, read a row group at a time: each episode's
/// values go into its matrix as they come, so the feature's column is never held whole.
fn demonstrations(
    table: &ParquetFile,
    key: &str,
    t: &[f64],
    episodes: &[(&Episode, std::ops::Range<usize>)],
    dofs: &[String],
) -> Result<Vec<Demonstration>> {
    let d = dofs.len();
    let mut order: Vec<&(&Episode, std::ops::Range<usize>)> = episodes.iter().collect();
    order.sort_by_key(|(_, rows)| rows.start);
    let name_of = |e: &Episode| format!("episode_{:06}", e.index);
    let at = |e: &Episode, problem| content(format!("{} ({})", table.file(), name_of(e)), problem);
    // the rows an episode's data hold are the frames the episodes table counts: a file cut
    // short (or holding more than it declares) is not read as a shorter movement
    for (e, rows) in &order {
        if let Some(length) = e.length.filter(|&l| l != rows.len() as u64) {
            return Err(at(
                e,
                Problem::Table(format!(
                    "its data hold {} frames but the episodes table says its length is {length} \
                     (a cut or damaged file?)",
                    rows.len()
                )),
            ));
        }
    }
    let mut demos = Vec::with_capacity(order.len());
    let (mut k, mut buffer) = (0usize, Vec::new());
    let found = table.for_each_row(key, |row, values| {
        while k < order.len() && order[k].1.end <= row {
            k += 1;
        }
        let Some(&&(e, ref rows)) = order.get(k).filter(|(_, rows)| rows.contains(&row)) else {
            return Ok(()); // a row of an episode not chosen
        };
        if values.len() != d {
            return Err(at(
                e,
                Problem::Table(format!(
                    "row {row} has {} values but the feature has {d} names",
                    values.len()
                )),
            ));
        }
        buffer.extend_from_slice(values);
        if row + 1 == rows.end {
            let q = DMatrix::from_row_slice(rows.len(), d, &buffer);
            buffer.clear();
            let demo = Demonstration::new(name_of(e), t[rows.clone()].to_vec(), q)
                .map_err(|err| at(e, Problem::Invalid(err)))?;
            demos.push(demo.with_task(e.task.clone()));
        }
        Ok(())
    })?;
    if !found {
        return Err(missing_column(table, key));
    }
    Ok(demos)
}

/// v3.0: each data file that holds a chosen episode, read once, its rows split by
/// `episode_index`.
fn read_v3(
    folder: &dyn Folder,
    info: &Info,
    episodes: &[Episode],
    key: &str,
) -> Result<Vec<Demonstration>> {
    let mut by_file: BTreeMap<(u64, u64), Vec<&Episode>> = BTreeMap::new();
    for e in episodes {
        by_file.entry(e.data).or_default().push(e);
    }
    let files: Vec<&Vec<&Episode>> = by_file.values().collect();
    let read = primos_math::parallel::map(&files, |wanted| {
        let rel = data_paths(info, &[wanted[0].clone()]).remove(0);
        let table = folder.parquet(&rel)?;
        let index = table
            .ints("episode_index")?
            .ok_or_else(|| missing_column(&table, "episode_index"))?;
        let t = times(&table)?;
        // each episode's rows are one run of the file
        let mut runs: BTreeMap<i64, std::ops::Range<usize>> = BTreeMap::new();
        let mut start = 0;
        for r in 1..=index.len() {
            if r == index.len() || index[r] != index[start] {
                if runs.insert(index[start], start..r).is_some() {
                    return Err(content(
                        table.file().to_string(),
                        Problem::Table(format!(
                            "the rows of episode {} are not together",
                            index[start]
                        )),
                    ));
                }
                start = r;
            }
        }
        let chosen = wanted
            .iter()
            .map(|e| {
                let rows = i64::try_from(e.index)
                    .ok()
                    .and_then(|i| runs.get(&i).cloned())
                    .ok_or_else(|| {
                        content(
                            table.file().to_string(),
                            Problem::Table(format!(
                                "the metadata places episode {} here, but it has no rows",
                                e.index
                            )),
                        )
                    })?;
                Ok((*e, rows))
            })
            .collect::<Result<Vec<_>>>()?;
        demonstrations(&table, key, &t, &chosen, &info.dofs)
    });
    let mut demos = Vec::with_capacity(episodes.len());
    for r in read {
        demos.extend(r?);
    }
    demos.sort_by(|a, b| a.name().cmp(b.name()));
    Ok(demos)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn templates_fill_python_style_fields() {
        assert_eq!(
            fill(
                "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet",
                &[("episode_chunk", 1), ("episode_index", 1234)]
            ),
            "data/chunk-001/episode_001234.parquet"
        );
        assert_eq!(fill("a{x}b{y:02d}{z}", &[("x", 7), ("y", 3)]), "a7b03{z}");
        assert_eq!(fill("open{", &[]), "open{");
        // a width no file name has: at most 255 digits, not a panic
        let wide = fill("e{episode_index:01000000000d}", &[("episode_index", 7)]);
        assert_eq!(wide.len(), 1 + 255);
        assert!(wide.ends_with('7'));
    }

    #[test]
    fn dof_names_refuse_a_giant_shape_empty_and_repeated_names() {
        let e = dof_names("k", None, 1_000_000_000_000).unwrap_err();
        assert!(
            e.contains("shape [1000000000000]: more DoFs than primos reads"),
            "{e}"
        );
        let v: Value = serde_json::json!(["a", " ", "c"]);
        assert!(
            dof_names("k", Some(&v), 3)
                .unwrap_err()
                .contains("DoF 1 has an empty name")
        );
        let v: Value = serde_json::json!(["a", "b", "a"]);
        assert!(
            dof_names("k", Some(&v), 3)
                .unwrap_err()
                .contains("names the DoF 'a' twice")
        );
    }

    #[test]
    fn dof_names_from_lists_objects_or_none() {
        let v: Value = serde_json::json!(["a", "b"]);
        assert_eq!(dof_names("k", Some(&v), 2).unwrap(), ["a", "b"]);
        let v: Value = serde_json::json!({"motors": ["a", "b", "c"]});
        assert_eq!(dof_names("k", Some(&v), 3).unwrap(), ["a", "b", "c"]);
        assert_eq!(dof_names("k", None, 2).unwrap(), ["k_0", "k_1"]);
        assert_eq!(dof_names("k", Some(&Value::Null), 1).unwrap(), ["k_0"]);
        assert!(
            dof_names("k", Some(&v), 2)
                .unwrap_err()
                .contains("shape [2] but 3")
        );
        let v: Value = serde_json::json!([1, 2]);
        assert!(
            dof_names("k", Some(&v), 2)
                .unwrap_err()
                .contains("not text")
        );
    }
}
