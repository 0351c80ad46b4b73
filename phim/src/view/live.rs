//! `phim run --view`: the view live, over the Foxglove WebSocket protocol
//! (`foxglove.websocket.v1`): Foxglove connects to `ws://HOST:PORT`, is told the channels
//! (the view file's topics), subscribes, and receives each message as it is made; the
//! latest message of each channel goes to a subscriber at once (the shelf is drawn once).
//!
//! A small WebSocket server of its own (RFC 6455: the handshake, unfragmented frames; the
//! client's frames unmasked, ping answered, close honoured) on std's TCP, a thread per
//! viewer. A viewer that stops reading is dropped after a write stalls 100 ms: the run
//! never waits for it.

use super::sha1::{base64, sha1};
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

const GUID: &str = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";
const SUBPROTOCOL: &str = "foxglove.websocket.v1";

/// A channel as the protocol advertises it.
pub struct Channel {
    pub id: u16,
    pub topic: &'static str,
    pub schema_name: &'static str,
    pub schema: String,
}

struct Viewer {
    stream: TcpStream,
    /// (subscription id, channel id).
    subscriptions: Vec<(u32, u16)>,
    id: u64,
}

/// A message as it was sent: its time (ns) and payload.
type Sent = (u64, Vec<u8>);

struct Shared {
    viewers: Mutex<Vec<Viewer>>,
    /// The latest message of each channel.
    latest: Mutex<Vec<Option<Sent>>>,
    advertise: String,
    stop: AtomicBool,
}

pub struct LiveView {
    shared: Arc<Shared>,
    pub port: u16,
}

/// A WebSocket frame, unmasked, of `opcode` (1 text, 2 binary, 9 ping, 10 pong, 8 close).
fn frame(opcode: u8, payload: &[u8]) -> Vec<u8> {
    let mut out = vec![0x80 | opcode];
    match payload.len() {
        n if n < 126 => out.push(n as u8),
        n if n < 65536 => {
            out.push(126);
            out.extend_from_slice(&(n as u16).to_be_bytes());
        }
        n => {
            out.push(127);
            out.extend_from_slice(&(n as u64).to_be_bytes());
        }
    }
    out.extend_from_slice(payload);
    out
}

/// Reads one frame from a client: (opcode, payload), its mask removed.
fn read_frame(r: &mut impl Read) -> std::io::Result<(u8, Vec<u8>)> {
    let mut head = [0u8; 2];
    r.read_exact(&mut head)?;
    let masked = head[1] & 0x80 != 0;
    let len = match head[1] & 0x7f {
        126 => {
            let mut b = [0u8; 2];
            r.read_exact(&mut b)?;
            u16::from_be_bytes(b) as usize
        }
        127 => {
            let mut b = [0u8; 8];
            r.read_exact(&mut b)?;
            u64::from_be_bytes(b) as usize
        }
        n => n as usize,
    };
    if len > 1 << 20 {
        return Err(std::io::Error::other(format!("a frame of {len} bytes from a viewer")));
    }
    let mut mask = [0u8; 4];
    if masked {
        r.read_exact(&mut mask)?;
    }
    let mut payload = vec![0u8; len];
    r.read_exact(&mut payload)?;
    if masked {
        payload.iter_mut().enumerate().for_each(|(i, b)| *b ^= mask[i % 4]);
    }
    Ok((head[0] & 0x0f, payload))
}

/// The HTTP upgrade: the response to send, or why the request is not one.
fn handshake(stream: &mut TcpStream) -> Result<(), String> {
    let mut reader = BufReader::new(stream.try_clone().map_err(|e| e.to_string())?);
    let (mut key, mut protocols) = (None, String::new());
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).map_err(|e| e.to_string())? == 0 {
            return Err("the connection closed in the handshake".into());
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some((k, v)) = line.split_once(':') {
            match k.trim().to_ascii_lowercase().as_str() {
                "sec-websocket-key" => key = Some(v.trim().to_string()),
                "sec-websocket-protocol" => protocols = v.trim().to_string(),
                _ => {}
            }
        }
    }
    let Some(key) = key else {
        let _ = stream.write_all(b"HTTP/1.1 400 Bad Request\r\nContent-Length: 0\r\n\r\n");
        return Err("not a WebSocket request".into());
    };
    let accept = base64(&sha1(format!("{key}{GUID}").as_bytes()));
    let protocol = if protocols.split(',').any(|p| p.trim() == SUBPROTOCOL) {
        format!("Sec-WebSocket-Protocol: {SUBPROTOCOL}\r\n")
    } else {
        String::new()
    };
    let response = format!(
        "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Accept: {accept}\r\n{protocol}\r\n"
    );
    stream.write_all(response.as_bytes()).map_err(|e| e.to_string())
}

impl LiveView {
    /// Serves `channels` on `port` (0: any free one) of every interface.
    pub fn start(port: u16, channels: &[Channel]) -> std::io::Result<LiveView> {
        let listener = TcpListener::bind(("0.0.0.0", port))?;
        let port = listener.local_addr()?.port();
        let advertise = json!({"op": "advertise", "channels": channels.iter().map(|c| json!({
            "id": c.id, "topic": c.topic, "encoding": "json", "schemaName": c.schema_name,
            "schema": c.schema, "schemaEncoding": "jsonschema",
        })).collect::<Vec<Value>>()})
        .to_string();
        let slots = channels.iter().map(|c| c.id as usize).max().unwrap_or(0) + 1;
        let shared = Arc::new(Shared {
            viewers: Mutex::new(Vec::new()),
            latest: Mutex::new(vec![None; slots]),
            advertise,
            stop: AtomicBool::new(false),
        });
        let s = shared.clone();
        std::thread::Builder::new().name("view-accept".into()).spawn(move || {
            for (id, stream) in listener.incoming().enumerate() {
                if s.stop.load(Ordering::SeqCst) {
                    break;
                }
                if let Ok(stream) = stream {
                    let s = s.clone();
                    let _ = std::thread::Builder::new()
                        .name("view-client".into())
                        .spawn(move || serve(s, stream, id as u64));
                }
            }
        })?;
        Ok(LiveView { shared, port })
    }

    /// A message on channel `id` at `ns`, to every viewer subscribed to it.
    pub fn send(&self, id: u16, ns: u64, payload: &[u8]) {
        if let Some(slot) = self.shared.latest.lock().expect("not poisoned").get_mut(id as usize) {
            *slot = Some((ns, payload.to_vec()));
        }
        let mut viewers = self.shared.viewers.lock().expect("not poisoned");
        viewers.retain_mut(|v| {
            v.subscriptions
                .iter()
                .filter(|(_, c)| *c == id)
                .all(|(sub, _)| v.stream.write_all(&data(*sub, ns, payload)).is_ok())
        });
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        let _ = TcpStream::connect(("127.0.0.1", self.port));
        for v in self.shared.viewers.lock().expect("not poisoned").drain(..) {
            let mut s = v.stream;
            let _ = s.write_all(&frame(8, &[]));
            let _ = s.shutdown(std::net::Shutdown::Both);
        }
    }
}

/// A Message Data frame: opcode 1, the subscription, the time, the payload.
fn data(subscription: u32, ns: u64, payload: &[u8]) -> Vec<u8> {
    let mut body = Vec::with_capacity(13 + payload.len());
    body.push(0x01);
    body.extend_from_slice(&subscription.to_le_bytes());
    body.extend_from_slice(&ns.to_le_bytes());
    body.extend_from_slice(payload);
    frame(2, &body)
}

/// One viewer: the handshake, the server's info and channels, then its requests.
fn serve(shared: Arc<Shared>, mut stream: TcpStream, id: u64) {
    let _ = stream.set_read_timeout(Some(Duration::from_secs(5)));
    if handshake(&mut stream).is_err() {
        return;
    }
    let _ = stream.set_read_timeout(None);
    let _ = stream.set_write_timeout(Some(Duration::from_millis(100)));
    let _ = stream.set_nodelay(true);
    let info = json!({"op": "serverInfo", "name": "phim", "capabilities": [], "supportedEncodings": [], "metadata": {},
                      "sessionId": format!("{}", std::process::id())});
    let hello = [frame(1, info.to_string().as_bytes()), frame(1, shared.advertise.as_bytes())].concat();
    let Ok(writer) = stream.try_clone() else { return };
    if stream.write_all(&hello).is_err() {
        return;
    }
    shared.viewers.lock().expect("not poisoned").push(Viewer { stream: writer, subscriptions: Vec::new(), id });
    while let Ok((opcode, payload)) = read_frame(&mut stream) {
        match opcode {
            1 => on_request(&shared, id, &payload),
            9 => {
                let mut viewers = shared.viewers.lock().expect("not poisoned");
                if let Some(v) = viewers.iter_mut().find(|v| v.id == id) {
                    let _ = v.stream.write_all(&frame(10, &payload));
                }
            }
            8 => break,
            _ => {}
        }
        if shared.stop.load(Ordering::SeqCst) {
            break;
        }
    }
    shared.viewers.lock().expect("not poisoned").retain(|v| v.id != id);
}

/// A subscribe or unsubscribe; a new subscription gets its channel's latest message.
fn on_request(shared: &Shared, id: u64, payload: &[u8]) {
    let Ok(request) = serde_json::from_slice::<Value>(payload) else { return };
    let mut viewers = shared.viewers.lock().expect("not poisoned");
    let Some(viewer) = viewers.iter_mut().find(|v| v.id == id) else { return };
    match request["op"].as_str() {
        Some("subscribe") => {
            for s in request["subscriptions"].as_array().into_iter().flatten() {
                let (Some(sub), Some(channel)) = (s["id"].as_u64(), s["channelId"].as_u64()) else { continue };
                viewer.subscriptions.push((sub as u32, channel as u16));
                let latest = shared.latest.lock().expect("not poisoned");
                if let Some(Some((ns, last))) = latest.get(channel as usize) {
                    let _ = viewer.stream.write_all(&data(sub as u32, *ns, last));
                }
            }
        }
        Some("unsubscribe") => {
            let gone: Vec<u64> =
                request["subscriptionIds"].as_array().into_iter().flatten().filter_map(Value::as_u64).collect();
            viewer.subscriptions.retain(|(sub, _)| !gone.contains(&(*sub as u64)));
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_carry_their_length_in_the_three_sizes_and_a_masked_frame_reads_back() {
        assert_eq!(frame(1, b"hi")[..2], [0x81, 2]);
        let mid = frame(2, &[0; 300]);
        assert_eq!((mid[1], u16::from_be_bytes([mid[2], mid[3]])), (126, 300));
        let big = frame(2, &vec![0; 70_000]);
        assert_eq!(big[1], 127);
        // A client's masked text frame.
        let mask = [1u8, 2, 3, 4];
        let mut bytes = vec![0x81, 0x80 | 5];
        bytes.extend_from_slice(&mask);
        bytes.extend(b"hello".iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
        assert_eq!(read_frame(&mut bytes.as_slice()).unwrap(), (1, b"hello".to_vec()));
    }
}
