//! A small ROS 1 client, in-house and synchronous: what phim's Baxter bridge needs to
//! talk to a robot through a ROS master, and nothing more.
//!
//! - [`Node`]: registers with the master (XML-RPC over HTTP), serves the slave API, and
//!   opens [`Publisher`]s and [`Subscriber`]s over TCPROS, with TCP_NODELAY under the
//!   caller's control (Rethink found buffered commands reach Baxter unevenly).
//! - [`msgs`]: the messages, encoded field for field; [`definition`]: their `.msg` files
//!   (shipped in `msg/`, with origin and licence) and the MD5 sums derived from them
//!   exactly as genmsg derives them.
//!
//! ```no_run
//! use ros1::{msgs::Bool, Node};
//! let node = Node::new("http://localhost:11311", "phim_example")?;
//! let enable = node.advertise::<Bool>("/robot/set_super_enable", true, true)?;
//! enable.publish(&Bool { data: true });
//! # Ok::<(), ros1::RosError>(())
//! ```

pub mod definition;
pub mod http;
pub mod md5;
pub mod msgs;
mod node;
pub mod roscore;
pub mod tcpros;
pub mod wire;
pub mod xmlrpc;

pub use node::{Node, Publisher, RosError, Subscriber};
pub use wire::{DecodeError, Message, Time};
