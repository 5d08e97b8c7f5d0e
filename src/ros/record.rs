//! `record`: the node's own publications written to a ROS 2 MCAP file (profile `ros2`, `ros2msg` schemas,
//! CDR payloads), readable by rosbags, mcap-ros2-support and Foxglove without a ROS installation.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::msgs::RosType;
use crate::{Error, Result};

/// CDR little-endian encapsulation header (the first 4 bytes of every ROS 2 serialised message).
const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Serialises a message as ROS 2 does on the wire: encapsulation header + little-endian CDR.
pub fn to_cdr<T: serde::Serialize>(msg: &T, out: &mut Vec<u8>) -> Result<()> {
    out.clear();
    out.extend_from_slice(&CDR_LE_HEADER);
    cdr_encoding::to_writer::<T, byteorder::LittleEndian, _>(&mut *out, msg)
        .map_err(|e| Error::Ros(format!("CDR serialisation: {e}")))
}

/// What the control loop hands the writer thread: a channel's first message carries its schema.
struct Record {
    topic: String,
    schema: Option<(&'static str, String)>,
    cdr: Vec<u8>,
    log_time_ns: u64,
    publish_time_ns: u64,
}

/// Messages the writer thread may fall behind by before `write` waits for it (bounded memory).
const QUEUE: usize = 4096;

/// An open MCAP recording. The caller serialises each message (cheap); a writer thread owns the file,
/// so chunk compression and disk writes never delay the control loop's step.
pub struct Recorder {
    path: PathBuf,
    queue: Option<std::sync::mpsc::SyncSender<Record>>,
    writer: Option<std::thread::JoinHandle<Result<BTreeMap<String, u64>>>>,
    /// Messages handed to the writer per topic (reported in `/diagnostics`; `finish` gives those written).
    pub counts: BTreeMap<String, u64>,
}

impl Recorder {
    pub fn create(path: &Path) -> Result<Recorder> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library("duet-node")
            .create(BufWriter::new(file))
            .map_err(|e| Error::encode(path, "MCAP", e))?;
        let (queue, records) = std::sync::mpsc::sync_channel(QUEUE);
        let thread_path = path.to_path_buf();
        let writer = std::thread::Builder::new()
            .name("duet-record".into())
            .spawn(move || write_records(writer, records, &thread_path))
            .map_err(|e| Error::encode(path, "MCAP", format!("recorder thread: {e}")))?;
        Ok(Recorder {
            path: path.to_path_buf(),
            queue: Some(queue),
            writer: Some(writer),
            counts: BTreeMap::new(),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Queues one message on `topic`; `log_time_ns` is the wall-clock publish time (ns since the epoch),
    /// `publish_time_ns` the message's own time (simulation time for the node's topics). An error means
    /// the writer thread stopped (its own error comes from `finish`).
    pub fn write<T: RosType>(
        &mut self,
        topic: &str,
        msg: &T,
        log_time_ns: u64,
        publish_time_ns: u64,
    ) -> Result<()> {
        let mut cdr = Vec::new();
        to_cdr(msg, &mut cdr)?;
        let count = self.counts.entry(topic.to_string()).or_insert(0);
        let schema = (*count == 0).then(|| (T::TYPE_NAME, T::definition()));
        let record = Record {
            topic: topic.to_string(),
            schema,
            cdr,
            log_time_ns,
            publish_time_ns,
        };
        let queue = self.queue.as_ref().expect("queue open until finish");
        queue
            .send(record)
            .map_err(|_| Error::encode(&self.path, "MCAP", "the recorder thread stopped"))?;
        *count += 1;
        Ok(())
    }

    /// Waits for the writer thread to write everything queued, the summary, and close the file. Returns
    /// the messages written per topic.
    pub fn finish(mut self) -> Result<BTreeMap<String, u64>> {
        self.close()
    }

    fn close(&mut self) -> Result<BTreeMap<String, u64>> {
        drop(self.queue.take());
        match self.writer.take() {
            Some(w) => w
                .join()
                .map_err(|_| Error::encode(&self.path, "MCAP", "the recorder thread panicked"))?,
            None => Ok(BTreeMap::new()),
        }
    }
}

impl Drop for Recorder {
    /// A recording dropped without `finish` is still closed properly (its errors are lost).
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// The writer thread: channels are added on first use of a topic; ends when the queue closes.
fn write_records(
    mut writer: mcap::Writer<BufWriter<File>>,
    records: std::sync::mpsc::Receiver<Record>,
    path: &Path,
) -> Result<BTreeMap<String, u64>> {
    let err = |e: mcap::McapError| Error::encode(path, "MCAP", e);
    let mut channels: BTreeMap<String, u16> = BTreeMap::new();
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut sequence: u32 = 0;
    for r in records {
        let channel = match (channels.get(&r.topic), &r.schema) {
            (Some(id), _) => *id,
            (None, Some((type_name, definition))) => {
                let schema = writer
                    .add_schema(type_name, "ros2msg", definition.as_bytes())
                    .map_err(err)?;
                let id = writer
                    .add_channel(schema, &r.topic, "cdr", &BTreeMap::new())
                    .map_err(err)?;
                channels.insert(r.topic.clone(), id);
                id
            }
            (None, None) => unreachable!("a topic's first record carries its schema"),
        };
        sequence = sequence.wrapping_add(1);
        writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: channel,
                    sequence,
                    log_time: r.log_time_ns,
                    publish_time: r.publish_time_ns,
                },
                &r.cdr,
            )
            .map_err(err)?;
        *counts.entry(r.topic).or_insert(0) += 1;
    }
    writer.finish().map_err(err)?;
    Ok(counts)
}

#[cfg(test)]
mod tests {
    use super::super::msgs::{Clock, StringMsg, Time};
    use super::*;

    #[test]
    fn writes_a_readable_mcap_with_counts_and_schemas() {
        let dir = std::env::temp_dir().join(format!("duet-rec-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.mcap");
        let mut r = Recorder::create(&path).unwrap();
        for i in 0..5u64 {
            r.write(
                "/clock",
                &Clock {
                    clock: Time::from_secs(i as f64 / 30.0),
                },
                1000 + i,
                i,
            )
            .unwrap();
        }
        r.write(
            "/duet/robot_description",
            &StringMsg {
                data: "<robot/>".into(),
            },
            2000,
            0,
        )
        .unwrap();
        let counts = r.finish().unwrap();
        assert_eq!(counts["/clock"], 5);

        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let topics: Vec<_> = summary.channels.values().map(|c| c.topic.clone()).collect();
        assert!(topics.contains(&"/clock".to_string()));
        let mut clock_msgs = 0;
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            let m = m.unwrap();
            if m.channel.topic == "/clock" {
                let schema = m.channel.schema.as_ref().unwrap();
                assert_eq!(schema.name, "rosgraph_msgs/msg/Clock");
                assert_eq!(&m.data[..4], &CDR_LE_HEADER);
                let (c, _): (Clock, usize) =
                    cdr_encoding::from_bytes::<Clock, byteorder::LittleEndian>(&m.data[4..])
                        .unwrap();
                assert_eq!(c.clock, Time::from_secs(clock_msgs as f64 / 30.0));
                clock_msgs += 1;
            }
        }
        assert_eq!(clock_msgs, 5);
        std::fs::remove_dir_all(&dir).ok();
    }
}
