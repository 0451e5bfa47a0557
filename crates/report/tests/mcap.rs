//! `log.mcap` read back with the `mcap` crate's own reader: every topic has its messages,
//! one per control tick (the robot description once), with the schema and encoding any
//! ROS 2 reader expects; and a file cut short still reads up to its last whole chunk.

use std::collections::BTreeMap;
use std::fs;

use report::{stream_run_with, Outputs};
use sim::{Scenario, Simulation};

fn seed(duration: f64) -> Simulation {
    let mut sc = Scenario::seed();
    sc.apply_set(&format!("simulation.duration={duration}"))
        .unwrap();
    Simulation::new(&sc).unwrap()
}

/// Message counts by topic, and the file's channels' (schema name, encoding).
fn read(bytes: &[u8]) -> (BTreeMap<String, usize>, BTreeMap<String, (String, String)>) {
    let mut counts = BTreeMap::new();
    let mut kinds = BTreeMap::new();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        *counts.entry(m.channel.topic.clone()).or_insert(0) += 1;
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "ros2msg");
        assert_eq!(&m.data[..4], &[0, 1, 0, 0], "CDR little-endian header");
        kinds.insert(
            m.channel.topic.clone(),
            (schema.name.clone(), m.channel.message_encoding.clone()),
        );
    }
    (counts, kinds)
}

#[test]
fn every_topic_has_a_message_per_tick() {
    let tmp = tempfile::tempdir().unwrap();
    // Long enough for the hand to reach the wall (first contact near 1.7 s): /contacts
    // has messages too.
    let mut sim = seed(2.5);
    let outputs = Outputs { mcap: true };
    stream_run_with(tmp.path(), &mut sim, outputs, |_, _| {}).unwrap();
    let ticks = sim.ticks_done();
    assert_eq!(ticks, 2500);
    let bytes = fs::read(tmp.path().join("log.mcap")).unwrap();
    assert!(
        !tmp.path().join("log.mcap.partial").exists(),
        "renamed when done"
    );
    let (counts, kinds) = read(&bytes);
    for topic in [
        "/joint_states",
        "/joint_states_desired",
        "/tf",
        "/obstacles",
        "/safetrack/signals",
    ] {
        assert_eq!(counts.get(topic), Some(&ticks), "{topic}: {counts:?}");
    }
    assert_eq!(counts["/robot_description"], 1);
    assert_eq!(counts["/tf_static"], 1);
    // The verdict at t = 0, then every 10 ms (10 ticks): the last tick's is one of them.
    assert_eq!(counts["/safetrack/verdicts"], 1 + ticks / 10);
    // One wrench per tick in contact (the seed's one contact: the hand on the wall).
    let csv = fs::read_to_string(tmp.path().join("log.csv")).unwrap();
    let in_contact = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(3).and_then(|v| v.parse::<f64>().ok()) == Some(1.0))
        .count();
    assert!(in_contact > 100, "{in_contact} ticks in contact");
    assert_eq!(counts["/contacts"], in_contact);
    assert_eq!(kinds["/joint_states"].0, "sensor_msgs/msg/JointState");
    assert_eq!(kinds["/tf"].0, "tf2_msgs/msg/TFMessage");
    assert_eq!(kinds["/tf_static"].0, "tf2_msgs/msg/TFMessage");
    assert_eq!(kinds["/safetrack/signals"].0, "safetrack_msgs/msg/Signals");
    assert_eq!(
        kinds["/safetrack/verdicts"].0,
        "safetrack_msgs/msg/Verdicts"
    );
    assert_eq!(kinds["/contacts"].0, "geometry_msgs/msg/WrenchStamped");
    assert_eq!(kinds["/obstacles"].0, "visualization_msgs/msg/MarkerArray");
    assert!(kinds.values().all(|(_, enc)| enc == "cdr"));

    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.unwrap();
    assert_eq!(stats.message_count as usize, counts.values().sum::<usize>());
    assert!(stats.chunk_count > 1, "{} chunks", stats.chunk_count);
    // zstd chunks (level 1, the fast one): the file is well under half its messages.
    let raw: u64 = summary
        .chunk_indexes
        .iter()
        .map(|c| c.uncompressed_size)
        .sum();
    assert!(
        (bytes.len() as u64) * 2 < raw,
        "{} bytes for {raw}",
        bytes.len()
    );
}

#[test]
fn the_metadata_names_the_time_base_the_scenario_and_the_version() {
    let tmp = tempfile::tempdir().unwrap();
    let mut sim = seed(0.3);
    stream_run_with(tmp.path(), &mut sim, Outputs { mcap: true }, |_, _| {}).unwrap();
    let bytes = fs::read(tmp.path().join("log.mcap")).unwrap();
    let mut found = BTreeMap::new();
    for record in mcap::read::LinearReader::new(&bytes).unwrap() {
        if let mcap::records::Record::Metadata(m) = record.unwrap() {
            found.insert(m.name.clone(), m.metadata);
        }
    }
    let meta = &found["safetrack"];
    assert_eq!(meta["safetrack_version"], env!("CARGO_PKG_VERSION"));
    assert!(meta["time"].contains("simulation time from t = 0"));
    assert!(meta["scenario_toml"].contains("[trajectory]"));
    assert!(found["summary"]["summary_json"].contains("\"ticks\":300"));
}

#[test]
fn a_file_cut_short_reads_up_to_its_last_whole_chunk() {
    let tmp = tempfile::tempdir().unwrap();
    let mut sim = seed(2.0);
    stream_run_with(tmp.path(), &mut sim, Outputs { mcap: true }, |_, _| {}).unwrap();
    let bytes = fs::read(tmp.path().join("log.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    // Cut in the middle of the third chunk, as a kill mid-write leaves the file.
    let third = &summary.chunk_indexes[2];
    let cut = (third.chunk_start_offset + third.chunk_length / 2) as usize;
    let head = &bytes[..cut];
    let mut before_cut = 0;
    for m in mcap::MessageStream::new(head).unwrap() {
        match m {
            Ok(_) => before_cut += 1,
            // The cut chunk: what came before the cut has been read.
            Err(_) => break,
        }
    }
    // Every message of the whole chunks, and (the reader decompresses as it goes) those
    // of the cut chunk before the cut.
    let whole: u64 = summary.chunk_indexes[..2]
        .iter()
        .map(|c| {
            summary
                .read_message_indexes(&bytes, c)
                .unwrap()
                .values()
                .map(|v| v.len() as u64)
                .sum::<u64>()
        })
        .sum();
    assert!(
        before_cut as u64 >= whole,
        "{before_cut} messages of {whole}"
    );
}
