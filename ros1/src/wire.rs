//! ROS 1's serialization: little-endian numbers, a string or a variable-length array
//! prefixed with its length (u32), `time` as seconds and nanoseconds (u32 each), fields in
//! the order the definition lists them.

/// A message that can cross a TCPROS connection.
pub trait Message: Sized + Send + 'static {
    /// The full type name, `package/Type`.
    const TYPE: &'static str;
    /// Appends the serialized message (without its length prefix) to `out`.
    fn encode(&self, out: &mut Vec<u8>);
    /// Reads one message from a frame's body.
    fn decode(r: &mut Reader) -> Result<Self, DecodeError>;
}

/// A frame that does not hold the message it should.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{type_name}: {message} (at byte {at} of {len})")]
pub struct DecodeError {
    pub type_name: &'static str,
    pub message: String,
    pub at: usize,
    pub len: usize,
}

/// ROS time: seconds and nanoseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Time {
    pub secs: u32,
    pub nsecs: u32,
}

impl Time {
    /// Now, by the wall clock (what ROS stamps messages with).
    pub fn now() -> Time {
        let d = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
        Time { secs: d.as_secs() as u32, nsecs: d.subsec_nanos() }
    }
}

/// Appends fields to a message being encoded.
pub mod put {
    use super::Time;

    pub fn u8(out: &mut Vec<u8>, v: u8) {
        out.push(v);
    }
    pub fn bool(out: &mut Vec<u8>, v: bool) {
        out.push(v as u8);
    }
    pub fn u32(out: &mut Vec<u8>, v: u32) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(out: &mut Vec<u8>, v: i32) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f32(out: &mut Vec<u8>, v: f32) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(out: &mut Vec<u8>, v: f64) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    pub fn time(out: &mut Vec<u8>, t: Time) {
        u32(out, t.secs);
        u32(out, t.nsecs);
    }
    pub fn string(out: &mut Vec<u8>, s: &str) {
        u32(out, s.len() as u32);
        out.extend_from_slice(s.as_bytes());
    }
    pub fn f64s(out: &mut Vec<u8>, v: &[f64]) {
        u32(out, v.len() as u32);
        v.iter().for_each(|x| f64(out, *x));
    }
    pub fn strings(out: &mut Vec<u8>, v: &[String]) {
        u32(out, v.len() as u32);
        v.iter().for_each(|s| string(out, s));
    }
}

/// Reads the fields of a frame's body, in order.
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    type_name: &'static str,
}

impl<'a> Reader<'a> {
    pub fn new(type_name: &'static str, bytes: &'a [u8]) -> Reader<'a> {
        Reader { bytes, at: 0, type_name }
    }

    fn error(&self, message: String) -> DecodeError {
        DecodeError { type_name: self.type_name, message, at: self.at, len: self.bytes.len() }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], DecodeError> {
        if self.bytes.len() - self.at < n {
            return Err(self.error(format!("{what}: {n} bytes needed, {} left", self.bytes.len() - self.at)));
        }
        let out = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(out)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], DecodeError> {
        Ok(self.take(N, what)?.try_into().expect("take returns N bytes"))
    }

    pub fn u8(&mut self, what: &str) -> Result<u8, DecodeError> {
        Ok(self.array::<1>(what)?[0])
    }
    pub fn bool(&mut self, what: &str) -> Result<bool, DecodeError> {
        Ok(self.u8(what)? != 0)
    }
    pub fn u32(&mut self, what: &str) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }
    pub fn i32(&mut self, what: &str) -> Result<i32, DecodeError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }
    pub fn f32(&mut self, what: &str) -> Result<f32, DecodeError> {
        Ok(f32::from_le_bytes(self.array(what)?))
    }
    pub fn f64(&mut self, what: &str) -> Result<f64, DecodeError> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }
    pub fn time(&mut self, what: &str) -> Result<Time, DecodeError> {
        Ok(Time { secs: self.u32(what)?, nsecs: self.u32(what)? })
    }

    /// A length prefix, checked against what is left (each element takes at least
    /// `element_size` bytes), so a corrupt length cannot make us allocate gigabytes.
    fn length(&mut self, what: &str, element_size: usize) -> Result<usize, DecodeError> {
        let n = self.u32(what)? as usize;
        if n.saturating_mul(element_size) > self.bytes.len() - self.at {
            return Err(self.error(format!("{what}: length {n} exceeds the frame")));
        }
        Ok(n)
    }

    pub fn string(&mut self, what: &str) -> Result<String, DecodeError> {
        let n = self.length(what, 1)?;
        let bytes = self.take(n, what)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| self.error(format!("{what}: not UTF-8")))
    }
    pub fn f64s(&mut self, what: &str) -> Result<Vec<f64>, DecodeError> {
        let n = self.length(what, 8)?;
        (0..n).map(|_| self.f64(what)).collect()
    }
    pub fn strings(&mut self, what: &str) -> Result<Vec<String>, DecodeError> {
        let n = self.length(what, 4)?;
        (0..n).map(|_| self.string(what)).collect()
    }

    /// The frame must hold nothing more.
    pub fn finish(&self) -> Result<(), DecodeError> {
        if self.at != self.bytes.len() {
            return Err(self.error(format!("{} bytes after the message", self.bytes.len() - self.at)));
        }
        Ok(())
    }
}

/// Decodes a whole frame body as `M`.
pub fn decode<M: Message>(body: &[u8]) -> Result<M, DecodeError> {
    let mut r = Reader::new(M::TYPE, body);
    let m = M::decode(&mut r)?;
    r.finish()?;
    Ok(m)
}

/// Encodes `m` into a fresh buffer.
pub fn encode<M: Message>(m: &M) -> Vec<u8> {
    let mut out = Vec::new();
    m.encode(&mut out);
    out
}
