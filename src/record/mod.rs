//! Recording performances as rosbag2 bags: one MCAP file (profile `ros2`, `ros2msg` schemas,
//! CDR messages) and a `metadata.yaml`, as `ros2 bag record -s mcap` writes them for Jazzy
//! (metadata version 9) or Humble (version 5).
//!
//! The recorder is fed every control tick in-process, so no tick can be lost. Every
//! [`Bag::flush`] finishes the current MCAP file (summary and footer: readers need them) and
//! starts the next, and rewrites `metadata.yaml` atomically to list the finished files, as
//! `ros2 bag record --max-bag-duration` splits a bag. A recorder killed mid-performance thus
//! leaves a bag readable up to its last flush; an existing folder is never written into.

use crate::file::FileError;
use crate::interfaces::{schema, to_cdr, Message};
use mcap::records::MessageHeader;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// How each MCAP chunk is compressed: zstd, as `ros2 bag record -s mcap` with the storage
/// presets `zstd_fast` or `zstd_small` does (readers decompress chunks themselves; rosbag2's
/// own `compression_format` stays empty, since the files are not compressed whole).
const CHUNK_COMPRESSION: mcap::Compression = mcap::Compression::Zstd;

/// Which rosbag2 flavour to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Distro {
    /// ROS 2 Jazzy: metadata version 9.
    #[default]
    Jazzy,
    /// ROS 2 Humble: metadata version 5.
    Humble,
}

crate::choice::choice!(Distro, "bag flavour", {
    Distro::Jazzy => "jazzy",
    Distro::Humble => "humble",
});

impl Distro {
    /// The name rosbag2 writes.
    pub fn name(self) -> &'static str {
        crate::choice::Choice::name(self)
    }
}

pub use crate::interfaces::topics::Qos;

/// How a QoS is written into a bag.
trait BagQos {
    fn fields(&self) -> [(&'static str, String); 5];
    fn yaml(&self, indent: &str) -> String;
}

impl BagQos for Qos {
    fn fields(&self) -> [(&'static str, String); 5] {
        [
            ("history", "1".into()),
            ("depth", self.depth.to_string()),
            ("reliability", if self.reliable { "1" } else { "2" }.into()),
            (
                "durability",
                if self.transient_local { "1" } else { "2" }.into(),
            ),
            ("liveliness", "1".into()),
        ]
    }

    /// The QoS as the YAML rosbag2 stores in `offered_qos_profiles`.
    fn yaml(&self, indent: &str) -> String {
        let mut s = String::new();
        for (i, (k, v)) in self.fields().iter().enumerate() {
            let lead = if i == 0 { "- " } else { "  " };
            s.push_str(&format!("{indent}{lead}{k}: {v}\n"));
        }
        for k in ["deadline", "lifespan", "liveliness_lease_duration"] {
            s.push_str(&format!(
                "{indent}  {k}:\n{indent}    sec: 0\n{indent}    nsec: 0\n"
            ));
        }
        s.push_str(&format!(
            "{indent}  avoid_ros_namespace_conventions: false\n"
        ));
        s
    }
}

/// Errors while recording. What was flushed before an error stays readable.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The folder exists and is not empty.
    #[error(
        "{0}: already exists and is not empty; choose a new folder (a bag is never overwritten)"
    )]
    Exists(PathBuf),
    /// A file operation failed.
    #[error(transparent)]
    File(#[from] crate::file::FileError),
    /// The MCAP writer failed.
    #[error("{path}: {message}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// Why.
        message: String,
    },
    /// A type without a known definition.
    #[error("no message definition for `{0}`")]
    UnknownType(String),
    /// The recorder's thread could not start, or died.
    #[error("the recorder's thread: {0}")]
    Thread(String),
}

struct Topic {
    name: String,
    ros_type: String,
    qos: Qos,
    count: u64,
}

/// A finished MCAP file of the bag.
#[derive(Clone, Debug)]
struct FileInfo {
    name: String,
    first_ns: u64,
    last_ns: u64,
    count: u64,
}

/// The MCAP file being written.
struct Open {
    name: String,
    writer: mcap::Writer<BufWriter<File>>,
    /// Channel of each topic in this file.
    channels: Vec<u16>,
    /// Messages of each topic in this file.
    topic_counts: Vec<u64>,
    first_ns: Option<u64>,
    last_ns: u64,
    count: u64,
}

/// A bag being written. It is split into MCAP files (`<name>_0.mcap`, `<name>_1.mcap`, …) at
/// each [`Bag::flush`]; `metadata.yaml` lists only finished files, so whatever is listed is
/// complete and readable even if the process dies.
pub struct Bag {
    dir: PathBuf,
    stem: String,
    open: Option<Open>,
    files: Vec<FileInfo>,
    distro: Distro,
    topics: Vec<Topic>,
    sequence: u32,
}

/// A topic's handle in a [`Bag`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TopicId(usize);

impl Bag {
    /// Creates the bag folder `dir` (which must not exist, or be empty).
    pub fn create(dir: &Path, distro: Distro) -> Result<Bag, RecordError> {
        if dir.exists() {
            let mut entries = std::fs::read_dir(dir).map_err(|e| FileError::io(dir, "list", e))?;
            if entries.next().is_some() {
                return Err(RecordError::Exists(dir.to_owned()));
            }
        }
        crate::file::create_dir(dir)?;
        let stem = dir
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "bag".into());
        let mut bag = Bag {
            dir: dir.to_owned(),
            stem,
            open: None,
            files: Vec::new(),
            distro,
            topics: Vec::new(),
            sequence: 0,
        };
        bag.open_file()?;
        bag.write_metadata()?;
        Ok(bag)
    }

    /// The bag folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn mcap_err(&self, e: impl std::fmt::Display) -> RecordError {
        let file = self.open.as_ref().map(|o| o.name.as_str()).unwrap_or("");
        RecordError::Mcap {
            path: self.dir.join(file),
            message: e.to_string(),
        }
    }

    fn open_file(&mut self) -> Result<(), RecordError> {
        let name = format!("{}_{}.mcap", self.stem, self.files.len());
        let path = self.dir.join(&name);
        let f = File::create(&path).map_err(|e| FileError::io(&path, "create", e))?;
        let writer = mcap::WriteOptions::new()
            .profile("ros2")
            .compression(Some(CHUNK_COMPRESSION))
            .library(format!("signbot {}", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(f))
            .map_err(|e| RecordError::Mcap {
                path: path.clone(),
                message: e.to_string(),
            })?;
        self.open = Some(Open {
            name,
            writer,
            channels: Vec::new(),
            topic_counts: Vec::new(),
            first_ns: None,
            last_ns: 0,
            count: 0,
        });
        for i in 0..self.topics.len() {
            self.add_channel(i)?;
        }
        Ok(())
    }

    fn add_channel(&mut self, topic: usize) -> Result<(), RecordError> {
        let t = &self.topics[topic];
        let text =
            schema(&t.ros_type).ok_or_else(|| RecordError::UnknownType(t.ros_type.clone()))?;
        let mut meta = BTreeMap::new();
        meta.insert("offered_qos_profiles".to_string(), t.qos.yaml(""));
        let (name, ros_type) = (t.name.clone(), t.ros_type.clone());
        let open = self.open.as_mut().expect("a file is open");
        let result = open
            .writer
            .add_schema(&ros_type, "ros2msg", text.as_bytes())
            .and_then(|schema| open.writer.add_channel(schema, &name, "cdr", &meta));
        match result {
            Ok(channel) => {
                open.channels.push(channel);
                open.topic_counts.push(0);
                Ok(())
            }
            Err(e) => Err(self.mcap_err(e)),
        }
    }

    /// Adds a topic of ROS type `ros_type` (e.g. `sensor_msgs/msg/JointState`).
    pub fn add_topic(
        &mut self,
        name: &str,
        ros_type: &str,
        qos: Qos,
    ) -> Result<TopicId, RecordError> {
        if schema(ros_type).is_none() {
            return Err(RecordError::UnknownType(ros_type.into()));
        }
        self.topics.push(Topic {
            name: name.into(),
            ros_type: ros_type.into(),
            qos,
            count: 0,
        });
        self.add_channel(self.topics.len() - 1)?;
        Ok(TopicId(self.topics.len() - 1))
    }

    /// Adds a topic for message type `M`.
    pub fn add<M: Message>(&mut self, name: &str, qos: Qos) -> Result<TopicId, RecordError> {
        self.add_topic(name, M::TYPE, qos)
    }

    /// Writes a serialised message (encapsulation header + CDR) received at `stamp_ns`.
    pub fn write_raw(
        &mut self,
        topic: TopicId,
        stamp_ns: u64,
        payload: &[u8],
    ) -> Result<(), RecordError> {
        self.topics[topic.0].count += 1;
        let open = self.open.as_mut().expect("a file is open");
        let header = MessageHeader {
            channel_id: open.channels[topic.0],
            sequence: self.sequence,
            log_time: stamp_ns,
            publish_time: stamp_ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        open.first_ns = Some(open.first_ns.map_or(stamp_ns, |f| f.min(stamp_ns)));
        open.last_ns = open.last_ns.max(stamp_ns);
        open.count += 1;
        open.topic_counts[topic.0] += 1;
        let r = open.writer.write_to_known_channel(&header, payload);
        r.map_err(|e| self.mcap_err(e))
    }

    /// Writes a message.
    pub fn write<M: Message>(
        &mut self,
        topic: TopicId,
        stamp_ns: u64,
        msg: &M,
    ) -> Result<(), RecordError> {
        self.write_raw(topic, stamp_ns, &to_cdr(msg))
    }

    /// Finishes the current MCAP file, lists it in `metadata.yaml` and starts the next one:
    /// everything written so far survives a crash.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        if self.open.as_ref().is_some_and(|o| o.count > 0) {
            self.close_file()?;
            self.open_file()?;
        }
        Ok(())
    }

    fn close_file(&mut self) -> Result<(), RecordError> {
        let mut open = self.open.take().expect("a file is open");
        let info = FileInfo {
            name: open.name.clone(),
            first_ns: open.first_ns.unwrap_or(0),
            last_ns: open.last_ns,
            count: open.count,
        };
        self.files.push(info);
        let mut data = BTreeMap::new();
        data.insert("serialized_metadata".to_string(), self.metadata_yaml());
        data.insert("ros_distro".to_string(), self.distro.name().to_string());
        let err = |e: mcap::McapError| RecordError::Mcap {
            path: self.dir.join(&open.name),
            message: e.to_string(),
        };
        open.writer
            .write_metadata(&mcap::records::Metadata {
                name: "rosbag2".into(),
                metadata: data,
            })
            .map_err(err)?;
        open.writer.finish().map_err(err)?;
        drop(open);
        self.write_metadata()
    }

    /// Finishes the bag.
    pub fn finish(mut self) -> Result<PathBuf, RecordError> {
        let empty = self.open.as_ref().is_some_and(|o| o.count == 0) && !self.files.is_empty();
        if empty {
            // Nothing since the last flush: drop the unused file.
            let open = self.open.take().expect("open");
            let path = self.dir.join(&open.name);
            drop(open);
            std::fs::remove_file(&path).map_err(|e| FileError::io(&path, "remove", e))?;
        } else {
            self.close_file()?;
        }
        Ok(self.dir.clone())
    }

    /// Messages written to each topic so far.
    pub fn counts(&self) -> Vec<(String, u64)> {
        self.topics
            .iter()
            .map(|t| (t.name.clone(), t.count))
            .collect()
    }

    /// Messages in the finished files, per topic: what a reader sees now. Counted per file, so
    /// the open file's messages are left out.
    fn finished_counts(&self) -> Vec<u64> {
        let open = self.open.as_ref();
        self.topics
            .iter()
            .enumerate()
            .map(|(i, t)| t.count - open.map_or(0, |o| o.topic_counts[i]))
            .collect()
    }

    fn metadata_yaml(&self) -> String {
        let version = match self.distro {
            Distro::Jazzy => 9,
            Distro::Humble => 5,
        };
        let start = self.files.iter().map(|f| f.first_ns).min().unwrap_or(0);
        let end = self.files.iter().map(|f| f.last_ns).max().unwrap_or(0);
        let duration = end.saturating_sub(start);
        let counts = self.finished_counts();
        let total: u64 = self.files.iter().map(|f| f.count).sum();
        let mut y = String::from("rosbag2_bagfile_information:\n");
        y += &format!("  version: {version}\n  storage_identifier: mcap\n");
        y += &format!("  duration:\n    nanoseconds: {duration}\n");
        y += &format!("  starting_time:\n    nanoseconds_since_epoch: {start}\n");
        y += &format!("  message_count: {total}\n");
        if self.topics.is_empty() {
            y += "  topics_with_message_count: []\n";
        } else {
            y += "  topics_with_message_count:\n";
        }
        for (t, count) in self.topics.iter().zip(&counts) {
            y += "    - topic_metadata:\n";
            y += &format!("        name: {}\n        type: {}\n", t.name, t.ros_type);
            y += "        serialization_format: cdr\n";
            match self.distro {
                Distro::Jazzy => {
                    y += "        offered_qos_profiles:\n";
                    y += &t.qos.yaml("          ");
                    y += "        type_description_hash: \"\"\n";
                }
                Distro::Humble => {
                    let q = t.qos.yaml("").replace('\n', "\\n");
                    y += &format!("        offered_qos_profiles: \"{q}\"\n");
                }
            }
            y += &format!("      message_count: {count}\n");
        }
        y += "  compression_format: \"\"\n  compression_mode: \"\"\n";
        if self.files.is_empty() {
            y += "  relative_file_paths: []\n  files: []\n";
        } else {
            y += "  relative_file_paths:\n";
            for f in &self.files {
                y += &format!("    - {}\n", f.name);
            }
            y += "  files:\n";
            for f in &self.files {
                y += &format!(
                    "    - path: {}\n      starting_time:\n        nanoseconds_since_epoch: {}\n      duration:\n        nanoseconds: {}\n      message_count: {}\n",
                    f.name,
                    f.first_ns,
                    f.last_ns - f.first_ns,
                    f.count
                );
            }
        }
        if self.distro == Distro::Jazzy {
            // Humble's metadata (version 5) has no place for it; the chunks name it anyway.
            y += "  custom_data:\n    mcap_chunk_compression: zstd\n  ros_distro: jazzy\n";
        }
        y
    }

    fn write_metadata(&self) -> Result<(), RecordError> {
        let path = self.dir.join("metadata.yaml");
        let tmp = self.dir.join(".metadata.yaml.partial");
        crate::file::write(&tmp, self.metadata_yaml())?;
        std::fs::rename(&tmp, &path).map_err(|e| FileError::io(&path, "write", e).into())
    }
}

use crate::interfaces::convert::{MessageSink, Messages};
use crate::interfaces::topics::{topics, Role};
use crate::interfaces::StringMsg;
use crate::perform::run::PartError;
use crate::perform::TickRecord;

/// Writes every tick of a performance into a bag: one message per tick on each recorded
/// topic of [`crate::interfaces::topics`], and the robot description once.
pub struct Recorder {
    bag: Option<Bag>,
    dir: PathBuf,
    ids: Vec<(Role, TopicId)>,
    flush_every: u64,
    /// `/diagnostics` is recorded every this many ticks, as it is published.
    diagnostics_every: u64,
    ticks: u64,
}

impl Recorder {
    /// A new bag in `dir` for the node `node`, with the robot description `urdf` written once
    /// at `start_ns`; a new MCAP file starts every `flush_every` ticks. The tick topics are
    /// recorded every tick, `/diagnostics` every `diagnostics_every` ticks (its published rate).
    pub fn create(
        dir: &Path,
        distro: Distro,
        node: &str,
        urdf: &str,
        start_ns: u64,
        flush_every: u64,
        diagnostics_every: u64,
    ) -> Result<Self, RecordError> {
        let mut bag = Bag::create(dir, distro)?;
        let mut ids = Vec::new();
        let mut description = None;
        for t in topics(node).into_iter().filter(|t| t.recorded) {
            let id = bag.add_topic(&t.name, t.ros_type, t.qos)?;
            match t.role {
                Role::RobotDescription => description = Some(id),
                role => ids.push((role, id)),
            }
        }
        if let Some(id) = description {
            bag.write(
                id,
                start_ns,
                &StringMsg {
                    data: urdf.to_string(),
                },
            )?;
        }
        Ok(Recorder {
            bag: Some(bag),
            dir: dir.to_owned(),
            ids,
            flush_every: flush_every.max(1),
            diagnostics_every: diagnostics_every.max(1),
            ticks: 0,
        })
    }

    /// Records the messages of tick `tick`.
    pub fn record(&mut self, tick: u64, m: &Messages, stamp_ns: u64) -> Result<(), RecordError> {
        let Some(bag) = self.bag.as_mut() else {
            return Ok(());
        };
        for (role, id) in &self.ids {
            match role {
                Role::JointStates => bag.write(*id, stamp_ns, &m.joint_state)?,
                Role::Commands => bag.write(*id, stamp_ns, &m.commands)?,
                Role::JointTrajectory => bag.write(*id, stamp_ns, &m.trajectory)?,
                Role::Diagnostics if tick.is_multiple_of(self.diagnostics_every) => {
                    bag.write(*id, stamp_ns, &m.diagnostics)?
                }
                _ => {}
            }
        }
        self.ticks += 1;
        if self.ticks.is_multiple_of(self.flush_every) {
            bag.flush()?;
        }
        Ok(())
    }

    /// Ticks recorded.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The bag's folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Finishes the bag (again: nothing).
    pub fn close(&mut self) -> Result<(), RecordError> {
        match self.bag.take() {
            Some(bag) => bag.finish().map(|_| ()),
            None => Ok(()),
        }
    }
}

/// A [`Recorder`] on a thread of its own, as the node runs it: the control thread hands the
/// ticks' messages over a channel, a batch at a time, and goes on, so compressing a chunk
/// (milliseconds, about one tick's period; see `signbot bench`) or finishing a file never
/// delays a tick. Nothing is dropped: when the channel is full the control thread waits for
/// the recorder, and says so once in the log. A batch not yet handed over when the process is
/// killed belongs to a file that was not finished, which the bag would not list anyway.
pub struct RecorderThread {
    tx: Option<std::sync::mpsc::SyncSender<Vec<Job>>>,
    thread: Option<std::thread::JoinHandle<(Recorder, Result<(), RecordError>)>>,
    batch: Vec<Job>,
    batch_len: usize,
    dir: PathBuf,
    ticks: u64,
    waited: bool,
}

/// One tick for the recorder's thread: its number, messages and stamp.
type Job = (u64, Messages, u64);

impl RecorderThread {
    /// Starts `recorder`'s thread; ticks go over in batches of `batch` (waking a thread costs
    /// tens of µs here, a tick's messages a few), with room for `capacity` ticks in flight.
    pub fn spawn(
        mut recorder: Recorder,
        batch: usize,
        capacity: usize,
    ) -> Result<Self, RecordError> {
        let dir = recorder.dir().to_owned();
        let batch = batch.max(1);
        let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<Job>>((capacity / batch).max(1));
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                // Below the control loop: woken by a hand-over, the recorder should wait for
                // a free core rather than preempt the thread that woke it (Linux nice is per
                // thread; raising it needs no privilege, and failing to only costs latency).
                // SAFETY: setpriority has no memory effects; `who` 0 is this thread.
                unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, 10) };
                // Ends at the first failure (the ticks still queued could not be written
                // either) or when the sender hangs up.
                let done = rx
                    .iter()
                    .flatten()
                    .try_for_each(|(tick, m, stamp)| recorder.record(tick, &m, stamp));
                (recorder, done)
            })
            .map_err(|e| RecordError::Thread(format!("cannot start: {e}")))?;
        Ok(RecorderThread {
            tx: Some(tx),
            thread: Some(thread),
            batch: Vec::with_capacity(batch),
            batch_len: batch,
            dir,
            ticks: 0,
            waited: false,
        })
    }

    /// A new bag in `dir` for the node (topics of [`crate::config::NODE_NAME`]), recorded on
    /// its own thread for a loop of `dt` seconds per tick from `start_ns`: a new file every
    /// `split_s` seconds, `/diagnostics` at `diagnostics_rate` (Hz, as published), ticks
    /// handed over a tenth of a second at a time, one such batch queued at most (what is in
    /// flight is memory, about 7 KB a tick, and a node's RSS should not swing with it).
    pub fn start(
        dir: &Path,
        distro: Distro,
        split_s: f64,
        urdf: &str,
        start_ns: u64,
        dt: f64,
        diagnostics_rate: f64,
    ) -> Result<Self, RecordError> {
        let ticks = |s: f64| ((s / dt).round() as u64).max(1);
        let recorder = Recorder::create(
            dir,
            distro,
            crate::config::NODE_NAME,
            urdf,
            start_ns,
            ticks(split_s),
            crate::config::NodeConfig::ticks_per_message(diagnostics_rate, dt),
        )?;
        Self::spawn(recorder, ticks(0.1) as usize, ticks(0.1) as usize)
    }

    /// Ticks recorded: handed over so far, or once finished, written.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The bag's folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Hands the batch to the thread; false if the thread has stopped.
    fn hand_over(&mut self) -> bool {
        use std::sync::mpsc::TrySendError;
        let Some(tx) = &self.tx else {
            return false;
        };
        let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(self.batch_len));
        match tx.try_send(batch) {
            Ok(()) => true,
            Err(TrySendError::Full(batch)) => {
                if !self.waited {
                    self.waited = true;
                    tracing::warn!(
                        "the recorder is behind the loop, which waits for it (in fast mode, as \
                         expected; in real time, the disk is too slow)"
                    );
                }
                tx.send(batch).is_ok()
            }
            Err(TrySendError::Disconnected(_)) => false,
        }
    }

    /// Hands over what is left, waits for the thread, and finishes the bag unless recording
    /// failed.
    fn join(&mut self) -> Result<(), RecordError> {
        if !self.batch.is_empty() {
            self.hand_over();
        }
        self.tx = None;
        let Some(thread) = self.thread.take() else {
            return Ok(());
        };
        let (mut recorder, done) = thread
            .join()
            .map_err(|_| RecordError::Thread("panicked".into()))?;
        self.ticks = recorder.ticks();
        done?;
        recorder.close()
    }
}

impl MessageSink for RecorderThread {
    fn on_messages(
        &mut self,
        record: &TickRecord,
        messages: &Messages,
        stamp_ns: u64,
    ) -> Result<(), PartError> {
        if self.tx.is_none() {
            return Ok(());
        }
        self.batch.push((record.tick, messages.clone(), stamp_ns));
        self.ticks += 1;
        if self.batch.len() < self.batch_len || self.hand_over() {
            return Ok(());
        }
        // The thread has stopped: its error says why.
        let why = self
            .join()
            .err()
            .unwrap_or_else(|| RecordError::Thread("stopped".into()));
        Err(PartError::new("recorder", why))
    }

    fn finish(&mut self) -> Result<(), PartError> {
        self.join().map_err(|e| PartError::new("recorder", e))
    }
}

impl Drop for RecorderThread {
    fn drop(&mut self) {
        if let Err(e) = self.join() {
            tracing::warn!("closing the recording: {e}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_to_write_into_an_existing_bag() {
        let dir = std::env::temp_dir().join(format!("signbot-bag-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut bag = Bag::create(&dir, Distro::Jazzy).unwrap();
        let t = bag.add::<StringMsg>("/x", Qos::DEFAULT).unwrap();
        bag.write(t, 5, &StringMsg { data: "hi".into() }).unwrap();
        bag.finish().unwrap();
        let before = std::fs::read(dir.join("metadata.yaml")).unwrap();
        let e = Bag::create(&dir, Distro::Humble).err().unwrap();
        assert!(matches!(e, RecordError::Exists(_)), "{e}");
        assert_eq!(
            std::fs::read(dir.join("metadata.yaml")).unwrap(),
            before,
            "nothing touched"
        );
        let meta = String::from_utf8(before).unwrap();
        assert!(
            meta.contains("version: 9") && meta.contains("message_count: 1"),
            "{meta}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
