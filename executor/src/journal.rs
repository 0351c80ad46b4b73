//! The executor's journal: what its loop took in, cycle by cycle, and what it gave out, so
//! that a replay (`phim replay`) can run the same executor on the same inputs and compare
//! every command, bit for bit.
//!
//! The file: the magic `PHIMJRNL`, the format version (u32, little-endian), a header of
//! `key=value` lines (the executor's options; its length first, u32), then records: a tag
//! byte and a payload. A cycle opens with `C` and its time (f64); then the messages it
//! received, in the order the loop handed them over (`J` joint state, `T` perception
//! frame, `P` plan, each the message's bytes); `W` when a motion worker's result was taken
//! in it; `O` the command it sent, `R` a replan request it sent.
//!
//! Writing allocates nothing in the loop: records go into one of a few buffers made at
//! start-up, and a full buffer is handed to a writer thread (moved, not copied) which
//! hands it back once written. Should the writer fall behind, records are counted as lost
//! rather than waited for.

use crate::options::{ExecutorOptions, Mode};
use shm_types::{JointCommand, JointState, Plan, ReplanRequest, TagPoses};
use std::io::Write;
use std::path::Path;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};

pub const MAGIC: &[u8; 8] = b"PHIMJRNL";
/// The format this executor writes and reads: 2 since wire v4 (`Tag::flags`), 3 since
/// `PlanAction::settle`, 4 since `Plan::start`.
pub const FORMAT: u32 = 4;

const CYCLE: u8 = b'C';
const JOINTS: u8 = b'J';
const TAGS: u8 = b'T';
const PLAN: u8 = b'P';
const RESULT: u8 = b'W';
const COMMAND: u8 = b'O';
const REPLAN: u8 = b'R';

/// A buffer's size: several seconds of a 1 kHz loop, and larger than the largest record
/// (a plan, 85 kB).
const CHUNK: usize = 1 << 20;
const CHUNKS: usize = 4;

/// The wire's messages as the journal stores them: their bytes.
///
/// Sound because each is `#[repr(C)]` of `u32`, `u64` and `f64` fields laid out without
/// padding (the wire's `_reserved` fields pad them explicitly; the test below checks the
/// sizes), so every byte is initialised, and every bit pattern read back is a value.
pub trait Raw: Copy {
    const TAG: u8;
    const SIZE: usize = std::mem::size_of::<Self>();
    fn bytes(&self) -> &[u8] {
        // SAFETY: see the trait: a padding-free #[repr(C)] value, every byte initialised.
        unsafe { std::slice::from_raw_parts(self as *const Self as *const u8, Self::SIZE) }
    }
    fn from_bytes(b: &[u8]) -> Self {
        assert_eq!(b.len(), Self::SIZE);
        // SAFETY: SIZE bytes are read; every bit pattern is a value of these types.
        unsafe { std::ptr::read_unaligned(b.as_ptr() as *const Self) }
    }
}

impl Raw for JointState {
    const TAG: u8 = JOINTS;
}
impl Raw for TagPoses {
    const TAG: u8 = TAGS;
}
impl Raw for Plan {
    const TAG: u8 = PLAN;
}
impl Raw for JointCommand {
    const TAG: u8 = COMMAND;
}
impl Raw for ReplanRequest {
    const TAG: u8 = REPLAN;
}

/// A journal being written.
pub struct Journal {
    buf: Vec<u8>,
    full: Option<SyncSender<Vec<u8>>>,
    empty: Receiver<Vec<u8>>,
    writer: Option<std::thread::JoinHandle<std::io::Result<()>>>,
    /// Records not written because the writer fell behind.
    pub lost: u64,
}

impl Journal {
    /// A new journal at `path`, its header the `key=value` pairs given.
    pub fn create(path: &Path, header: &[(&str, String)]) -> std::io::Result<Journal> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        let text: String = header.iter().map(|(k, v)| format!("{k}={v}\n")).collect();
        file.write_all(MAGIC)?;
        file.write_all(&FORMAT.to_le_bytes())?;
        file.write_all(&(text.len() as u32).to_le_bytes())?;
        file.write_all(text.as_bytes())?;
        let (full, to_write) = sync_channel::<Vec<u8>>(CHUNKS);
        let (give_back, empty) = sync_channel::<Vec<u8>>(CHUNKS);
        for _ in 1..CHUNKS {
            give_back.send(Vec::with_capacity(CHUNK)).expect("the receiver is here");
        }
        let writer = std::thread::Builder::new().name("journal".into()).spawn(move || {
            for mut chunk in to_write {
                file.write_all(&chunk)?;
                chunk.clear();
                let _ = give_back.try_send(chunk);
            }
            file.flush()
        })?;
        Ok(Journal { buf: Vec::with_capacity(CHUNK), full: Some(full), empty, writer: Some(writer), lost: 0 })
    }

    fn put(&mut self, tag: u8, payload: &[u8]) {
        if self.buf.len() + 1 + payload.len() > CHUNK {
            match self.empty.try_recv() {
                Ok(next) => {
                    let done = std::mem::replace(&mut self.buf, next);
                    if let Some(full) = &self.full {
                        // The channel holds every buffer there is: never full.
                        let _ = full.try_send(done);
                    }
                }
                Err(_) => {
                    self.lost += 1;
                    return;
                }
            }
        }
        self.buf.push(tag);
        self.buf.extend_from_slice(payload);
    }

    /// A cycle starts at `now`.
    pub fn cycle(&mut self, now: f64) {
        self.put(CYCLE, &now.to_le_bytes());
    }

    /// A message received, or sent (a command, a replan request).
    pub fn message<T: Raw>(&mut self, m: &T) {
        self.put(T::TAG, m.bytes());
    }

    /// The cycle took a result of the motion worker.
    pub fn worker_result(&mut self) {
        self.put(RESULT, &[]);
    }

    /// Writes what is left and waits for the writer; the records lost, if any.
    pub fn finish(mut self) -> std::io::Result<u64> {
        let last = std::mem::take(&mut self.buf);
        if let Some(full) = self.full.take() {
            let _ = full.send(last);
        }
        if let Some(w) = self.writer.take() {
            w.join().map_err(|_| std::io::Error::other("the journal's writer panicked"))??;
        }
        Ok(self.lost)
    }
}

/// A message a cycle received.
#[derive(Clone, Debug)]
pub enum Input {
    Joints(JointState),
    Tags(Box<TagPoses>),
    Plan(Box<Plan>),
}

/// One cycle as journaled.
#[derive(Clone, Debug, Default)]
pub struct Cycle {
    pub now: f64,
    pub inputs: Vec<Input>,
    pub worker_result: bool,
    pub command: Option<JointCommand>,
    pub replan: Option<ReplanRequest>,
}

/// A journal read back.
#[derive(Clone, Debug)]
pub struct Recorded {
    pub header: Vec<(String, String)>,
    pub cycles: Vec<Cycle>,
}

impl Recorded {
    /// A header value.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.header.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

/// What a replay needs to build the same executor: its options, one `key=value` each.
pub fn header(o: &ExecutorOptions, side: u32) -> Vec<(&'static str, String)> {
    vec![
        ("mode", o.mode.name().into()),
        ("rate", format!("{:?}", o.rate)),
        ("drift_threshold", format!("{:?}", o.drift_threshold)),
        ("drift_anywhere", o.drift_anywhere.to_string()),
        ("stale_after", format!("{:?}", o.stale_after)),
        ("joints_stale_after", format!("{:?}", o.joints_stale_after)),
        ("resume_tolerance", format!("{:?}", o.resume_tolerance)),
        ("invalid_hold", format!("{:?}", o.invalid_hold)),
        ("settle", format!("{:?}", o.settle)),
        ("request_every", format!("{:?}", o.request_every)),
        ("max_replans", o.max_replans.to_string()),
        ("side", side.to_string()),
    ]
}

/// The options and the arm a journal's header gives (the worker scripted by the journal).
pub fn options(r: &Recorded) -> Result<(ExecutorOptions, u32), String> {
    let get = |k: &str| r.get(k).ok_or_else(|| format!("the journal's header has no {k}"));
    let num = |k: &str| -> Result<f64, String> {
        get(k)?.parse::<f64>().map_err(|_| format!("the journal's header: {k} is not a number"))
    };
    let mode = Mode::parse(get("mode")?).ok_or("the journal's header: an unknown mode")?;
    let options = ExecutorOptions {
        mode,
        rate: num("rate")?,
        drift_threshold: num("drift_threshold")?,
        // Journals from before the option replanned on any drift.
        drift_anywhere: match r.get("drift_anywhere") {
            None | Some("true") => true,
            Some("false") => false,
            Some(_) => return Err("the journal's header: drift_anywhere is neither true nor false".into()),
        },
        stale_after: num("stale_after")?,
        joints_stale_after: num("joints_stale_after")?,
        resume_tolerance: num("resume_tolerance")?,
        invalid_hold: num("invalid_hold")?,
        settle: num("settle")?,
        request_every: num("request_every")?,
        max_replans: num("max_replans")? as u32,
        inline_worker: true,
        scripted_worker: true,
    };
    Ok((options, num("side")? as u32))
}

/// Why a journal cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum JournalError {
    #[error("not an executor journal (no PHIMJRNL at its start)")]
    NotAJournal,
    #[error("journal format {0}: this phim reads format {FORMAT}")]
    Format(u32),
    #[error("damaged at byte {at}: {what}")]
    Damaged { at: usize, what: String },
}

/// Reads a whole journal.
pub fn read(bytes: &[u8]) -> Result<Recorded, JournalError> {
    if bytes.len() < 16 || &bytes[..8] != MAGIC {
        return Err(JournalError::NotAJournal);
    }
    let u32_at = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
    let format = u32_at(8);
    if format != FORMAT {
        return Err(JournalError::Format(format));
    }
    let n = u32_at(12) as usize;
    let damaged = |at: usize, what: &str| JournalError::Damaged { at, what: what.into() };
    let text = bytes.get(16..16 + n).ok_or_else(|| damaged(16, "the header is cut short"))?;
    let text = std::str::from_utf8(text).map_err(|_| damaged(16, "the header is not UTF-8"))?;
    let header = text
        .lines()
        .map(|l| l.split_once('=').map(|(k, v)| (k.to_string(), v.to_string())))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| damaged(16, "a header line without '='"))?;
    let mut cycles: Vec<Cycle> = Vec::new();
    let mut at = 16 + n;
    while at < bytes.len() {
        let tag = bytes[at];
        let size = match tag {
            CYCLE => 8,
            JOINTS => JointState::SIZE,
            TAGS => TagPoses::SIZE,
            PLAN => Plan::SIZE,
            RESULT => 0,
            COMMAND => JointCommand::SIZE,
            REPLAN => ReplanRequest::SIZE,
            other => return Err(damaged(at, &format!("an unknown record {other:#04x}"))),
        };
        let payload = bytes.get(at + 1..at + 1 + size).ok_or_else(|| damaged(at, "the last record is cut short"))?;
        if tag == CYCLE {
            cycles.push(Cycle { now: f64::from_le_bytes(payload.try_into().expect("8 bytes")), ..Cycle::default() });
        } else {
            let cycle = cycles.last_mut().ok_or_else(|| damaged(at, "a record before the first cycle"))?;
            match tag {
                JOINTS => cycle.inputs.push(Input::Joints(JointState::from_bytes(payload))),
                TAGS => cycle.inputs.push(Input::Tags(Box::new(TagPoses::from_bytes(payload)))),
                PLAN => cycle.inputs.push(Input::Plan(Box::new(Plan::from_bytes(payload)))),
                RESULT => cycle.worker_result = true,
                COMMAND => cycle.command = Some(JointCommand::from_bytes(payload)),
                _ => cycle.replan = Some(ReplanRequest::from_bytes(payload)),
            }
        }
        at += 1 + size;
    }
    Ok(Recorded { header, cycles })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The wire's layouts have no padding: their sizes are the sums of their fields'.
    #[test]
    fn the_messages_journaled_as_bytes_have_no_padding() {
        assert_eq!(JointState::SIZE, 8 + 8 + 4 + 4 + 7 * 8 * 2);
        assert_eq!(JointCommand::SIZE, 8 + 8 + 4 * 4 + 7 * 8 * 3);
        assert_eq!(ReplanRequest::SIZE, 8 + 8 + 4 + 4 + 8 + 8 + 16);
        let tag = 4 + 4 + 5 * 8 + 4 + 4;
        assert_eq!(TagPoses::SIZE, 8 + 8 + 4 + 4 + shm_types::MAX_TAGS * tag);
        let pose = 4 + 4 + 3 * 8;
        let action = 4 + 4 + 8 + 8 + shm_types::MAX_WAYPOINTS * 16 + shm_types::MAX_OBJECTS * pose;
        let start = 4 + 4 + shm_types::MAX_OBJECTS * pose;
        assert_eq!(Plan::SIZE, 8 + 8 + 4 + 4 + 8 + start + shm_types::MAX_ACTIONS * action);
    }

    #[test]
    fn what_is_written_reads_back_and_damage_is_named() {
        let dir = std::env::temp_dir().join(format!("phim-journal-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("executor.journal");
        let mut j = Journal::create(&path, &[("mode", "open-loop".into()), ("rate", "100".into())]).unwrap();
        // Enough cycles to fill more than one buffer.
        let frame = TagPoses::empty(7, 9);
        for k in 0..400u64 {
            j.cycle(k as f64 * 0.01);
            j.message(&JointState { seq: k, positions: [k as f64; 7], ..Default::default() });
            j.message(&frame);
            if k == 3 {
                j.worker_result();
            }
            j.message(&JointCommand { seq: k, ..Default::default() });
        }
        assert_eq!(j.finish().unwrap(), 0);
        let bytes = std::fs::read(&path).unwrap();
        let r = read(&bytes).unwrap();
        assert_eq!((r.get("mode"), r.get("rate")), (Some("open-loop"), Some("100")));
        assert_eq!(r.cycles.len(), 400);
        assert!(r.cycles[3].worker_result && !r.cycles[4].worker_result);
        assert_eq!(r.cycles[399].now, 3.99);
        assert!(matches!(&r.cycles[250].inputs[0], Input::Joints(js) if js.positions == [250.0; 7]));
        assert!(matches!(&r.cycles[250].inputs[1], Input::Tags(t) if **t == frame));
        assert_eq!(r.cycles[399].command.unwrap().seq, 399);
        // Damage: cut, an unknown record, another format, not a journal.
        let cut = read(&bytes[..bytes.len() - 3]).unwrap_err();
        assert!(matches!(cut, JournalError::Damaged { ref what, .. } if what.contains("cut short")), "{cut}");
        let mut bad = bytes.clone();
        let first_record = 16 + u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        bad[first_record] = b'?';
        assert!(read(&bad).unwrap_err().to_string().contains("unknown record 0x3f"));
        let mut old = bytes.clone();
        old[8] = 9;
        assert_eq!(read(&old).unwrap_err(), JournalError::Format(9));
        assert_eq!(read(b"hello world, not a journal").unwrap_err(), JournalError::NotAJournal);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
