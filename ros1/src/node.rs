//! A ROS 1 node: registered with the master, serving the slave XML-RPC API that peers call
//! (`requestTopic` to reach a publication, `publisherUpdate` when publishers come and go),
//! with publishers and subscribers over TCPROS. Threads do the waiting — the accept loops,
//! one reader per connected publisher — so `publish` and `try_recv` never block on a peer
//! for longer than a write timeout.

use crate::definition;
use crate::http::{self, Uri, CONNECT_TIMEOUT};
use crate::tcpros::{self, Header};
use crate::wire::{self, Message};
use crate::xmlrpc::Value;
use std::collections::VecDeque;
use std::io::Write;
use std::marker::PhantomData;
use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// A write to a subscriber that takes longer than this drops the subscriber: a peer that
/// stopped reading must not stall the publisher's loop.
const WRITE_TIMEOUT: Duration = Duration::from_millis(100);

/// What can go wrong talking to ROS.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RosError {
    #[error("ROS master URI {uri:?}: {why} (expected http://HOST:PORT, e.g. http://localhost:11311)")]
    BadUri { uri: String, why: String },
    #[error("no ROS master at {uri}: {reason} (is roscore running there, and is ROS_MASTER_URI right?)")]
    MasterUnreachable { uri: String, reason: String },
    #[error("the ROS master refused {method} {topic}: {message}")]
    Refused { method: &'static str, topic: String, message: String },
    #[error("{0}")]
    Definition(#[from] definition::DefinitionError),
    #[error("{0}")]
    Io(String),
}

/// A subscription as the slave API sees it: told about publishers.
trait Link: Send + Sync {
    fn topic(&self) -> &str;
    fn type_name(&self) -> &'static str;
    fn connect(self: Arc<Self>, publishers: &[String]);
}

/// A publication as the slave API sees it.
struct Publication {
    topic: String,
    type_name: &'static str,
    port: u16,
}

struct NodeShared {
    name: String,
    master: Uri,
    master_text: String,
    /// The host peers reach us at.
    host: String,
    api: String,
    stop: AtomicBool,
    shutdown_requested: AtomicBool,
    publications: Mutex<Vec<Publication>>,
    subscriptions: Mutex<Vec<Arc<dyn Link>>>,
}

impl NodeShared {
    fn master_call(&self, method: &'static str, topic: &str, params: &[Value]) -> Result<Value, RosError> {
        let reply = http::call(&self.master, method, params)
            .map_err(|reason| RosError::MasterUnreachable { uri: self.master_text.clone(), reason })?;
        match reply.as_array() {
            Some([code, _, value]) if code.as_int() == Some(1) => Ok(value.clone()),
            Some([_, message, _]) => Err(RosError::Refused {
                method,
                topic: topic.into(),
                message: message.as_str().unwrap_or("").to_string(),
            }),
            _ => {
                Err(RosError::Refused { method, topic: topic.into(), message: format!("a malformed answer {reply:?}") })
            }
        }
    }

    /// Tells the master that `topic` is no longer published or subscribed (`method`).
    fn unregister(&self, method: &'static str, topic: &str) {
        let params = [self.name.as_str().into(), topic.into(), self.api.as_str().into()];
        let _ = self.master_call(method, topic, &params);
    }

    /// Answers one slave API call.
    fn answer(&self, method: &str, params: &[Value]) -> Value {
        let ok = |v: Value| Value::Array(vec![Value::Int(1), Value::from(""), v]);
        let refuse = |m: String| Value::Array(vec![Value::Int(-1), Value::Str(m), Value::Int(0)]);
        let topic = params.get(1).and_then(Value::as_str).unwrap_or("");
        match method {
            "requestTopic" => {
                let publications = self.publications.lock().expect("not poisoned");
                match publications.iter().find(|p| p.topic == topic) {
                    Some(p) => Value::Array(vec![
                        Value::Int(1),
                        Value::Str(format!("ready on {}:{}", self.host, p.port)),
                        Value::Array(vec!["TCPROS".into(), self.host.as_str().into(), Value::Int(p.port as i32)]),
                    ]),
                    None => refuse(format!("{} does not publish {topic}", self.name)),
                }
            }
            "publisherUpdate" => {
                let publishers: Vec<String> = params
                    .get(2)
                    .and_then(Value::as_array)
                    .map(|a| a.iter().filter_map(Value::as_str).map(String::from).collect())
                    .unwrap_or_default();
                let links: Vec<_> = self.subscriptions.lock().expect("not poisoned").clone();
                links.into_iter().filter(|l| l.topic() == topic).for_each(|l| l.connect(&publishers));
                ok(Value::Int(0))
            }
            "getPid" => ok(Value::Int(std::process::id() as i32)),
            "getMasterUri" => ok(Value::Str(self.master_text.clone())),
            "getPublications" => ok(Value::Array(
                self.publications
                    .lock()
                    .expect("not poisoned")
                    .iter()
                    .map(|p| Value::Array(vec![p.topic.as_str().into(), p.type_name.into()]))
                    .collect(),
            )),
            "getSubscriptions" => ok(Value::Array(
                self.subscriptions
                    .lock()
                    .expect("not poisoned")
                    .iter()
                    .map(|s| Value::Array(vec![s.topic().into(), s.type_name().into()]))
                    .collect(),
            )),
            "getBusInfo" | "getBusStats" => ok(Value::Array(vec![])),
            "paramUpdate" => ok(Value::Int(0)),
            "shutdown" => {
                self.shutdown_requested.store(true, Ordering::SeqCst);
                ok(Value::Int(0))
            }
            other => refuse(format!("unknown method {other}")),
        }
    }
}

/// Accepts connections on `listener` until `stop`, handing each to `handle`. A dummy
/// connection wakes it to stop.
fn accept_loop(
    listener: TcpListener,
    stop: impl Fn() -> bool + Send + 'static,
    handle: impl Fn(TcpStream) + Send + 'static,
) {
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            if stop() {
                break;
            }
            if let Ok(s) = stream {
                handle(s);
            }
        }
    });
}

/// Wakes an accept loop blocked on `port` so that it sees its stop flag.
fn wake(port: u16) {
    let _ = TcpStream::connect_timeout(&SocketAddr::from(([127, 0, 0, 1], port)), Duration::from_millis(200));
}

/// The address peers reach this machine at: ROS_IP, ROS_HOSTNAME, or the local address of
/// the route to the master.
fn own_host(master: &SocketAddr) -> String {
    for var in ["ROS_IP", "ROS_HOSTNAME"] {
        if let Ok(v) = std::env::var(var) {
            if !v.is_empty() {
                return v;
            }
        }
    }
    UdpSocket::bind("0.0.0.0:0")
        .and_then(|s| s.connect(master).and_then(|()| s.local_addr()))
        .map_or_else(|_| "127.0.0.1".to_string(), |a| a.ip().to_string())
}

/// A node. Dropping it stops its server; publishers and subscribers unregister when they
/// are dropped.
pub struct Node {
    shared: Arc<NodeShared>,
    port: u16,
}

impl Node {
    /// Registers nothing yet: checks that the master at `master_uri` answers (within a
    /// couple of seconds) and starts the node's XML-RPC server. `name` is the node's name
    /// (a leading '/' is added).
    pub fn new(master_uri: &str, name: &str) -> Result<Node, RosError> {
        let bad = |why: String| RosError::BadUri { uri: master_uri.into(), why };
        let master = Uri::parse(master_uri).map_err(bad)?;
        let unreachable = |reason: String| RosError::MasterUnreachable { uri: master_uri.into(), reason };
        let master_addr = master.socket_addr().map_err(unreachable)?;
        let name = if name.starts_with('/') { name.to_string() } else { format!("/{name}") };
        let host = own_host(&master_addr);
        let listener = TcpListener::bind("0.0.0.0:0").map_err(|e| RosError::Io(format!("the node's server: {e}")))?;
        let port = listener.local_addr().map_err(|e| RosError::Io(e.to_string()))?.port();
        let shared = Arc::new(NodeShared {
            api: format!("http://{host}:{port}/"),
            name,
            master,
            master_text: master_uri.into(),
            host,
            stop: AtomicBool::new(false),
            shutdown_requested: AtomicBool::new(false),
            publications: Mutex::new(Vec::new()),
            subscriptions: Mutex::new(Vec::new()),
        });
        let caller = Value::from(shared.name.as_str());
        http::call(&shared.master, "getPid", &[caller]).map_err(unreachable)?;
        let (a, b) = (shared.clone(), shared.clone());
        accept_loop(
            listener,
            move || a.stop.load(Ordering::SeqCst),
            move |s| {
                let _ = http::serve(s, |m, p| b.answer(m, p));
            },
        );
        Ok(Node { shared, port })
    }

    pub fn name(&self) -> &str {
        &self.shared.name
    }

    /// The node's XML-RPC URI, as the master knows it.
    pub fn api(&self) -> &str {
        &self.shared.api
    }

    /// Whether a peer asked this node to shut down (`rosnode kill`).
    pub fn shutdown_requested(&self) -> bool {
        self.shared.shutdown_requested.load(Ordering::SeqCst)
    }

    /// Publishes `topic` (a global name, "/robot/..."). With `latch`, the last message
    /// goes to every subscriber that connects later. With `nodelay`, every connection
    /// sends without Nagle's delay (TCP_NODELAY), whatever the subscriber asks.
    pub fn advertise<M: Message>(&self, topic: &str, latch: bool, nodelay: bool) -> Result<Publisher<M>, RosError> {
        let md5sum = definition::md5sum(M::TYPE)?;
        let definition = definition::full_text(M::TYPE)?;
        let listener = TcpListener::bind("0.0.0.0:0").map_err(|e| RosError::Io(format!("publishing {topic}: {e}")))?;
        let port = listener.local_addr().map_err(|e| RosError::Io(e.to_string()))?.port();
        let link = Arc::new(PublisherShared {
            topic: topic.into(),
            md5sum,
            definition,
            latch,
            nodelay,
            caller: self.shared.name.clone(),
            stop: AtomicBool::new(false),
            connections: Mutex::new(Vec::new()),
            latched: Mutex::new(None),
            buffer: Mutex::new(Vec::new()),
            type_name: M::TYPE,
        });
        let (a, b) = (link.clone(), link.clone());
        accept_loop(listener, move || a.stop.load(Ordering::SeqCst), move |s| b.accept(s));
        self.shared.publications.lock().expect("not poisoned").push(Publication {
            topic: topic.into(),
            type_name: M::TYPE,
            port,
        });
        let params = [self.shared.name.as_str().into(), topic.into(), M::TYPE.into(), self.shared.api.as_str().into()];
        if let Err(e) = self.shared.master_call("registerPublisher", topic, &params) {
            link.stop.store(true, Ordering::SeqCst);
            wake(port);
            return Err(e);
        }
        Ok(Publisher { link, node: self.shared.clone(), port, _type: PhantomData })
    }

    /// Subscribes to `topic`, keeping the newest `queue` messages.
    pub fn subscribe<M: Message>(&self, topic: &str, queue: usize) -> Result<Subscriber<M>, RosError> {
        let link = Arc::new(SubscriberShared::<M> {
            topic: topic.into(),
            md5sum: definition::md5sum(M::TYPE)?,
            definition: definition::full_text(M::TYPE)?,
            caller: self.shared.name.clone(),
            queue: Mutex::new(VecDeque::new()),
            arrived: Condvar::new(),
            capacity: queue.max(1),
            connected: Mutex::new(Vec::new()),
            error: Mutex::new(None),
            received: AtomicU64::new(0),
            stop: AtomicBool::new(false),
        });
        self.shared.subscriptions.lock().expect("not poisoned").push(link.clone());
        let params = [self.shared.name.as_str().into(), topic.into(), M::TYPE.into(), self.shared.api.as_str().into()];
        let publishers = self.shared.master_call("registerSubscriber", topic, &params)?;
        let uris: Vec<String> =
            publishers.as_array().unwrap_or(&[]).iter().filter_map(Value::as_str).map(String::from).collect();
        link.clone().connect(&uris);
        Ok(Subscriber { link, node: self.shared.clone() })
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        wake(self.port);
    }
}

struct PublisherShared {
    topic: String,
    type_name: &'static str,
    md5sum: String,
    definition: String,
    latch: bool,
    nodelay: bool,
    caller: String,
    stop: AtomicBool,
    connections: Mutex<Vec<TcpStream>>,
    latched: Mutex<Option<Vec<u8>>>,
    /// The frame being written (length and body), reused: publishing allocates nothing once
    /// it is large enough.
    buffer: Mutex<Vec<u8>>,
}

impl PublisherShared {
    /// A subscriber connects: headers exchanged, the latched message sent.
    fn accept(&self, mut stream: TcpStream) {
        let _ = stream.set_read_timeout(Some(CONNECT_TIMEOUT));
        let Ok(theirs) = tcpros::read_header(&mut stream) else { return };
        let wanted = theirs.get("md5sum").unwrap_or("");
        if wanted != "*" && wanted != self.md5sum {
            let error = format!(
                "{} publishes {} with md5sum {}, not {wanted} ({})",
                self.topic,
                self.type_name,
                self.md5sum,
                theirs.get("type").unwrap_or("?")
            );
            let _ = stream.write_all_header(&Header(vec![("error".into(), error)]));
            return;
        }
        let _ = stream.set_nodelay(self.nodelay);
        let _ = stream.set_write_timeout(Some(WRITE_TIMEOUT));
        let ours = Header(vec![
            ("callerid".into(), self.caller.clone()),
            ("topic".into(), self.topic.clone()),
            ("type".into(), self.type_name.into()),
            ("md5sum".into(), self.md5sum.clone()),
            ("message_definition".into(), self.definition.clone()),
            ("latching".into(), if self.latch { "1" } else { "0" }.into()),
        ]);
        if stream.write_all_header(&ours).is_err() {
            return;
        }
        if let Some(last) = self.latched.lock().expect("not poisoned").as_ref() {
            if stream.write_all(last).is_err() {
                return;
            }
        }
        self.connections.lock().expect("not poisoned").push(stream);
    }
}

trait WriteHeader {
    fn write_all_header(&mut self, h: &Header) -> std::io::Result<()>;
}

impl WriteHeader for TcpStream {
    fn write_all_header(&mut self, h: &Header) -> std::io::Result<()> {
        self.write_all(&h.encode())
    }
}

/// Publishes one topic.
pub struct Publisher<M: Message> {
    link: Arc<PublisherShared>,
    node: Arc<NodeShared>,
    port: u16,
    _type: PhantomData<fn(M)>,
}

impl<M: Message> Publisher<M> {
    /// Sends `message` to every connected subscriber; returns how many it reached. A
    /// subscriber whose connection fails (or stalls past the write timeout) is dropped.
    pub fn publish(&self, message: &M) -> usize {
        let mut buffer = self.link.buffer.lock().expect("not poisoned");
        tcpros::start_frame(&mut buffer);
        message.encode(&mut buffer);
        tcpros::finish_frame(&mut buffer);
        let mut connections = self.link.connections.lock().expect("not poisoned");
        connections.retain_mut(|s| s.write_all(&buffer).is_ok());
        if self.link.latch {
            *self.link.latched.lock().expect("not poisoned") = Some(buffer.clone());
        }
        connections.len()
    }

    /// Subscribers connected now.
    pub fn subscribers(&self) -> usize {
        self.link.connections.lock().expect("not poisoned").len()
    }

    pub fn topic(&self) -> &str {
        &self.link.topic
    }
}

impl<M: Message> Drop for Publisher<M> {
    fn drop(&mut self) {
        self.node.unregister("unregisterPublisher", &self.link.topic);
        self.node.publications.lock().expect("not poisoned").retain(|p| p.port != self.port);
        self.link.stop.store(true, Ordering::SeqCst);
        wake(self.port);
        for s in self.link.connections.lock().expect("not poisoned").drain(..) {
            let _ = s.shutdown(Shutdown::Both);
        }
    }
}

struct SubscriberShared<M> {
    topic: String,
    md5sum: String,
    definition: String,
    caller: String,
    queue: Mutex<VecDeque<M>>,
    arrived: Condvar,
    capacity: usize,
    /// The publishers connected to, with a handle to close each connection.
    connected: Mutex<Vec<(String, TcpStream)>>,
    /// The last thing that went wrong (a refused connection, a frame that did not decode).
    error: Mutex<Option<String>>,
    received: AtomicU64,
    stop: AtomicBool,
}

impl<M: Message> SubscriberShared<M> {
    fn fail(&self, what: String) {
        *self.error.lock().expect("not poisoned") = Some(what);
    }

    /// Connects to the publisher whose XML-RPC URI is `publisher`, then reads its
    /// messages until the connection ends.
    fn run_connection(self: Arc<Self>, publisher: String) {
        let stream = match self.open(&publisher) {
            Ok(s) => s,
            Err(e) => {
                self.fail(format!("{}: {publisher}: {e}", self.topic));
                return;
            }
        };
        let Ok(handle) = stream.try_clone() else { return };
        self.connected.lock().expect("not poisoned").push((publisher.clone(), handle));
        let mut stream = stream;
        let mut frame = Vec::new();
        while !self.stop.load(Ordering::SeqCst) {
            match tcpros::read_frame(&mut stream, &mut frame) {
                Ok(true) => match wire::decode::<M>(&frame) {
                    Ok(m) => {
                        let mut queue = self.queue.lock().expect("not poisoned");
                        if queue.len() == self.capacity {
                            queue.pop_front();
                        }
                        queue.push_back(m);
                        self.received.fetch_add(1, Ordering::Relaxed);
                        self.arrived.notify_all();
                    }
                    Err(e) => {
                        self.fail(format!("{}: from {publisher}: {e}", self.topic));
                        break;
                    }
                },
                Ok(false) => break,
                Err(e) => {
                    if !self.stop.load(Ordering::SeqCst) {
                        self.fail(format!("{}: from {publisher}: {e}", self.topic));
                    }
                    break;
                }
            }
        }
        self.connected.lock().expect("not poisoned").retain(|(p, _)| *p != publisher);
    }

    fn open(&self, publisher: &str) -> Result<TcpStream, String> {
        let uri = Uri::parse(publisher)?;
        let protocols = Value::Array(vec![Value::Array(vec!["TCPROS".into()])]);
        let reply =
            http::call(&uri, "requestTopic", &[self.caller.as_str().into(), self.topic.as_str().into(), protocols])?;
        let (host, port) = match reply.as_array() {
            Some([code, _, params]) if code.as_int() == Some(1) => match params.as_array() {
                Some([proto, host, port]) if proto.as_str() == Some("TCPROS") => {
                    (host.as_str().unwrap_or("").to_string(), port.as_int().unwrap_or(0))
                }
                _ => return Err(format!("offers no TCPROS: {params:?}")),
            },
            Some([_, message, _]) => return Err(format!("refused requestTopic: {}", message.as_str().unwrap_or(""))),
            _ => return Err(format!("answered requestTopic with {reply:?}")),
        };
        let addr = Uri { host, port: port as u16, path: String::new() }.socket_addr()?;
        let mut stream =
            TcpStream::connect_timeout(&addr, CONNECT_TIMEOUT).map_err(|e| format!("connecting to {addr}: {e}"))?;
        let _ = stream.set_nodelay(true);
        stream.set_read_timeout(Some(CONNECT_TIMEOUT)).map_err(|e| e.to_string())?;
        let ours = Header(vec![
            ("callerid".into(), self.caller.clone()),
            ("topic".into(), self.topic.clone()),
            ("type".into(), M::TYPE.into()),
            ("md5sum".into(), self.md5sum.clone()),
            ("message_definition".into(), self.definition.clone()),
            ("tcp_nodelay".into(), "1".into()),
        ]);
        stream.write_all_header(&ours).map_err(|e| e.to_string())?;
        let theirs = tcpros::read_header(&mut stream)?;
        if let Some(error) = theirs.get("error") {
            return Err(format!("refused the connection: {error}"));
        }
        if theirs.get("md5sum").is_some_and(|m| m != self.md5sum && m != "*") {
            return Err(format!("publishes md5sum {}, not {}", theirs.get("md5sum").unwrap_or(""), self.md5sum));
        }
        // Messages come as they come: no read timeout from here on.
        stream.set_read_timeout(None).map_err(|e| e.to_string())?;
        Ok(stream)
    }
}

impl<M: Message> Link for SubscriberShared<M> {
    fn topic(&self) -> &str {
        &self.topic
    }
    fn type_name(&self) -> &'static str {
        M::TYPE
    }
    /// Connects to every publisher not connected yet, each on a thread of its own.
    fn connect(self: Arc<Self>, publishers: &[String]) {
        let connected: Vec<String> =
            self.connected.lock().expect("not poisoned").iter().map(|(p, _)| p.clone()).collect();
        for p in publishers.iter().filter(|p| !connected.contains(p)) {
            let (me, p) = (self.clone(), p.clone());
            std::thread::spawn(move || me.run_connection(p));
        }
    }
}

/// Receives one topic.
pub struct Subscriber<M: Message> {
    link: Arc<SubscriberShared<M>>,
    node: Arc<NodeShared>,
}

impl<M: Message> Subscriber<M> {
    /// The oldest message queued, if any.
    pub fn try_recv(&self) -> Option<M> {
        self.link.queue.lock().expect("not poisoned").pop_front()
    }

    /// The oldest message queued, waiting up to `timeout` for one.
    pub fn recv_timeout(&self, timeout: Duration) -> Option<M> {
        let queue = self.link.queue.lock().expect("not poisoned");
        let (mut queue, _) =
            self.link.arrived.wait_timeout_while(queue, timeout, |q| q.is_empty()).expect("not poisoned");
        queue.pop_front()
    }

    /// Publishers connected now.
    pub fn publishers(&self) -> usize {
        self.link.connected.lock().expect("not poisoned").len()
    }

    /// Messages received so far.
    pub fn received(&self) -> u64 {
        self.link.received.load(Ordering::Relaxed)
    }

    /// The last connection or decoding failure, if any.
    pub fn last_error(&self) -> Option<String> {
        self.link.error.lock().expect("not poisoned").clone()
    }

    pub fn topic(&self) -> &str {
        &self.link.topic
    }
}

impl<M: Message> Drop for Subscriber<M> {
    fn drop(&mut self) {
        self.node.unregister("unregisterSubscriber", &self.link.topic);
        // This subscription only: another to the same topic in this node stays.
        let me = Arc::as_ptr(&self.link) as *const ();
        self.node.subscriptions.lock().expect("not poisoned").retain(|l| Arc::as_ptr(l) as *const () != me);
        self.link.stop.store(true, Ordering::SeqCst);
        for (_, s) in self.link.connected.lock().expect("not poisoned").drain(..) {
            let _ = s.shutdown(Shutdown::Both);
        }
    }
}
