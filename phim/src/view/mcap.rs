//! An MCAP file writer (mcap.dev/spec, major version 0), the few records a recording
//! needs: the header, schemas, channels, messages, the data section's end and the footer.
//! Unchunked and without a summary section, both of which the format makes optional:
//! readers (Foxglove, the `mcap` Python package) read such a file front to back.

use std::io::Write;

/// The magic at both ends of a file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

const HEADER: u8 = 0x01;
const FOOTER: u8 = 0x02;
const SCHEMA: u8 = 0x03;
const CHANNEL: u8 = 0x04;
const MESSAGE: u8 = 0x05;
const DATA_END: u8 = 0x0f;

fn string(out: &mut Vec<u8>, s: &str) {
    out.extend_from_slice(&(s.len() as u32).to_le_bytes());
    out.extend_from_slice(s.as_bytes());
}

pub struct McapWriter<W: Write> {
    out: W,
    record: Vec<u8>,
}

impl<W: Write> McapWriter<W> {
    /// Starts a file: the magic and the header (profile none, library "phim").
    pub fn new(mut out: W) -> std::io::Result<McapWriter<W>> {
        out.write_all(MAGIC)?;
        let mut w = McapWriter { out, record: Vec::new() };
        let mut content = Vec::new();
        string(&mut content, "");
        string(&mut content, concat!("phim ", env!("CARGO_PKG_VERSION")));
        w.write(HEADER, &content)?;
        Ok(w)
    }

    fn write(&mut self, opcode: u8, content: &[u8]) -> std::io::Result<()> {
        self.record.clear();
        self.record.push(opcode);
        self.record.extend_from_slice(&(content.len() as u64).to_le_bytes());
        self.record.extend_from_slice(content);
        self.out.write_all(&self.record)
    }

    /// A schema (`id` from 1): its name, encoding (e.g. "jsonschema") and text.
    pub fn schema(&mut self, id: u16, name: &str, encoding: &str, data: &str) -> std::io::Result<()> {
        let mut c = id.to_le_bytes().to_vec();
        string(&mut c, name);
        string(&mut c, encoding);
        string(&mut c, data);
        self.write(SCHEMA, &c)
    }

    /// A channel: its topic, its schema and its messages' encoding (e.g. "json").
    pub fn channel(&mut self, id: u16, schema: u16, topic: &str, encoding: &str) -> std::io::Result<()> {
        let mut c = id.to_le_bytes().to_vec();
        c.extend_from_slice(&schema.to_le_bytes());
        string(&mut c, topic);
        string(&mut c, encoding);
        c.extend_from_slice(&0u32.to_le_bytes()); // no metadata
        self.write(CHANNEL, &c)
    }

    /// A message on `channel`, logged and published at `time_ns`.
    pub fn message(&mut self, channel: u16, sequence: u32, time_ns: u64, data: &[u8]) -> std::io::Result<()> {
        let mut c = Vec::with_capacity(22 + data.len());
        c.extend_from_slice(&channel.to_le_bytes());
        c.extend_from_slice(&sequence.to_le_bytes());
        c.extend_from_slice(&time_ns.to_le_bytes());
        c.extend_from_slice(&time_ns.to_le_bytes());
        c.extend_from_slice(data);
        self.write(MESSAGE, &c)
    }

    /// Ends the file: the data section's end (its CRC 0: not computed), the footer (no
    /// summary), the magic.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.write(DATA_END, &0u32.to_le_bytes())?;
        let mut footer = Vec::new();
        footer.extend_from_slice(&0u64.to_le_bytes());
        footer.extend_from_slice(&0u64.to_le_bytes());
        footer.extend_from_slice(&0u32.to_le_bytes());
        self.write(FOOTER, &footer)?;
        self.out.write_all(MAGIC)?;
        self.out.flush()?;
        Ok(self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_magic_records_and_magic_laid_out_as_the_spec_says() {
        let mut w = McapWriter::new(Vec::new()).unwrap();
        w.schema(1, "phim.Test", "jsonschema", "{}").unwrap();
        w.channel(1, 1, "/t", "json").unwrap();
        w.message(1, 7, 42, b"{\"a\":1}").unwrap();
        let bytes = w.finish().unwrap();
        assert_eq!(&bytes[..8], MAGIC);
        assert_eq!(&bytes[bytes.len() - 8..], MAGIC);
        // Walk the records: opcode, u64 length, content.
        let mut at = 8;
        let mut opcodes = Vec::new();
        while at < bytes.len() - 8 {
            opcodes.push(bytes[at]);
            let n = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
            if bytes[at] == MESSAGE {
                let m = &bytes[at + 9..at + 9 + n];
                assert_eq!(u16::from_le_bytes(m[..2].try_into().unwrap()), 1);
                assert_eq!(u32::from_le_bytes(m[2..6].try_into().unwrap()), 7);
                assert_eq!(u64::from_le_bytes(m[6..14].try_into().unwrap()), 42);
                assert_eq!(&m[22..], b"{\"a\":1}");
            }
            at += 9 + n;
        }
        assert_eq!(at, bytes.len() - 8, "the records end where the magic starts");
        assert_eq!(opcodes, [HEADER, SCHEMA, CHANNEL, MESSAGE, DATA_END, FOOTER]);
    }
}
