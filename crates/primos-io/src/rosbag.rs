//! ROS 2 bags (SPEC §11): a rosbag2 folder (`metadata.yaml` and its `.mcap` files) or one
//! `.mcap` file is one demonstration. Its frames are the `sensor_msgs/msg/JointState` messages
//! of one topic (the only JointState topic, or `--topic`): t = `header.stamp` less the first
//! message's, in integer nanoseconds, then seconds (`log_time` where every stamp is zero); the
//! DoFs the joint names in the first message's order (names first seen later after them); the
//! values `position`. Where messages carry different joints (an arm and a gripper on one
//! topic), each DoF holds its latest value (before its first message, its first value), and a
//! message stamped like the frame before it updates that frame.

use std::collections::HashMap;

use nalgebra::DMatrix;

use super::cdr::decode_joint_state;
use super::error::{IoError, Location, Problem, Result, name_list};
use super::file_demos::FileDemos;
use super::folder::{Folder, join};
use super::mcap_file::{Channel, read_mcap};
use primos_math::Demonstration;

/// A message as read: its log time and CDR bytes.
type Raw = (u64, Vec<u8>);

/// The message type read.
pub const JOINT_STATE: &str = "sensor_msgs/msg/JointState";

/// The rosbag2 metadata file that makes a folder a bag.
pub const METADATA: &str = "metadata.yaml";

fn content(file: &str, problem: Problem) -> IoError {
    IoError::content(file, Location::default(), problem)
}

/// `true` for a file a ROS bag reader answers for (`.mcap`, and the `.db3` and `.bag` it
/// refuses in words).
pub fn is_bag_file(name: &str) -> bool {
    let name = name.to_ascii_lowercase();
    name.ends_with(".mcap") || name.ends_with(".db3") || name.ends_with(".bag")
}

/// `true` when `folder` is a rosbag2 bag.
pub fn is_bag_folder(folder: &dyn Folder) -> bool {
    folder.has(METADATA)
}

/// The demonstration of one `.mcap` file named `file` (its stem names the demonstration).
pub fn read_mcap_bag(file: &str, bytes: &[u8], topic: Option<&str>) -> Result<FileDemos> {
    refuse_other_bags(file)?;
    let stem = super::demos_json::stem(file);
    demonstration(file, &stem, &[(file.to_string(), bytes)], topic)
}

/// A `.db3` or `.bag` file, refused in words with the command that converts it.
fn refuse_other_bags(file: &str) -> Result<()> {
    let lower = file.to_ascii_lowercase();
    if lower.ends_with(".db3") {
        return Err(content(file, Problem::SqliteBag));
    }
    if lower.ends_with(".bag") {
        return Err(content(file, Problem::Ros1Bag));
    }
    Ok(())
}

/// The demonstration of a rosbag2 folder: the files `metadata.yaml` lists (its `.mcap` files
/// when it lists none), in order; a bag in SQLite storage is refused in words.
pub fn read_bag_folder(folder: &dyn Folder, topic: Option<&str>) -> Result<FileDemos> {
    let meta_file = folder.shown(METADATA);
    let meta = folder.read(METADATA)?;
    let meta = std::str::from_utf8(&meta).map_err(|_| content(&meta_file, Problem::NotUtf8))?;
    let (storage, mut files) = parse_metadata(meta);
    if storage.as_deref() == Some("sqlite3")
        || files
            .iter()
            .any(|f| f.to_ascii_lowercase().ends_with(".db3"))
    {
        return Err(content(&meta_file, Problem::SqliteBag));
    }
    if files.is_empty() {
        files = folder
            .files_in("")
            .into_iter()
            .filter(|f| f.to_ascii_lowercase().ends_with(".mcap"))
            .collect();
    }
    if files.is_empty() {
        return Err(content(
            &meta_file,
            Problem::Table("the bag lists no .mcap file, and the folder holds none".into()),
        ));
    }
    let mut read = Vec::with_capacity(files.len());
    for f in &files {
        let rel = join("", f);
        let bytes = folder.read(&rel)?;
        let shown = folder.shown(&rel);
        // rosbag2's file compression: each file one zstd stream
        let bytes = match f.to_ascii_lowercase().ends_with(".zstd") {
            true => {
                // at most what so many compressed bytes may unpack to, and said when more
                let most = super::mcap_file::unpacked_bound(bytes.len());
                let out = super::mcap_file::zstd(&bytes, most)
                    .map_err(|why| content(&shown, Problem::Mcap(why)))?;
                if out.len() as u64 > most {
                    return Err(content(
                        &shown,
                        Problem::Mcap(format!(
                            "it unpacks to more than {most} bytes from {}: more than primos \
                             unpacks from so little (a decompression bomb?)",
                            bytes.len()
                        )),
                    ));
                }
                out
            }
            false => bytes,
        };
        read.push((shown, bytes));
    }
    let name = folder
        .name()
        .trim_end_matches('/')
        .rsplit(['/', '\\'])
        .next()
        .unwrap_or("bag")
        .to_string();
    let read: Vec<(String, &[u8])> = read
        .iter()
        .map(|(f, b)| (f.clone(), b.as_slice()))
        .collect();
    demonstration(folder.name(), &name, &read, topic)
}

/// From `metadata.yaml`: `storage_identifier` and the `relative_file_paths` list (the two
/// fields read; the rest of the YAML is not needed).
fn parse_metadata(text: &str) -> (Option<String>, Vec<String>) {
    let unquote = |s: &str| s.trim().trim_matches(['"', '\'']).to_string();
    let mut storage = None;
    let mut files = Vec::new();
    let mut in_files: Option<usize> = None;
    for line in text.lines() {
        let indent = line.len() - line.trim_start().len();
        let trimmed = line.trim();
        if let Some(at) = in_files {
            match trimmed.strip_prefix("- ") {
                Some(item) if indent >= at => {
                    files.push(unquote(item));
                    continue;
                }
                _ => in_files = None,
            }
        }
        if let Some(v) = trimmed.strip_prefix("storage_identifier:") {
            storage = Some(unquote(v));
        } else if let Some(v) = trimmed.strip_prefix("relative_file_paths:") {
            let v = v.trim();
            if let Some(inline) = v.strip_prefix('[').and_then(|v| v.strip_suffix(']')) {
                files.extend(inline.split(',').map(unquote).filter(|s| !s.is_empty()));
            } else {
                in_files = Some(indent);
            }
        }
    }
    (storage, files)
}

/// The topic read: `--topic`, or the only JointState topic.
fn choose_topic<'a>(file: &str, channels: &'a [Channel], topic: Option<&str>) -> Result<&'a str> {
    let listed = || {
        let mut all: Vec<String> = channels
            .iter()
            .map(|c| format!("{} ({})", c.topic, c.schema))
            .collect();
        all.sort();
        all.dedup();
        match all.is_empty() {
            true => "none".to_string(),
            false => name_list(all.iter().map(String::as_str)),
        }
    };
    let mut states: Vec<&str> = channels
        .iter()
        .filter(|c| c.schema == JOINT_STATE)
        .map(|c| c.topic.as_str())
        .collect();
    states.sort();
    states.dedup();
    match (topic, states.as_slice()) {
        (Some(want), _) => match states.iter().find(|t| **t == want) {
            Some(t) => Ok(t),
            None => Err(content(
                file,
                Problem::UnknownTopic {
                    topic: want.to_string(),
                    topics: listed(),
                },
            )),
        },
        (None, [one]) => Ok(one),
        (None, []) => Err(content(file, Problem::NoJointState { topics: listed() })),
        (None, many) => Err(content(
            file,
            Problem::SeveralJointState {
                topics: name_list(many.iter().copied()),
            },
        )),
    }
}

/// One demonstration named `name` from the JointState messages of `files` (shown name, MCAP
/// bytes), in order.
fn demonstration(
    shown: &str,
    name: &str,
    files: &[(String, &[u8])],
    topic: Option<&str>,
) -> Result<FileDemos> {
    // each file read once: the messages of every JointState topic kept until one is chosen
    let mut channels: Vec<Channel> = Vec::new();
    let mut kept: Vec<(&str, String, Vec<Raw>)> = Vec::new();
    for (file, bytes) in files {
        let contents = read_mcap(bytes, |c| c.schema == JOINT_STATE)
            .map_err(|why| content(file, Problem::Mcap(why)))?;
        for (id, list) in contents.messages {
            if let Some(c) = contents.channels.get(&id) {
                kept.push((file.as_str(), c.topic.clone(), list));
            }
        }
        channels.extend(contents.channels.into_values());
    }
    let topic = choose_topic(shown, &channels, topic)?.to_string();
    let mut decoded = Vec::new();
    let mut per_file: Vec<(&str, Vec<Raw>)> = Vec::new();
    for (file, t, list) in kept {
        if t != topic {
            continue;
        }
        match per_file.last_mut() {
            Some((f, all)) if *f == file => all.extend(list),
            _ => per_file.push((file, list)),
        }
    }
    for (_, list) in &mut per_file {
        // a file's messages in log-time order (several channels of one topic interleave)
        list.sort_by_key(|(t, _)| *t);
    }
    // decoded in place: the joint names borrow the messages' bytes
    for (file, list) in &per_file {
        for (log_time, bytes) in list {
            let n = decoded.len() + 1;
            let state = decode_joint_state(bytes)
                .map_err(|why| content(file, Problem::Message { message: n, why }))?;
            decoded.push((*file, *log_time, state));
        }
    }
    frames(shown, name, &topic, decoded)
}

/// The columns of a topic's frames: every joint its messages name, in the order first named, and
/// each name's column; refused when none is named, or when frames × joints would pass what
/// primos reads at once.
fn joint_columns<'a>(
    shown: &str,
    topic: &str,
    messages: &'a [(&str, u64, super::cdr::JointState<'_>)],
) -> Result<(Vec<String>, HashMap<&'a str, usize>)> {
    let mut dofs: Vec<String> = Vec::new();
    let mut index: HashMap<&str, usize> = HashMap::new();
    // a topic's messages mostly name the same joints in the same order: each new list is
    // looked up once, not every message
    let mut seen: &[&str] = &[];
    for (_, _, s) in messages {
        if s.name.as_slice() == seen {
            continue;
        }
        for &n in &s.name {
            if !index.contains_key(n) {
                index.insert(n, dofs.len());
                dofs.push(n.to_string());
            }
        }
        seen = &s.name;
    }
    let d = dofs.len();
    if d == 0 {
        return Err(content(
            shown,
            Problem::Table(format!("the messages of {topic} name no joint")),
        ));
    }
    // a frame per message, a column per joint ever named: bounded before it is made
    let max = primos_math::sizes::MAX_VALUES;
    if messages.len().saturating_mul(d) > max {
        return Err(content(
            shown,
            Problem::Table(format!(
                "{} messages of {topic} name {d} joints between them: {} values, more than the \
                 {max} primos reads at once",
                messages.len(),
                messages.len().saturating_mul(d)
            )),
        ));
    }
    Ok((dofs, index))
}

/// Why a message's list of joint names cannot be read as columns (`slots`: each name's column):
/// a joint named twice (one position would be dropped), or an empty name.
fn bad_names(names: &[&str], slots: &[usize]) -> Option<String> {
    let mut sorted = slots.to_vec();
    sorted.sort_unstable();
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        let twice = names[slots.iter().position(|&x| x == w[0]).unwrap_or(0)];
        return Some(format!(
            "it names the joint '{twice}' twice: which position is meant?"
        ));
    }
    names
        .iter()
        .position(|j| j.trim().is_empty())
        .map(|k| format!("joint {k} of 'name' is empty: every joint needs a name"))
}

/// The frames of a topic's decoded messages (file, log time, state).
fn frames(
    shown: &str,
    name: &str,
    topic: &str,
    messages: Vec<(&str, u64, super::cdr::JointState<'_>)>,
) -> Result<FileDemos> {
    if messages.is_empty() {
        return Err(content(
            shown,
            Problem::Table(format!("the topic {topic} has no messages")),
        ));
    }
    let use_log_time = messages.iter().all(|(_, _, s)| s.stamp_ns == 0);
    let (dofs, index) = joint_columns(shown, topic, &messages)?;
    let d = dofs.len();
    let stamp = |log_time: u64, s: &super::cdr::JointState<'_>| match use_log_time {
        true => i128::from(log_time),
        false => i128::from(s.stamp_ns),
    };
    let first = stamp(messages[0].1, &messages[0].2);
    let mut t: Vec<f64> = Vec::with_capacity(messages.len());
    let mut last_ns: Option<i128> = None;
    let mut rows: Vec<f64> = Vec::with_capacity(messages.len() * d);
    let mut latest = vec![f64::NAN; d];
    // the columns of the last list of names seen (that of the message before, mostly)
    let (mut seen, mut slots): (&[&str], Vec<usize>) = (&[], Vec::new());
    for (n, (file, log_time, s)) in messages.iter().enumerate() {
        let at = |why: String| {
            content(
                file,
                Problem::Message {
                    message: n + 1,
                    why,
                },
            )
        };
        if s.name.len() != s.position.len() {
            return Err(at(format!(
                "'name' has {} entries but 'position' has {}",
                s.name.len(),
                s.position.len()
            )));
        }
        if s.name.as_slice() != seen {
            slots.clear();
            slots.extend(s.name.iter().map(|joint| index[joint]));
            if let Some(why) = bad_names(&s.name, &slots) {
                return Err(at(why));
            }
            seen = &s.name;
        }
        for ((joint, &p), &slot) in s.name.iter().zip(&s.position).zip(&slots) {
            if !p.is_finite() {
                return Err(at(format!(
                    "the position of '{joint}' is {p}, not a finite number"
                )));
            }
            latest[slot] = p;
        }
        let ns = stamp(*log_time, s);
        match last_ns {
            Some(prev) if ns == prev => {
                // the same instant as the frame before: it updates that frame
                let start = rows.len() - d;
                rows[start..].copy_from_slice(&latest);
                continue;
            }
            Some(prev) if ns < prev => {
                return Err(at(format!(
                    "its stamp is {} s before the message before it",
                    (prev - ns) as f64 / 1e9
                )));
            }
            _ => {}
        }
        last_ns = Some(ns);
        t.push((ns - first) as f64 / 1e9);
        rows.extend_from_slice(&latest);
    }
    // before a joint's first message, its first value
    for j in 0..d {
        let first_value = (0..t.len()).map(|r| rows[r * d + j]).find(|v| !v.is_nan());
        for r in 0..t.len() {
            if rows[r * d + j].is_nan() {
                rows[r * d + j] = first_value.unwrap_or(0.0);
            } else {
                break;
            }
        }
    }
    let q = DMatrix::from_row_slice(t.len(), d, &rows);
    let demo = Demonstration::new(name, t, q).map_err(|e| content(shown, Problem::Invalid(e)))?;
    Ok(FileDemos {
        file: shown.to_string(),
        dofs,
        demos: vec![demo],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metadata_gives_the_storage_and_the_files() {
        let text = "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n  \
                    relative_file_paths:\n    - run_0.mcap\n    - \"run_1.mcap\"\n  duration:\n    \
                    nanoseconds: 10\n";
        assert_eq!(
            parse_metadata(text),
            (
                Some("mcap".to_string()),
                vec!["run_0.mcap".to_string(), "run_1.mcap".to_string()]
            )
        );
        let (s, f) = parse_metadata("storage_identifier: sqlite3\nrelative_file_paths: [a.db3]\n");
        assert_eq!(
            (s.as_deref(), f.as_slice()),
            (Some("sqlite3"), ["a.db3".to_string()].as_slice())
        );
    }
}
