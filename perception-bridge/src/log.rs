//! The tag log: what perception saw, one line per tag, readable by a person and by
//! `--source replay`.
//!
//! ```text
//! # phim tag log v2: seq stamp_ns id role x y z yaw quality flags
//! 1 33000000 0 0 1.1312 -0.2743 0.1175 0 1 0
//! 1 33000000 1 1 0.7746 -0.1671 0.1175 0 1 1
//! ```
//! Lines of one frame share its seq; a frame with no tags is a line `seq stamp_ns -`.
//! A v1 log's lines (without flags) are read as flags 0.

use shm_types::{Tag, TagPoses, MAX_TAGS};
use std::fmt::Write as _;

pub const HEADER: &str = "# phim tag log v2: seq stamp_ns id role x y z yaw quality flags";

/// A log that cannot be replayed: where and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {problem}")]
pub struct LogError {
    pub file: String,
    pub line: usize,
    pub problem: String,
}

/// The frame's lines.
pub fn format_frame(f: &TagPoses) -> String {
    let mut out = String::new();
    if f.tags().is_empty() {
        let _ = writeln!(out, "{} {} -", f.seq, f.stamp_ns);
    }
    for t in f.tags() {
        let _ = writeln!(
            out,
            "{} {} {} {} {} {} {} {} {} {}",
            f.seq, f.stamp_ns, t.id, t.role, t.x, t.y, t.z, t.yaw, t.quality, t.flags
        );
    }
    out
}

/// Every frame of a log, in order, each validated.
pub fn parse(text: &str, file: &str) -> Result<Vec<TagPoses>, LogError> {
    let mut frames: Vec<TagPoses> = Vec::new();
    let mut frame_lines: Vec<usize> = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let err = |problem: String| LogError { file: file.to_string(), line, problem };
        let raw = raw.trim();
        if raw.is_empty() || raw.starts_with('#') {
            continue;
        }
        let words: Vec<&str> = raw.split_whitespace().collect();
        let int = |w: &str| w.parse::<u64>().map_err(|_| err(format!("`{w}` is not a whole number")));
        if words.len() < 3 {
            return Err(err(format!("{} fields, 3 or 10 expected", words.len())));
        }
        let (seq, stamp) = (int(words[0])?, int(words[1])?);
        if frames.last().is_none_or(|f| f.seq != seq) {
            if frames.last().is_some_and(|f| seq < f.seq) {
                return Err(err(format!(
                    "frame {seq} after frame {}: the log is out of order",
                    frames.last().map_or(0, |f| f.seq)
                )));
            }
            frames.push(TagPoses::empty(seq, stamp));
            frame_lines.push(line);
        }
        if words.len() == 3 && words[2] == "-" {
            continue;
        }
        if words.len() != 9 && words.len() != 10 {
            return Err(err(format!("{} fields, 10 expected (9 in a v1 log)", words.len())));
        }
        let num = |w: &str| w.parse::<f64>().map_err(|_| err(format!("`{w}` is not a number")));
        let frame = frames.last_mut().expect("pushed above");
        if frame.count as usize >= MAX_TAGS {
            return Err(err(format!("more than {MAX_TAGS} tags in frame {seq}")));
        }
        let small = |w: &str, what: &str| {
            int(w).and_then(|v| u32::try_from(v).map_err(|_| err(format!("{what} {v} does not fit 32 bits"))))
        };
        let tag = Tag {
            id: small(words[2], "tag id")?,
            role: small(words[3], "role")?,
            x: num(words[4])?,
            y: num(words[5])?,
            z: num(words[6])?,
            yaw: num(words[7])?,
            quality: num(words[8])?,
            flags: words.get(9).map_or(Ok(0), |w| small(w, "flags"))?,
            _reserved: 0,
        };
        frame.tags[frame.count as usize] = tag;
        frame.count += 1;
    }
    for (f, &line) in frames.iter().zip(&frame_lines) {
        f.validate().map_err(|e| LogError { file: file.to_string(), line, problem: e.to_string() })?;
    }
    Ok(frames)
}
