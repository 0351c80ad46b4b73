//! TCPROS framing: a connection opens with a header from each side (`key=value` fields,
//! each prefixed with its length, the whole prefixed with its length), then carries
//! messages, each prefixed with its length. All lengths are little-endian u32.

use std::io::Read;

/// The largest header or message accepted (a JointState of 20 joints is ~1 kB).
pub const MAX_FRAME: usize = 16 << 20;

/// A connection header: its fields in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header(pub Vec<(String, String)>);

impl Header {
    pub fn get(&self, key: &str) -> Option<&str> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    pub fn encode(&self) -> Vec<u8> {
        let mut body = Vec::new();
        for (k, v) in &self.0 {
            body.extend_from_slice(&((k.len() + 1 + v.len()) as u32).to_le_bytes());
            body.extend_from_slice(k.as_bytes());
            body.push(b'=');
            body.extend_from_slice(v.as_bytes());
        }
        let mut out = (body.len() as u32).to_le_bytes().to_vec();
        out.extend_from_slice(&body);
        out
    }

    pub fn decode(body: &[u8]) -> Result<Header, String> {
        let mut fields = Vec::new();
        let mut rest = body;
        while !rest.is_empty() {
            if rest.len() < 4 {
                return Err("a header field without its length".into());
            }
            let n = u32::from_le_bytes(rest[..4].try_into().expect("4 bytes")) as usize;
            let field = rest.get(4..4 + n).ok_or("a header field longer than the header")?;
            let text = std::str::from_utf8(field).map_err(|_| "a header field that is not UTF-8")?;
            let (k, v) = text.split_once('=').ok_or_else(|| format!("a header field without '=': {text:?}"))?;
            fields.push((k.to_string(), v.to_string()));
            rest = &rest[4 + n..];
        }
        Ok(Header(fields))
    }
}

/// Reads one length-prefixed frame into `buf` (reused: no allocation once it is large
/// enough). False when the peer closed the connection cleanly before a frame.
pub fn read_frame(stream: &mut impl Read, buf: &mut Vec<u8>) -> Result<bool, String> {
    let mut len = [0u8; 4];
    match stream.read_exact(&mut len) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => return Ok(false),
        Err(e) => return Err(e.to_string()),
    }
    let n = u32::from_le_bytes(len) as usize;
    if n > MAX_FRAME {
        return Err(format!("a frame of {n} bytes"));
    }
    buf.clear();
    buf.resize(n, 0);
    stream.read_exact(buf).map_err(|e| e.to_string())?;
    Ok(true)
}

/// Reads a connection header.
pub fn read_header(stream: &mut impl Read) -> Result<Header, String> {
    let mut buf = Vec::new();
    if !read_frame(stream, &mut buf)? {
        return Err("the connection closed before its header".into());
    }
    Header::decode(&buf)
}

/// Starts a frame in `buf` (cleared): room for the length, which [`finish_frame`] fills in
/// once the body is appended. A frame goes out in one write: written as length then body,
/// with Nagle's algorithm on the body would wait for the peer's acknowledgement of the
/// length (up to its delayed-ACK timeout, 40 ms on Linux).
pub fn start_frame(buf: &mut Vec<u8>) {
    buf.clear();
    buf.extend_from_slice(&[0; 4]);
}

/// Fills in the length of the frame `start_frame` began.
pub fn finish_frame(buf: &mut [u8]) {
    let n = (buf.len() - 4) as u32;
    buf[..4].copy_from_slice(&n.to_le_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_is_laid_out_as_the_ros_wiki_shows() {
        // The example of wiki.ros.org/ROS/Connection Header, two of its fields.
        let h = Header(vec![("topic".into(), "/chatter".into()), ("type".into(), "std_msgs/String".into())]);
        let bytes = h.encode();
        let mut expected = 42u32.to_le_bytes().to_vec();
        expected.extend_from_slice(&14u32.to_le_bytes());
        expected.extend_from_slice(b"topic=/chatter");
        expected.extend_from_slice(&20u32.to_le_bytes());
        expected.extend_from_slice(b"type=std_msgs/String");
        assert_eq!(bytes, expected);
        assert_eq!(read_header(&mut bytes.as_slice()), Ok(h));
    }

    #[test]
    fn a_frame_is_its_length_then_its_body_and_reads_back() {
        let mut buf = vec![9, 9];
        start_frame(&mut buf);
        buf.extend_from_slice(b"abc");
        finish_frame(&mut buf);
        assert_eq!(buf, [3, 0, 0, 0, b'a', b'b', b'c']);
        let mut body = Vec::new();
        assert_eq!(read_frame(&mut buf.as_slice(), &mut body), Ok(true));
        assert_eq!(body, b"abc");
        assert_eq!(read_frame(&mut [].as_slice(), &mut body), Ok(false), "a clean end");
    }

    #[test]
    fn values_may_hold_equals_signs_and_bad_headers_are_errors() {
        let h = Header(vec![("message_definition".into(), "int32 A=1".into())]);
        assert_eq!(Header::decode(&h.encode()[4..]).unwrap().get("message_definition"), Some("int32 A=1"));
        assert!(Header::decode(&[9, 0, 0, 0, b'x']).is_err());
        assert!(Header::decode(&[1, 0, 0, 0, b'x']).unwrap_err().contains("without '='"));
        assert!(read_header(&mut [0xff, 0xff, 0xff, 0x7f].as_slice()).unwrap_err().contains("a frame of"));
    }
}
