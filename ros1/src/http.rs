//! XML-RPC's transport: one HTTP POST per call, one connection per call (what rospy and
//! roscpp do with the master), with timeouts so that an absent peer is an error, not a hang.

use crate::xmlrpc::{self, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

/// How long a peer may take to accept a connection, and to answer.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);
pub const ANSWER_TIMEOUT: Duration = Duration::from_secs(5);
/// The largest request or response read (a master's answer is a few kilobytes).
const MAX_BODY: usize = 1 << 20;

/// An `http://host:port[/path]` URI, resolved.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Uri {
    pub host: String,
    pub port: u16,
    pub path: String,
}

impl Uri {
    pub fn parse(uri: &str) -> Result<Uri, String> {
        let rest = uri.strip_prefix("http://").ok_or("not an http:// URI")?;
        let (authority, path) = rest.split_once('/').map_or((rest, ""), |(a, p)| (a, p));
        let (host, port) = authority.rsplit_once(':').ok_or("no port")?;
        let port = port.parse().map_err(|_| format!("port {port:?} is not a number"))?;
        if host.is_empty() {
            return Err("no host".into());
        }
        Ok(Uri { host: host.into(), port, path: format!("/{path}") })
    }

    pub fn socket_addr(&self) -> Result<SocketAddr, String> {
        (self.host.as_str(), self.port)
            .to_socket_addrs()
            .map_err(|e| format!("cannot resolve {}: {e}", self.host))?
            .next()
            .ok_or_else(|| format!("{} resolves to no address", self.host))
    }
}

/// Reads an HTTP message's head and body (by Content-Length, or to the end).
fn read_message(stream: &mut impl Read) -> Result<(String, String), String> {
    let mut reader = BufReader::new(stream);
    let mut first = String::new();
    reader.read_line(&mut first).map_err(|e| e.to_string())?;
    let mut length = None;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).map_err(|e| e.to_string())? == 0 {
            return Err("the connection closed in the HTTP header".into());
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some((k, v)) = line.split_once(':') {
            if k.trim().eq_ignore_ascii_case("content-length") {
                length = Some(v.trim().parse::<usize>().map_err(|_| format!("bad Content-Length {v:?}"))?);
            }
        }
    }
    let mut body = Vec::new();
    match length {
        Some(n) if n > MAX_BODY => return Err(format!("a body of {n} bytes")),
        Some(n) => {
            body.resize(n, 0);
            reader.read_exact(&mut body).map_err(|e| e.to_string())?;
        }
        None => {
            reader.take(MAX_BODY as u64).read_to_end(&mut body).map_err(|e| e.to_string())?;
        }
    }
    Ok((first.trim_end().to_string(), String::from_utf8(body).map_err(|_| "a body that is not UTF-8")?))
}

/// Calls `method` at `uri`; the response's value, or why there is none.
pub fn call(uri: &Uri, method: &str, params: &[Value]) -> Result<Value, String> {
    let addr = uri.socket_addr()?;
    let mut stream =
        TcpStream::connect_timeout(&addr, CONNECT_TIMEOUT).map_err(|e| format!("connecting to {addr}: {e}"))?;
    stream.set_read_timeout(Some(ANSWER_TIMEOUT)).map_err(|e| e.to_string())?;
    stream.set_write_timeout(Some(ANSWER_TIMEOUT)).map_err(|e| e.to_string())?;
    let body = xmlrpc::call(method, params);
    let request = format!(
        "POST {} HTTP/1.1\r\nHost: {}:{}\r\nUser-Agent: phim-ros1\r\nContent-Type: text/xml\r\nContent-Length: {}\r\n\
         Connection: close\r\n\r\n{body}",
        uri.path,
        uri.host,
        uri.port,
        body.len()
    );
    stream.write_all(request.as_bytes()).map_err(|e| format!("sending {method} to {addr}: {e}"))?;
    let (status, body) = read_message(&mut stream).map_err(|e| format!("the answer to {method} from {addr}: {e}"))?;
    if status.split_whitespace().nth(1).is_none_or(|code| code != "200") {
        return Err(format!("{addr} answered {method} with {status:?}"));
    }
    xmlrpc::parse_response(&body).map_err(|e| format!("the answer to {method} from {addr}: {e}"))
}

/// Serves one call on an accepted connection: reads it, answers with `handle`'s value.
pub fn serve(mut stream: TcpStream, handle: impl FnOnce(&str, &[Value]) -> Value) -> Result<(), String> {
    stream.set_read_timeout(Some(ANSWER_TIMEOUT)).map_err(|e| e.to_string())?;
    stream.set_write_timeout(Some(ANSWER_TIMEOUT)).map_err(|e| e.to_string())?;
    let (_, body) = read_message(&mut stream)?;
    let answer = match xmlrpc::parse_call(&body) {
        Ok((method, params)) => handle(&method, &params),
        Err(e) => Value::Array(vec![Value::Int(-1), Value::Str(e.to_string()), Value::Int(0)]),
    };
    let body = xmlrpc::response(&answer);
    let response = format!(
        "HTTP/1.1 200 OK\r\nContent-Type: text/xml\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    );
    stream.write_all(response.as_bytes()).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_parse_and_bad_ones_say_why() {
        assert_eq!(
            Uri::parse("http://robot.local:11311/"),
            Ok(Uri { host: "robot.local".into(), port: 11311, path: "/".into() })
        );
        assert_eq!(Uri::parse("http://10.0.0.2:40123").unwrap().path, "/");
        assert_eq!(Uri::parse("robot:11311"), Err("not an http:// URI".into()));
        assert_eq!(Uri::parse("http://robot/"), Err("no port".into()));
        assert!(Uri::parse("http://robot:abc/").unwrap_err().contains("not a number"));
    }

    #[test]
    fn a_call_reaches_a_server_and_comes_back() {
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        let server = std::thread::spawn(move || {
            let (stream, _) = listener.accept().unwrap();
            serve(stream, |method, params| Value::Array(vec![Value::from(method), params[0].clone()])).unwrap();
        });
        let uri = Uri::parse(&format!("http://127.0.0.1:{port}/")).unwrap();
        let v = call(&uri, "getPid", &[Value::from("/caller")]).unwrap();
        assert_eq!(v, Value::Array(vec![Value::from("getPid"), Value::from("/caller")]));
        server.join().unwrap();
    }

    #[test]
    fn nobody_listening_is_an_error_at_once() {
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let uri = Uri::parse(&format!("http://127.0.0.1:{port}/")).unwrap();
        let e = call(&uri, "getPid", &[]).unwrap_err();
        assert!(e.contains("connecting to 127.0.0.1"), "{e}");
    }
}
