//! Fixtures of the LeRobot and ROS 2 bag readers' tests, written by the formats' own writers
//! (the `parquet` crate's, the `mcap` crate's): Parquet files, LeRobot v2.1 and v3.0 dataset
//! folders and MCAP bags, with the values they hold, to compare with what primos reads.
use std::sync::Arc;

use parquet::basic::Compression;
use parquet::data_type::{ByteArrayType, DoubleType, FloatType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use primos::io::thrift::{self, Value};

/// A step to a node of a Thrift tree: a struct's field, or a list's element.
#[derive(Clone, Copy)]
pub enum Step {
    F(i16),
    I(usize),
}

/// The node at `path` under `v`.
pub fn node<'a>(v: &'a mut Value, path: &[Step]) -> &'a mut Value {
    path.iter().fold(v, |v, step| match *step {
        Step::F(id) => v.field_mut(id).expect("a field on the path"),
        Step::I(i) => &mut v.list_mut().expect("a list on the path")[i],
    })
}

/// Sets the whole number at `path` (keeping its width).
pub fn set(v: &mut Value, path: &[Step], to: i64) {
    let n = node(v, path);
    *n = match n {
        Value::I32(_) => Value::I32(to as i32),
        Value::I64(_) => Value::I64(to),
        other => panic!("not a number: {other:?}"),
    };
}

/// The footer of the Parquet file `bytes` as a tree, and the byte it starts at.
pub fn footer(bytes: &[u8]) -> (Value, usize) {
    let n = bytes.len();
    let size = u32::from_le_bytes(bytes[n - 8..n - 4].try_into().unwrap()) as usize;
    let start = n - 8 - size;
    (thrift::read_struct(&bytes[start..n - 8]).unwrap().0, start)
}

/// `bytes` with the footer `edit` makes of its footer.
pub fn edit_footer(bytes: &[u8], edit: impl FnOnce(&mut Value)) -> Vec<u8> {
    let (mut f, start) = footer(bytes);
    edit(&mut f);
    let new = thrift::write(&f);
    let mut out = bytes[..start].to_vec();
    out.extend_from_slice(&new);
    out.extend_from_slice(&(new.len() as u32).to_le_bytes());
    out.extend_from_slice(b"PAR1");
    out
}

/// The first page header of column chunk 0 of row group 0 (the dictionary page where there is
/// one): the header, where it starts and its length.
pub fn first_page(bytes: &[u8]) -> (Value, usize, usize) {
    let (mut f, _) = footer(bytes);
    let meta = node(
        &mut f,
        &[Step::F(4), Step::I(0), Step::F(1), Step::I(0), Step::F(3)],
    );
    let at = meta
        .field(11)
        .or(meta.field(9))
        .and_then(Value::int)
        .unwrap() as usize;
    let (header, len) = thrift::read_struct(&bytes[at..]).unwrap();
    (header, at, len)
}

/// `bytes` (one row group, one column) with the page header at `at`, `len` bytes long, replaced
/// by `header`: the chunk's sizes and every offset past it in the footer moved along.
pub fn replace_page_header(bytes: &[u8], at: usize, len: usize, header: &Value) -> Vec<u8> {
    let new = thrift::write(header);
    let delta = new.len() as i64 - len as i64;
    let mut out = bytes[..at].to_vec();
    out.extend_from_slice(&new);
    out.extend_from_slice(&bytes[at + len..]);
    edit_footer(&out, |f| {
        let group = node(f, &[Step::F(4), Step::I(0)]);
        let shift = |v: &mut Value, ids: &[i16]| {
            for id in ids {
                if let Some(x) = v.field(*id).and_then(Value::int)
                    && x > at as i64
                {
                    set(v, &[Step::F(*id)], x + delta);
                }
            }
        };
        for id in [2, 6] {
            if let Some(x) = group.field(id).and_then(Value::int) {
                set(group, &[Step::F(id)], x + delta);
            }
        }
        shift(group, &[5]);
        let chunk = node(group, &[Step::F(1), Step::I(0)]);
        shift(chunk, &[2, 4, 6]);
        let meta = node(chunk, &[Step::F(3)]);
        shift(meta, &[9, 10, 11, 14]);
        for id in [6, 7] {
            let x = meta.field(id).and_then(Value::int).unwrap();
            set(meta, &[Step::F(id)], x + delta);
        }
    })
}

/// One column of a test file.
pub enum Col {
    Int64(&'static str, Vec<i64>),
    Float(&'static str, Vec<f32>),
    /// a LIST of float (pyarrow's layout: `list.element`)
    FloatList(&'static str, Vec<Vec<f32>>),
    DoubleList(&'static str, Vec<Vec<f64>>),
    StringList(&'static str, Vec<Vec<String>>),
}

fn schema_of(c: &Col) -> String {
    let list = |name: &str, ty: &str| {
        let (ty, annotation) = ty.split_once(' ').unwrap_or((ty, ""));
        format!(
            "optional group {name} (LIST) {{ repeated group list {{ optional {ty} element {annotation}; }} }}"
        )
    };
    match c {
        Col::Int64(n, _) => format!("optional int64 {n};"),
        Col::Float(n, _) => format!("optional float {n};"),
        Col::FloatList(n, _) => list(n, "float"),
        Col::DoubleList(n, _) => list(n, "double"),
        Col::StringList(n, _) => list(n, "binary (UTF8)"),
    }
}

/// Levels of lists of optional elements in an optional list (max def 3, rep 1).
fn list_levels<T>(rows: &[Vec<T>]) -> (Vec<i16>, Vec<i16>) {
    let (mut def, mut rep) = (Vec::new(), Vec::new());
    for row in rows {
        if row.is_empty() {
            def.push(1);
            rep.push(0);
        }
        for i in 0..row.len() {
            def.push(3);
            rep.push(if i == 0 { 0 } else { 1 });
        }
    }
    (def, rep)
}

/// A Parquet file of `columns` in `groups` row groups (rows split evenly), `compression`.
pub fn parquet(columns: &[Col], groups: usize, compression: Compression) -> Vec<u8> {
    let schema = format!(
        "message schema {{ {} }}",
        columns.iter().map(schema_of).collect::<Vec<_>>().join(" ")
    );
    let schema = Arc::new(parse_message_type(&schema).unwrap());
    let props = Arc::new(
        WriterProperties::builder()
            .set_compression(compression)
            .build(),
    );
    let rows = match &columns[0] {
        Col::Int64(_, v) => v.len(),
        Col::Float(_, v) => v.len(),
        Col::FloatList(_, v) => v.len(),
        Col::DoubleList(_, v) => v.len(),
        Col::StringList(_, v) => v.len(),
    };
    let mut out = Vec::new();
    let mut w = SerializedFileWriter::new(&mut out, schema, props).unwrap();
    let per = rows.div_ceil(groups.max(1)).max(1);
    let mut start = 0;
    while start < rows {
        let end = (start + per).min(rows);
        let mut g = w.next_row_group().unwrap();
        for c in columns {
            let mut cw = g.next_column().unwrap().unwrap();
            match c {
                Col::Int64(_, v) => {
                    let def = vec![1; end - start];
                    cw.typed::<Int64Type>()
                        .write_batch(&v[start..end], Some(&def), None)
                        .unwrap();
                }
                Col::Float(_, v) => {
                    let def = vec![1; end - start];
                    cw.typed::<FloatType>()
                        .write_batch(&v[start..end], Some(&def), None)
                        .unwrap();
                }
                Col::FloatList(_, v) => {
                    let (def, rep) = list_levels(&v[start..end]);
                    let flat: Vec<f32> = v[start..end].concat();
                    cw.typed::<FloatType>()
                        .write_batch(&flat, Some(&def), Some(&rep))
                        .unwrap();
                }
                Col::DoubleList(_, v) => {
                    let (def, rep) = list_levels(&v[start..end]);
                    let flat: Vec<f64> = v[start..end].concat();
                    cw.typed::<DoubleType>()
                        .write_batch(&flat, Some(&def), Some(&rep))
                        .unwrap();
                }
                Col::StringList(_, v) => {
                    let (def, rep) = list_levels(&v[start..end]);
                    let flat: Vec<parquet::data_type::ByteArray> = v[start..end]
                        .iter()
                        .flatten()
                        .map(|s| s.as_str().into())
                        .collect();
                    cw.typed::<ByteArrayType>()
                        .write_batch(&flat, Some(&def), Some(&rep))
                        .unwrap();
                }
            }
            cw.close().unwrap();
        }
        g.close().unwrap();
        start = end;
    }
    w.close().unwrap();
    out
}

/// One LeRobot episode of a fixture: float32 time and values, as LeRobot records them.
#[derive(Debug, Clone)]
pub struct Episode {
    pub index: u64,
    pub task: String,
    pub t: Vec<f32>,
    /// a row per frame, a value per DoF
    pub state: Vec<Vec<f32>>,
}

impl Episode {
    /// The `action` feature of the fixtures: the state doubled, plus one.
    pub fn action(&self) -> Vec<Vec<f32>> {
        self.state
            .iter()
            .map(|r| r.iter().map(|v| 2.0 * v + 1.0).collect())
            .collect()
    }
}

/// `count` episodes of `frames` frames × `dofs` DoFs at 30 fps, different smooth movements,
/// tasks alternating "pick" and "place".
pub fn episodes(count: usize, frames: usize, dofs: usize) -> Vec<Episode> {
    (0..count)
        .map(|e| Episode {
            index: e as u64,
            task: if e % 2 == 0 { "pick" } else { "place" }.to_string(),
            t: (0..frames).map(|f| f as f32 / 30.0).collect(),
            state: (0..frames)
                .map(|f| {
                    let z = f as f32 / (frames - 1) as f32;
                    (0..dofs)
                        .map(|j| {
                            (1.0 + 0.1 * e as f32) * (3.0 * z + j as f32).sin() * 40.0 + j as f32
                        })
                        .collect()
                })
                .collect(),
        })
        .collect()
}

/// The same episode as a CSV file primos reads (every float32 widened, written exactly).
pub fn episode_csv(e: &Episode, names: &[&str]) -> String {
    let mut out = format!("t,{}\n", names.join(","));
    for (t, row) in e.t.iter().zip(&e.state) {
        out.push_str(&f64::from(*t).to_string());
        for v in row {
            out.push(',');
            out.push_str(&f64::from(*v).to_string());
        }
        out.push('\n');
    }
    out
}

fn info_json(
    version: &str,
    data_path: &str,
    names: &serde_json::Value,
    dofs: usize,
    total: usize,
) -> String {
    serde_json::json!({
        "codebase_version": version,
        "robot_type": "so101_follower",
        "total_episodes": total,
        "chunks_size": 1000,
        "fps": 30,
        "data_path": data_path,
        "features": {
            "action": {"dtype": "float32", "shape": [dofs], "names": names},
            "observation.state": {"dtype": "float32", "shape": [dofs], "names": names},
            "observation.images.front": {"dtype": "video", "shape": [480, 640, 3], "names": ["height", "width", "channels"]},
            "timestamp": {"dtype": "float32", "shape": [1], "names": null},
            "frame_index": {"dtype": "int64", "shape": [1], "names": null},
            "episode_index": {"dtype": "int64", "shape": [1], "names": null},
            "index": {"dtype": "int64", "shape": [1], "names": null},
            "task_index": {"dtype": "int64", "shape": [1], "names": null}
        }
    })
    .to_string()
}

fn data_columns(eps: &[&Episode], first_index: i64) -> Vec<Col> {
    let rows: usize = eps.iter().map(|e| e.t.len()).sum();
    Vec::from([
        Col::FloatList("action", eps.iter().flat_map(|e| e.action()).collect()),
        Col::FloatList(
            "observation.state",
            eps.iter().flat_map(|e| e.state.clone()).collect(),
        ),
        Col::Float("timestamp", eps.iter().flat_map(|e| e.t.clone()).collect()),
        Col::Int64(
            "frame_index",
            eps.iter()
                .flat_map(|e| (0..e.t.len() as i64).collect::<Vec<_>>())
                .collect(),
        ),
        Col::Int64(
            "episode_index",
            eps.iter()
                .flat_map(|e| vec![e.index as i64; e.t.len()])
                .collect(),
        ),
        Col::Int64("index", (first_index..first_index + rows as i64).collect()),
        Col::Int64(
            "task_index",
            eps.iter()
                .flat_map(|e| vec![(e.index % 2) as i64; e.t.len()])
                .collect(),
        ),
    ])
}

fn write(path: &std::path::Path, bytes: &[u8]) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap();
}

/// A LeRobot v2.1 dataset in `dir`: one Parquet file per episode, `meta/episodes.jsonl`.
pub fn write_lerobot_v21(
    dir: &std::path::Path,
    names: &serde_json::Value,
    eps: &[Episode],
    compression: Compression,
) {
    let dofs = eps[0].state[0].len();
    let path = "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet";
    write(
        &dir.join("meta/info.json"),
        info_json("v2.1", path, names, dofs, eps.len()).as_bytes(),
    );
    let mut jsonl = String::new();
    let mut first = 0;
    for e in eps {
        jsonl.push_str(&format!(
            "{{\"episode_index\": {}, \"tasks\": [\"{}\"], \"length\": {}}}\n",
            e.index,
            e.task,
            e.t.len()
        ));
        let bytes = parquet(&data_columns(&[e], first), 1, compression);
        first += e.t.len() as i64;
        write(
            &dir.join(format!(
                "data/chunk-{:03}/episode_{:06}.parquet",
                e.index / 1000,
                e.index
            )),
            &bytes,
        );
    }
    write(&dir.join("meta/episodes.jsonl"), jsonl.as_bytes());
    write(
        &dir.join("meta/tasks.jsonl"),
        b"{\"task_index\": 0, \"task\": \"pick\"}\n{\"task_index\": 1, \"task\": \"place\"}\n",
    );
}

/// A LeRobot v3.0 dataset in `dir`: `per_file` episodes per data file (row groups of
/// `group_rows` rows), the episodes' metadata in files of `per_meta` episodes.
pub fn write_lerobot_v30(
    dir: &std::path::Path,
    names: &serde_json::Value,
    eps: &[Episode],
    per_file: usize,
    per_meta: usize,
    compression: Compression,
) {
    let dofs = eps[0].state[0].len();
    let path = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet";
    write(
        &dir.join("meta/info.json"),
        info_json("v3.0", path, names, dofs, eps.len()).as_bytes(),
    );
    let mut first = 0i64;
    let mut meta_rows: Vec<(i64, i64, i64, i64, i64, String)> = Vec::new();
    for (f, group) in eps.chunks(per_file).enumerate() {
        let refs: Vec<&Episode> = group.iter().collect();
        let rows: usize = group.iter().map(|e| e.t.len()).sum();
        let bytes = parquet(
            &data_columns(&refs, first),
            (rows / 500).max(1),
            compression,
        );
        write(
            &dir.join(format!("data/chunk-000/file-{f:03}.parquet")),
            &bytes,
        );
        for e in group {
            let n = e.t.len() as i64;
            meta_rows.push((
                e.index as i64,
                0,
                f as i64,
                first,
                first + n,
                e.task.clone(),
            ));
            first += n;
        }
    }
    for (m, rows) in meta_rows.chunks(per_meta).enumerate() {
        let bytes = parquet(
            &[
                Col::Int64("episode_index", rows.iter().map(|r| r.0).collect()),
                Col::Int64("data/chunk_index", rows.iter().map(|r| r.1).collect()),
                Col::Int64("data/file_index", rows.iter().map(|r| r.2).collect()),
                Col::Int64("dataset_from_index", rows.iter().map(|r| r.3).collect()),
                Col::Int64("dataset_to_index", rows.iter().map(|r| r.4).collect()),
                Col::StringList("tasks", rows.iter().map(|r| vec![r.5.clone()]).collect()),
                Col::Int64("length", rows.iter().map(|r| r.4 - r.3).collect()),
            ],
            1,
            compression,
        );
        write(
            &dir.join(format!("meta/episodes/chunk-000/file-{m:03}.parquet")),
            &bytes,
        );
    }
}

/// One JointState message of a bag fixture.
#[derive(Debug, Clone)]
pub struct JointMsg {
    pub sec: i32,
    pub nanosec: u32,
    pub names: Vec<String>,
    pub position: Vec<f64>,
}

const JOINT_STATE_MSG: &str = "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n";

/// An MCAP file of JointState messages on `topic` (log time = stamp) plus one other topic,
/// chunked with `compression`, written by the `mcap` crate.
pub fn write_mcap(
    topics: &[(&str, &[JointMsg])],
    compression: Option<mcap::Compression>,
) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::WriteOptions::new()
            .compression(compression)
            .chunk_size(Some(4096))
            .profile("ros2")
            .create(&mut out)
            .unwrap();
        let schema = w
            .add_schema(
                "sensor_msgs/msg/JointState",
                "ros2msg",
                JOINT_STATE_MSG.as_bytes(),
            )
            .unwrap();
        let other = w
            .add_schema("std_msgs/msg/String", "ros2msg", b"string data\n")
            .unwrap();
        let chatter = w
            .add_channel(other, "/chatter", "cdr", &Default::default())
            .unwrap();
        let mut seq = 0;
        for (topic, msgs) in topics {
            let channel = w
                .add_channel(schema, topic, "cdr", &Default::default())
                .unwrap();
            for m in *msgs {
                let names: Vec<&str> = m.names.iter().map(String::as_str).collect();
                let data = primos::io::cdr::encode_joint_state(
                    m.sec,
                    m.nanosec,
                    "base",
                    &names,
                    &m.position,
                    &[],
                );
                let time = (m.sec as i64 * 1_000_000_000 + m.nanosec as i64).max(0) as u64;
                seq += 1;
                w.write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: channel,
                        sequence: seq,
                        log_time: time,
                        publish_time: time,
                    },
                    &data,
                )
                .unwrap();
                w.write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: chatter,
                        sequence: seq,
                        log_time: time,
                        publish_time: time,
                    },
                    &[0, 1, 0, 0, 3, 0, 0, 0, b'h', b'i', 0],
                )
                .unwrap();
            }
        }
        w.finish().unwrap();
    }
    out.into_inner()
}

/// `frames` messages of `joints` joints at 100 Hz from 12.5 s, smooth values.
pub fn joint_messages(frames: usize, joints: &[&str], phase: f64) -> Vec<JointMsg> {
    (0..frames)
        .map(|f| {
            let ns = 12_500_000_000i64 + f as i64 * 10_000_000;
            JointMsg {
                sec: (ns / 1_000_000_000) as i32,
                nanosec: (ns % 1_000_000_000) as u32,
                names: joints.iter().map(|s| s.to_string()).collect(),
                position: (0..joints.len())
                    .map(|j| (f as f64 * 0.05 + j as f64 + phase).sin())
                    .collect(),
            }
        })
        .collect()
}

/// A rosbag2 folder `dir` holding `mcap` as `name_0.mcap`, with its metadata.yaml.
pub fn write_bag_folder(dir: &std::path::Path, mcap: &[u8]) {
    let name = dir.file_name().unwrap().to_str().unwrap();
    write(&dir.join(format!("{name}_0.mcap")), mcap);
    write(
        &dir.join("metadata.yaml"),
        format!(
            "rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: mcap\n  \
             duration:\n    nanoseconds: 1\n  relative_file_paths:\n    - {name}_0.mcap\n  \
             compression_format: \"\"\n"
        )
        .as_bytes(),
    );
}
