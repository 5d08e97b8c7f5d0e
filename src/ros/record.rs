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
        .map_err(|e| Error::Other(format!("CDR serialisation: {e}")))
}

/// An open MCAP recording. Channels are added on first use of a topic.
pub struct Recorder {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    channels: BTreeMap<String, u16>,
    sequence: u32,
    scratch: Vec<u8>,
    /// Messages written per topic (reported at the end and in `/diagnostics`).
    pub counts: BTreeMap<String, u64>,
}

impl Recorder {
    pub fn create(path: &Path) -> Result<Recorder> {
        let file = File::create(path).map_err(|e| Error::io(path, e))?;
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library("duet-node")
            .create(BufWriter::new(file))
            .map_err(|e| Error::Other(format!("{}: {e}", path.display())))?;
        Ok(Recorder {
            path: path.to_path_buf(),
            writer,
            channels: BTreeMap::new(),
            sequence: 0,
            scratch: Vec::with_capacity(16 * 1024),
            counts: BTreeMap::new(),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes one message on `topic`; `log_time_ns` is the wall-clock publish time (ns since the epoch),
    /// `publish_time_ns` the message's own time (simulation time for the node's topics).
    pub fn write<T: RosType>(&mut self, topic: &str, msg: &T, log_time_ns: u64, publish_time_ns: u64) -> Result<()> {
        let err = |e: mcap::McapError| Error::Other(format!("{}: {e}", self.path.display()));
        let channel = match self.channels.get(topic) {
            Some(id) => *id,
            None => {
                let schema = self.writer.add_schema(T::TYPE_NAME, "ros2msg", T::definition().as_bytes()).map_err(err)?;
                let id = self.writer.add_channel(schema, topic, "cdr", &BTreeMap::new()).map_err(err)?;
                self.channels.insert(topic.to_string(), id);
                id
            }
        };
        to_cdr(msg, &mut self.scratch)?;
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(
                &mcap::records::MessageHeader { channel_id: channel, sequence: self.sequence, log_time: log_time_ns,
                    publish_time: publish_time_ns },
                &self.scratch,
            )
            .map_err(err)?;
        *self.counts.entry(topic.to_string()).or_insert(0) += 1;
        Ok(())
    }

    /// Writes the summary and closes the file (also done on drop, but errors are only seen here).
    pub fn finish(mut self) -> Result<BTreeMap<String, u64>> {
        self.writer.finish().map_err(|e| Error::Other(format!("{}: {e}", self.path.display())))?;
        Ok(std::mem::take(&mut self.counts))
    }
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
            r.write("/clock", &Clock { clock: Time::from_secs(i as f64 / 30.0) }, 1000 + i, i).unwrap();
        }
        r.write("/duet/robot_description", &StringMsg { data: "<robot/>".into() }, 2000, 0).unwrap();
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
                    cdr_encoding::from_bytes::<Clock, byteorder::LittleEndian>(&m.data[4..]).unwrap();
                assert_eq!(c.clock, Time::from_secs(clock_msgs as f64 / 30.0));
                clock_msgs += 1;
            }
        }
        assert_eq!(clock_msgs, 5);
        std::fs::remove_dir_all(&dir).ok();
    }
}
