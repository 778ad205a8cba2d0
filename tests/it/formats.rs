//! The readers of SPEC §11 against fixtures the formats' own writers made: Parquet columns,
//! LeRobot v2.1 and v3.0 datasets (every value and time stamp, against the same data as CSV),
//! ROS 2 bags (MCAP uncompressed, lz4, zstd; rosbag2 folders), and each bad input in words.

use std::path::{Path, PathBuf};

use parquet::basic::Compression;
use primos::io::files::load_dataset_with;
use primos::io::parquet_table::ParquetFile;
use primos::io::thrift::{self, Value};
use primos::io::{EpisodeSet, ReadOptions};
use primos::math::Dataset;

use crate::common::formats::*;

const NAMES: [&str; 3] = ["shoulder_pan.pos", "elbow_flex.pos", "gripper.pos"];

fn names() -> serde_json::Value {
    serde_json::json!(NAMES)
}

fn load(paths: &[PathBuf], options: &ReadOptions) -> Result<Dataset, String> {
    load_dataset_with(paths, None, options, &primos::io::files::Inputs::new())
        .map_err(|e| e.to_string())
}

/// The same episodes as one CSV file each in `dir`.
fn csv_folder(dir: &Path, eps: &[Episode]) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    for e in eps {
        std::fs::write(
            dir.join(format!("episode_{:06}.csv", e.index)),
            episode_csv(e, &NAMES),
        )
        .unwrap();
    }
    dir.to_path_buf()
}

/// Every name, time stamp and value of `a` equals `b`'s, bit for bit.
fn same_data(a: &Dataset, b: &Dataset) {
    assert_eq!(a.dofs(), b.dofs());
    assert_eq!(a.len(), b.len());
    for (x, y) in a.demos().iter().zip(b.demos()) {
        assert_eq!(x.name(), y.name());
        assert_eq!(x.t(), y.t(), "{}", x.name());
        assert_eq!(x.q(), y.q(), "{}", x.name());
    }
}

#[test]
fn reads_flat_and_list_columns_over_row_groups_and_codecs() {
    let state: Vec<Vec<f32>> = (0..7)
        .map(|r| (0..3).map(|j| r as f32 * 0.1 + j as f32 / 3.0).collect())
        .collect();
    for compression in [
        Compression::UNCOMPRESSED,
        Compression::SNAPPY,
        Compression::LZ4_RAW,
        Compression::GZIP(Default::default()),
        Compression::BROTLI(Default::default()),
    ] {
        let bytes = parquet(
            &[
                Col::Int64("episode_index", vec![0, 0, 0, 1, 1, 1, 1]),
                Col::Float("timestamp", (0..7).map(|r| r as f32 / 30.0).collect()),
                Col::FloatList("observation.state", state.clone()),
                Col::StringList(
                    "tasks",
                    (0..7).map(|r| vec![format!("task {r}"); r % 2]).collect(),
                ),
            ],
            3,
            compression,
        );
        let f = ParquetFile::open("x.parquet", bytes).unwrap();
        assert_eq!(f.rows(), 7);
        assert_eq!(
            f.names(),
            ["episode_index", "timestamp", "observation.state", "tasks"]
        );
        assert_eq!(
            f.ints("episode_index").unwrap().unwrap(),
            [0, 0, 0, 1, 1, 1, 1]
        );
        let t = f.float_lists("timestamp").unwrap().unwrap();
        assert_eq!(t.values[4], f64::from(4.0f32 / 30.0), "{compression:?}");
        let s = f.float_lists("observation.state").unwrap().unwrap();
        assert_eq!(s.rows(), 7);
        for (r, row) in state.iter().enumerate() {
            let widened: Vec<f64> = row.iter().map(|&v| f64::from(v)).collect();
            assert_eq!(s.row(r), widened.as_slice());
        }
        let tasks = f.string_lists("tasks").unwrap().unwrap();
        assert_eq!(tasks.row(0), [] as [String; 0]);
        assert_eq!(tasks.row(3), ["task 3".to_string()]);
        assert!(f.float_lists("action").unwrap().is_none());
        let e = f.ints("observation.state").unwrap_err().to_string();
        assert!(e.contains("not whole numbers"), "{e}");
    }
}

#[test]
fn damaged_files_are_errors_in_words() {
    let bytes = parquet(
        &[Col::DoubleList("q", vec![vec![1.0, 2.0]; 50])],
        1,
        Compression::SNAPPY,
    );
    let e = ParquetFile::open("cut.parquet", bytes[..bytes.len() / 2].to_vec())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.starts_with("cut.parquet: not a readable Parquet file"),
        "{e}"
    );
    let e = ParquetFile::open("text.parquet", b"t,x\n0,1\n".to_vec())
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("not a readable Parquet file"), "{e}");
    // a damaged page: every byte of the data section flipped in turn must never panic
    for i in 4..bytes.len().min(400) {
        let mut b = bytes.clone();
        b[i] ^= 0x5a;
        if let Ok(f) = ParquetFile::open("flip.parquet", b) {
            let _ = f.float_lists("q");
        }
    }
}

/// What reading every column of Parquet `bytes` gives: the error's words, or the values of `q`.
fn read_q(bytes: Vec<u8>) -> Result<Vec<f64>, String> {
    let f = ParquetFile::open("edited.parquet", bytes).map_err(|e| e.to_string())?;
    let q = f.float_lists("q").map_err(|e| e.to_string())?.unwrap();
    Ok(q.values)
}

fn q_file(compression: Compression) -> (Vec<u8>, Vec<f64>) {
    let rows: Vec<Vec<f64>> = (0..50).map(|r| vec![r as f64 * 0.5, -1.25]).collect();
    let values = rows.iter().flatten().copied().collect();
    (
        parquet(&[Col::DoubleList("q", rows)], 1, compression),
        values,
    )
}

#[test]
fn the_footer_editor_writes_back_the_same_bytes() {
    let (bytes, values) = q_file(Compression::SNAPPY);
    assert_eq!(edit_footer(&bytes, |_| {}), bytes);
    let (header, at, len) = first_page(&bytes);
    assert_eq!(replace_page_header(&bytes, at, len, &header), bytes);
    assert_eq!(read_q(bytes).unwrap(), values);
}

#[test]
fn what_a_footer_claims_is_held_to_the_file() {
    use Step::{F, I};
    let (bytes, _) = q_file(Compression::SNAPPY);
    let chunk_meta = [F(4), I(0), F(1), I(0), F(3)];
    // a negative total_compressed_size (the crate panics: "column start and length should not
    // be negative")
    let e = read_q(edit_footer(&bytes, |f| {
        set(f, &[&chunk_meta[..], &[F(7)]].concat(), -5)
    }))
    .unwrap_err();
    assert!(
        e.contains("edited.parquet: row group 0, column 'q': its data are said to lie at bytes"),
        "{e}"
    );
    // a chunk past the file's end
    let e = read_q(edit_footer(&bytes, |f| {
        set(f, &[&chunk_meta[..], &[F(7)]].concat(), 1 << 40)
    }))
    .unwrap_err();
    assert!(e.contains("its data are said to lie at bytes"), "{e}");
    // a row group claiming 10^12 rows: read until it runs out, the claim never allocated for
    let e = read_q(edit_footer(&bytes, |f| {
        set(f, &[F(3)], 1_000_000_000_000);
        set(f, &[F(4), I(0), F(3)], 1_000_000_000_000);
    }))
    .unwrap_err();
    assert!(
        e.contains("row group 0 says it has 1000000000000 rows but holds 50"),
        "{e}"
    );
    // the schema says int64 where the chunk holds doubles: their bits would be read as integers
    let e = read_q(edit_footer(&bytes, |f| {
        let leaf = node(f, &[F(2)])
            .list()
            .unwrap()
            .iter()
            .position(|el| el.field(4) == Some(&Value::Binary(b"element".to_vec())))
            .unwrap();
        set(f, &[F(2), I(leaf), F(1)], 2);
    }))
    .unwrap_err();
    assert!(
        e.contains("the schema says its values are INT64, its column chunk says DOUBLE"),
        "{e}"
    );
}

#[test]
fn what_a_page_claims_is_held_to_its_bytes() {
    let (bytes, _) = q_file(Compression::SNAPPY);
    let (header, at, len) = first_page(&bytes);
    assert!(
        header.field(7).is_some(),
        "the first page is the dictionary"
    );
    // a dictionary page claiming 2^31 - 1 values (the crate sets 16 GB aside for them)
    let mut h = header.clone();
    *node(&mut h, &[Step::F(7), Step::F(1)]) = Value::I32(i32::MAX);
    let e = read_q(replace_page_header(&bytes, at, len, &h)).unwrap_err();
    assert!(
        e.contains("its dictionary page says it holds 2147483647 values, more than its"),
        "{e}"
    );
    // a page that says it unpacks to 2 GB
    let mut h = header.clone();
    *node(&mut h, &[Step::F(2)]) = Value::I32(i32::MAX);
    let e = read_q(replace_page_header(&bytes, at, len, &h)).unwrap_err();
    assert!(
        e.contains("says it unpacks to 2147483647, more than 1024 times"),
        "{e}"
    );
}

#[test]
fn a_page_whose_bytes_differ_from_its_crc_is_refused() {
    let (bytes, values) = q_file(Compression::UNCOMPRESSED);
    let (mut header, at, len) = first_page(&bytes);
    let size = header.field(3).and_then(Value::int).unwrap() as usize;
    let page = at + len..at + len + size;
    let crc = crc32fast::hash(&bytes[page]);
    let Value::Struct(fields) = &mut header else {
        unreachable!()
    };
    fields.insert(3, (4, Value::I32(crc as i32)));
    let with_crc = replace_page_header(&bytes, at, len, &header);
    assert_eq!(read_q(with_crc.clone()).unwrap(), values, "the right CRC");
    // one bit of the dictionary's first double flipped: another number, without a CRC
    let new_len = thrift::write(&header).len();
    let mut flipped = with_crc;
    flipped[at + new_len] ^= 0x10;
    let e = read_q(flipped).unwrap_err();
    assert!(
        e.contains("a page's checksum (CRC) does not match its bytes: the file is damaged"),
        "{e}"
    );
}

#[test]
fn a_file_too_short_for_its_footer_is_said_in_words() {
    let e = ParquetFile::open("short.parquet", b"PAR1PAR1".to_vec())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("short.parquet: not a readable Parquet file: it is cut short, or not Parquet"),
        "{e}"
    );
    assert!(!e.contains("EOF"), "{e}");
}

#[test]
fn lerobot_v21_and_v30_read_every_value_and_time_like_the_same_csv() {
    let dir = tempfile::tempdir().unwrap();
    let eps = episodes(7, 40, 3);
    let csv = load(
        &[csv_folder(&dir.path().join("csv"), &eps)],
        &ReadOptions::default(),
    )
    .unwrap();
    let v21 = dir.path().join("v21");
    write_lerobot_v21(&v21, &names(), &eps, Compression::SNAPPY);
    let v30 = dir.path().join("v30");
    // 3 episodes per data file, the episodes' metadata over 3 files
    write_lerobot_v30(&v30, &names(), &eps, 3, 3, Compression::SNAPPY);
    for set in [&v21, &v30] {
        let read = load(std::slice::from_ref(set), &ReadOptions::default()).unwrap();
        same_data(&read, &csv);
        assert_eq!(read.dofs(), NAMES);
        let tasks: Vec<Option<&str>> = read.demos().iter().map(|d| d.task()).collect();
        assert_eq!(tasks[..3], [Some("pick"), Some("place"), Some("pick")]);
        // the first time stamp is the float32 1/30 widened, exactly
        assert_eq!(read.demos()[0].t()[1], f64::from(1.0f32 / 30.0));
    }
}

#[test]
fn lerobot_keys_episodes_tasks_and_names() {
    let dir = tempfile::tempdir().unwrap();
    let eps = episodes(6, 20, 3);
    let set = dir.path().join("v30");
    write_lerobot_v30(
        &set,
        &serde_json::json!({"motors": NAMES}),
        &eps,
        4,
        10,
        Compression::LZ4_RAW,
    );
    let options = ReadOptions {
        lerobot_key: Some("action".into()),
        episodes: Some(EpisodeSet::parse("1-3,5").unwrap()),
        ..Default::default()
    };
    let read = load(std::slice::from_ref(&set), &options).unwrap();
    let names: Vec<&str> = read.demos().iter().map(|d| d.name()).collect();
    assert_eq!(
        names,
        [
            "episode_000001",
            "episode_000002",
            "episode_000003",
            "episode_000005"
        ]
    );
    assert_eq!(read.dofs(), NAMES);
    let action = eps[5].action();
    assert_eq!(read.demos()[3].q()[(7, 2)], f64::from(action[7][2]));
    let place = ReadOptions {
        task: Some("place".into()),
        ..Default::default()
    };
    let read = load(std::slice::from_ref(&set), &place).unwrap();
    assert_eq!(read.len(), 3);
    assert!(read.demos().iter().all(|d| d.task() == Some("place")));
    let none = ReadOptions {
        task: Some("pour".into()),
        ..Default::default()
    };
    let e = load(std::slice::from_ref(&set), &none).unwrap_err();
    assert!(
        e.contains("no episode chosen has the task 'pour' (the tasks: pick, place)"),
        "{e}"
    );
    // names null: KEY_0, KEY_1, …
    let v21 = dir.path().join("v21");
    write_lerobot_v21(
        &v21,
        &serde_json::Value::Null,
        &eps[..2],
        Compression::UNCOMPRESSED,
    );
    let read = load(std::slice::from_ref(&v21), &ReadOptions::default()).unwrap();
    assert_eq!(
        read.dofs(),
        [
            "observation.state_0",
            "observation.state_1",
            "observation.state_2"
        ]
    );
}

#[test]
fn bad_lerobot_datasets_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let eps = episodes(3, 20, 3);
    let fresh = |name: &str| {
        let set = dir.path().join(name);
        write_lerobot_v30(&set, &names(), &eps, 2, 10, Compression::SNAPPY);
        set
    };
    let err = |set: &PathBuf, options: &ReadOptions| {
        load(std::slice::from_ref(set), options).unwrap_err()
    };
    // a key that is not there: the float vector features listed
    let set = fresh("key");
    let e = err(
        &set,
        &ReadOptions {
            lerobot_key: Some("effort".into()),
            ..Default::default()
        },
    );
    assert!(e.contains("meta/info.json: there is no float vector feature 'effort' (the float vector features: action, observation.state, timestamp)"), "{e}");
    // a data file the metadata names, missing
    let set = fresh("missing");
    std::fs::remove_file(set.join("data/chunk-000/file-001.parquet")).unwrap();
    let e = err(&set, &ReadOptions::default());
    assert!(
        e.contains("data/chunk-000/file-001.parquet") && e.contains("cannot read it"),
        "{e}"
    );
    // a truncated data file
    let set = fresh("cut");
    let f = set.join("data/chunk-000/file-000.parquet");
    let bytes = std::fs::read(&f).unwrap();
    std::fs::write(&f, &bytes[..bytes.len() * 2 / 3]).unwrap();
    let e = err(&set, &ReadOptions::default());
    assert!(
        e.contains("file-000.parquet: not a readable Parquet file"),
        "{e}"
    );
    // another version
    let set = fresh("version");
    let info = std::fs::read_to_string(set.join("meta/info.json")).unwrap();
    std::fs::write(set.join("meta/info.json"), info.replace("v3.0", "v1.6")).unwrap();
    let e = err(&set, &ReadOptions::default());
    assert!(
        e.contains("codebase_version 'v1.6' is not a LeRobot version primos reads"),
        "{e}"
    );
    // NaN in the values: the file and the episode named
    let set = dir.path().join("nan");
    let mut bad = eps.clone();
    bad[1].state[4][1] = f32::NAN;
    write_lerobot_v21(&set, &names(), &bad, Compression::SNAPPY);
    let e = err(&set, &ReadOptions::default());
    assert!(
        e.contains("episode_000001.parquet (episode_000001)") && e.contains("finite"),
        "{e}"
    );
    // episodes that keep none
    let e = err(
        &set,
        &ReadOptions {
            episodes: Some(EpisodeSet::parse("10-20").unwrap()),
            ..Default::default()
        },
    );
    assert!(e.contains("--episodes keeps none of the 3 episodes"), "{e}");
    // v2.1: a data_path that names one file for every episode, an episode listed twice, a
    // length the data do not have — each refused, none read as something else
    let set = dir.path().join("v21");
    write_lerobot_v21(&set, &names(), &eps, Compression::SNAPPY);
    let info = std::fs::read_to_string(set.join("meta/info.json")).unwrap();
    let one_file = info.replace("episode_{episode_index:06d}", "episode_000000");
    std::fs::write(set.join("meta/info.json"), &one_file).unwrap();
    let e = err(&set, &ReadOptions::default());
    assert!(
        e.contains("it holds rows of episode 0, but is read as episode 1's"),
        "{e}"
    );
    std::fs::write(set.join("meta/info.json"), &info).unwrap();
    let jsonl = std::fs::read_to_string(set.join("meta/episodes.jsonl")).unwrap();
    let first = jsonl.lines().next().unwrap().to_string();
    std::fs::write(set.join("meta/episodes.jsonl"), format!("{jsonl}{first}\n")).unwrap();
    let e = err(&set, &ReadOptions::default());
    assert!(
        e.contains("line 4") && e.contains("episode 0 is listed twice"),
        "{e}"
    );
    std::fs::write(
        set.join("meta/episodes.jsonl"),
        jsonl.replacen("\"length\": 20", "\"length\": 373", 1),
    )
    .unwrap();
    let e = err(&set, &ReadOptions::default());
    assert!(
        e.contains("(episode_000000)")
            && e.contains("its data hold 20 frames but the episodes table says its length is 373"),
        "{e}"
    );
}

fn bag_options(topic: Option<&str>) -> ReadOptions {
    ReadOptions {
        topic: topic.map(str::to_string),
        ..Default::default()
    }
}

#[test]
fn ros2_bags_read_every_message_uncompressed_lz4_and_zstd() {
    let dir = tempfile::tempdir().unwrap();
    let joints = ["j1", "j2", "j3"];
    let msgs = joint_messages(300, &joints, 0.0);
    for (name, compression) in [
        ("plain", None),
        ("lz4", Some(mcap::Compression::Lz4)),
        ("zstd", Some(mcap::Compression::Zstd)),
    ] {
        let file = dir.path().join(format!("{name}.mcap"));
        std::fs::write(&file, write_mcap(&[("/joint_states", &msgs)], compression)).unwrap();
        let read = load(std::slice::from_ref(&file), &bag_options(None)).unwrap();
        assert_eq!(read.dofs(), joints);
        let demo = &read.demos()[0];
        assert_eq!(demo.name(), name);
        assert_eq!(demo.frames(), 300);
        for (f, m) in msgs.iter().enumerate() {
            // t from the stamps in integer nanoseconds: f × 10 ms
            assert_eq!(
                demo.t()[f],
                (f as i64 * 10_000_000) as f64 / 1e9,
                "{name} {f}"
            );
            for j in 0..3 {
                assert_eq!(demo.q()[(f, j)], m.position[j]);
            }
        }
    }
    // a rosbag2 folder, and a folder of two of them: a dataset
    let bags = dir.path().join("bags");
    write_bag_folder(
        &bags.join("take_a"),
        &write_mcap(&[("/joint_states", &msgs)], None),
    );
    let other = joint_messages(120, &["j3", "j1", "j2"], 0.5);
    write_bag_folder(
        &bags.join("take_b"),
        &write_mcap(&[("/joint_states", &other)], Some(mcap::Compression::Zstd)),
    );
    let read = load(std::slice::from_ref(&bags), &bag_options(None)).unwrap();
    assert_eq!(read.len(), 2);
    assert_eq!(read.demos()[1].name(), "take_b");
    // matched by name: j1 of take_b is its second joint
    assert_eq!(read.demos()[1].q()[(5, 0)], other[5].position[1]);
}

#[test]
fn bag_topics_and_joint_subsets() {
    let dir = tempfile::tempdir().unwrap();
    let arm = joint_messages(50, &["a1", "a2"], 0.0);
    let left = joint_messages(50, &["l1"], 1.0);
    let file = dir.path().join("two.mcap");
    std::fs::write(
        &file,
        write_mcap(
            &[("/arm/joint_states", &arm), ("/left/joint_states", &left)],
            None,
        ),
    )
    .unwrap();
    let e = load(std::slice::from_ref(&file), &bag_options(None)).unwrap_err();
    assert!(e.contains("several JointState topics (/arm/joint_states, /left/joint_states): name one with --topic"), "{e}");
    let read = load(
        std::slice::from_ref(&file),
        &bag_options(Some("/left/joint_states")),
    )
    .unwrap();
    assert_eq!(read.dofs(), ["l1"]);
    let e = load(std::slice::from_ref(&file), &bag_options(Some("/right"))).unwrap_err();
    assert!(
        e.contains("--topic names '/right'") && e.contains("/chatter (std_msgs/msg/String)"),
        "{e}"
    );
    // an arm and a gripper on one topic, stamped apart: each DoF holds its latest value
    let mut mixed = Vec::new();
    for (f, m) in joint_messages(10, &["a1", "a2"], 0.0)
        .into_iter()
        .enumerate()
    {
        mixed.push(m.clone());
        if f % 3 == 0 {
            mixed.push(JointMsg {
                nanosec: m.nanosec + 5_000_000,
                names: vec!["grip".into()],
                position: vec![f as f64],
                ..m
            });
        }
    }
    let file = dir.path().join("mixed.mcap");
    std::fs::write(&file, write_mcap(&[("/joint_states", &mixed)], None)).unwrap();
    let read = load(std::slice::from_ref(&file), &bag_options(None)).unwrap();
    assert_eq!(read.dofs(), ["a1", "a2", "grip"]);
    let d = &read.demos()[0];
    assert_eq!(d.frames(), mixed.len());
    // frame 0: arm only, the gripper its first value; frame 1: the gripper's message
    assert_eq!(d.q()[(0, 2)], 0.0);
    assert_eq!(d.q()[(2, 2)], 0.0);
    assert_eq!(d.q()[(2, 0)], mixed[2].position[0]);
    assert_eq!(d.q()[(5, 2)], 3.0);
    assert_eq!(d.q()[(5, 0)], mixed[4].position[0]);
    // the same joints named in another order from one message to the next
    let mut swapped = joint_messages(6, &["a1", "a2"], 0.0);
    for m in swapped.iter_mut().skip(1).step_by(2) {
        m.names.reverse();
        m.position.reverse();
    }
    let file = dir.path().join("swapped.mcap");
    std::fs::write(&file, write_mcap(&[("/joint_states", &swapped)], None)).unwrap();
    let read = load(std::slice::from_ref(&file), &bag_options(None)).unwrap();
    assert_eq!(read.dofs(), ["a1", "a2"]);
    for (f, m) in swapped.iter().enumerate() {
        for (name, &p) in m.names.iter().zip(&m.position) {
            let j = usize::from(name == "a2");
            assert_eq!(read.demos()[0].q()[(f, j)], p, "frame {f}, {name}");
        }
    }
}

#[test]
fn bad_bags_are_errors_in_words() {
    let dir = tempfile::tempdir().unwrap();
    let err = |file: &PathBuf| load(std::slice::from_ref(file), &bag_options(None)).unwrap_err();
    let good = write_mcap(
        &[("/joint_states", &joint_messages(40, &["a"], 0.0))],
        Some(mcap::Compression::Zstd),
    );
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &good[..good.len() / 2]).unwrap();
    let e = err(&cut);
    assert!(
        e.contains("cut.mcap: not a readable MCAP file") && e.contains("cut off"),
        "{e}"
    );
    // every truncation and many flipped bytes: errors, never a panic
    for n in (0..good.len()).step_by(7) {
        assert!(primos::io::rosbag::read_mcap_bag("x.mcap", &good[..n], None).is_err());
        let mut flipped = good.clone();
        flipped[n] ^= 0xa5;
        let _ = primos::io::rosbag::read_mcap_bag("x.mcap", &flipped, None);
    }
    let none = dir.path().join("none.mcap");
    std::fs::write(&none, write_mcap(&[], None)).unwrap();
    let e = err(&none);
    assert!(e.contains("there is no sensor_msgs/msg/JointState topic (the topics: /chatter (std_msgs/msg/String))"), "{e}");
    let mut msgs = joint_messages(10, &["a", "b"], 0.0);
    msgs[4].position.pop();
    let ragged = dir.path().join("ragged.mcap");
    std::fs::write(&ragged, write_mcap(&[("/joint_states", &msgs)], None)).unwrap();
    let e = err(&ragged);
    assert!(
        e.contains("ragged.mcap: message 5: 'name' has 2 entries but 'position' has 1"),
        "{e}"
    );
    let mut msgs = joint_messages(10, &["a", "b"], 0.0);
    msgs[6].position[1] = f64::NAN;
    let nan = dir.path().join("nan.mcap");
    std::fs::write(&nan, write_mcap(&[("/joint_states", &msgs)], None)).unwrap();
    let e = err(&nan);
    assert!(
        e.contains("nan.mcap: message 7: the position of 'b' is NaN"),
        "{e}"
    );
    // a joint named twice in a message (one position would be dropped), an empty name
    let mut msgs = joint_messages(10, &["a", "b"], 0.0);
    msgs[3].names[1] = "a".into();
    let twice = dir.path().join("twice.mcap");
    std::fs::write(&twice, write_mcap(&[("/joint_states", &msgs)], None)).unwrap();
    let e = err(&twice);
    assert!(
        e.contains("twice.mcap: message 4: it names the joint 'a' twice"),
        "{e}"
    );
    let msgs = joint_messages(10, &["a", ""], 0.0);
    let empty = dir.path().join("empty.mcap");
    std::fs::write(&empty, write_mcap(&[("/joint_states", &msgs)], None)).unwrap();
    let e = err(&empty);
    assert!(
        e.contains("empty.mcap: message 1: joint 1 of 'name' is empty"),
        "{e}"
    );
    for (name, words) in [
        ("old.db3", "ROS 2 bag in SQLite storage"),
        ("old.bag", "a ROS 1 bag"),
    ] {
        let f = dir.path().join(name);
        std::fs::write(&f, b"whatever").unwrap();
        let e = err(&f);
        assert!(e.contains(words) && e.contains("convert"), "{e}");
    }
    let sqlite = dir.path().join("sqlite_bag");
    std::fs::create_dir_all(&sqlite).unwrap();
    std::fs::write(sqlite.join("metadata.yaml"), "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths:\n    - sqlite_bag_0.db3\n").unwrap();
    let e = err(&sqlite);
    assert!(
        e.contains("metadata.yaml: a ROS 2 bag in SQLite storage"),
        "{e}"
    );
}

/// What a browser does with `?open=…/meta/info.json`: fetch the files the metadata names, round
/// after round, with no folder listing; then read them from memory, as from disk.
fn fetch_rounds(set: &Path, options: &ReadOptions) -> (Vec<String>, primos::io::MemoryFolder) {
    let mut fetched: Vec<(String, Vec<u8>)> = Vec::new();
    let mut order = Vec::new();
    loop {
        let folder = primos::io::MemoryFolder::new("set", fetched.clone());
        let wanted = primos::io::lerobot::wanted_files(&folder, options).unwrap();
        if wanted.is_empty() {
            return (order, folder);
        }
        for rel in wanted {
            fetched.push((rel.clone(), std::fs::read(set.join(&rel)).unwrap()));
            order.push(rel);
        }
    }
}

#[test]
fn a_browser_fetches_only_the_files_the_metadata_names() {
    let dir = tempfile::tempdir().unwrap();
    let eps = episodes(7, 20, 3);
    let v30 = dir.path().join("v30");
    write_lerobot_v30(&v30, &names(), &eps, 3, 3, Compression::SNAPPY);
    let options = ReadOptions {
        episodes: Some(EpisodeSet::parse("4").unwrap()),
        ..Default::default()
    };
    let (order, folder) = fetch_rounds(&v30, &options);
    assert_eq!(
        order,
        [
            "meta/info.json",
            "meta/episodes/chunk-000/file-000.parquet",
            "meta/episodes/chunk-000/file-001.parquet",
            "meta/episodes/chunk-000/file-002.parquet",
            "data/chunk-000/file-001.parquet",
        ]
    );
    let from_memory =
        primos::io::dataset_from_sources_with(&folder_sources(&folder, &order), None, &options)
            .unwrap();
    same_data(
        &from_memory,
        &load(std::slice::from_ref(&v30), &options).unwrap(),
    );
    let v21 = dir.path().join("v21");
    write_lerobot_v21(&v21, &names(), &eps, Compression::SNAPPY);
    let (order, _) = fetch_rounds(&v21, &ReadOptions::default());
    assert_eq!(order[..2], ["meta/info.json", "meta/episodes.jsonl"]);
    assert_eq!(order.len(), 2 + 7);
}

/// The fetched files as sources named under a dataset folder, as the page hands them over.
fn folder_sources(folder: &primos::io::MemoryFolder, order: &[String]) -> Vec<primos::io::Source> {
    use primos::io::Folder;
    order
        .iter()
        .map(|rel| primos::io::Source {
            file: format!("my_set/{rel}"),
            bytes: folder.read(rel).unwrap(),
        })
        .collect()
}

/// Every file under `dir`, by its path relative to it, sorted.
fn tree(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = crate::common::files_under(dir)
        .into_iter()
        .map(|(p, bytes)| {
            let rel = p
                .strip_prefix(dir)
                .unwrap()
                .to_str()
                .unwrap()
                .replace('\\', "/");
            (rel, bytes)
        })
        .collect();
    out.sort();
    out
}

/// The browser test opens a LeRobot set and a bag a lab serves (`web/test/fixtures/`): they are
/// what the writers here make, byte for byte (`PRIMOS_BLESS=1` writes them again).
#[test]
fn the_browser_tests_fixtures_are_what_the_writers_make() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("web/test/fixtures");
    let made = tempfile::tempdir().unwrap();
    write_lerobot_v30(
        &made.path().join("so101_pick"),
        &serde_json::json!(NAMES),
        &episodes(4, 30, 3),
        3,
        10,
        Compression::SNAPPY,
    );
    let msgs = joint_messages(60, &["j1", "j2"], 0.0);
    std::fs::write(
        made.path().join("take.mcap"),
        write_mcap(&[("/joint_states", &msgs)], Some(mcap::Compression::Lz4)),
    )
    .unwrap();
    if std::env::var_os("PRIMOS_BLESS").is_some() {
        let _ = std::fs::remove_dir_all(&fixtures);
        for (rel, bytes) in tree(made.path()) {
            let p = fixtures.join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, bytes).unwrap();
        }
    }
    assert_eq!(
        tree(&fixtures),
        tree(made.path()),
        "web/test/fixtures differ from what the writers make: rerun with PRIMOS_BLESS=1"
    );
    // and they read: the set's four episodes, the bag's 60 messages
    let set = load(&[fixtures.join("so101_pick")], &ReadOptions::default()).unwrap();
    assert_eq!(set.len(), 4);
    let bag = load(&[fixtures.join("take.mcap")], &ReadOptions::default()).unwrap();
    assert_eq!(bag.demos()[0].frames(), 60);
}
