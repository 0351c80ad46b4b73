//! What every phim process does with iceoryx2 the same way: its node, its services (with
//! a subscriber buffer of 16: a 1 kHz stream loses samples with iceoryx2's default of 2;
//! a recorder may ask for up to [`Message::MAX_BUFFER`]), and how it exits.

use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use std::fmt::Debug;
use std::process::ExitCode;

/// Samples a control subscriber holds before the oldest is dropped.
pub const BUFFER: usize = 16;

/// A payload with the largest subscriber buffer its service offers: enough for a recorder
/// that stalls for about a second (at 1 kHz for the streams), small for the big payloads.
pub trait Message: Debug + ZeroCopySend + IceoryxSend {
    const MAX_BUFFER: usize;
}

macro_rules! max_buffer {
    ($($t:ty => $n:expr),* $(,)?) => { $(impl Message for $t { const MAX_BUFFER: usize = $n; })* };
}

max_buffer! {
    crate::JointCommand => 1024,
    crate::JointState => 1024,
    crate::ExecutorStatus => 512,
    crate::TagPoses => 128,
    crate::Plan => BUFFER,
    crate::ReplanRequest => BUFFER,
}

pub type Node = iceoryx2::node::Node<ipc::Service>;
pub type Service<T> = PortFactory<ipc::Service, T, ()>;

/// An iceoryx2 failure, as text for the process's error message.
pub fn ipc_error(e: impl Debug) -> String {
    format!("iceoryx2: {e:?}")
}

/// Checks a `--time-scale`: how many times faster than real time a pipeline runs (every
/// process of it with the same value).
pub fn check_time_scale(scale: f64) -> Result<(), String> {
    // Below 0.01 (100 times slower than real time) a period at the slowest rate would no
    // longer fit a timer.
    if scale.is_finite() && (0.01..=100.0).contains(&scale) {
        Ok(())
    } else {
        Err(format!("--time-scale {scale:?}: must be from 0.01 to 100"))
    }
}

/// The process's node. iceoryx2 logs errors only (unless IOX2_LOG_LEVEL says otherwise):
/// its warning that no config file was found is noise for phim, which configures nothing.
pub fn node() -> Result<Node, String> {
    set_log_level_from_env_or(LogLevel::Error);
    NodeBuilder::new().create::<ipc::Service>().map_err(ipc_error)
}

/// The publish-subscribe service `name` for payload `T`, opened or created.
pub fn service<T: Message>(node: &Node, name: &str) -> Result<Service<T>, String> {
    let name: ServiceName = name.try_into().map_err(ipc_error)?;
    node.service_builder(&name)
        .publish_subscribe::<T>()
        .subscriber_max_buffer_size(T::MAX_BUFFER)
        .open_or_create()
        .map_err(ipc_error)
}

pub type Subscriber<T> = iceoryx2::port::subscriber::Subscriber<ipc::Service, T, ()>;

/// A subscriber to the service `name` that holds up to `T::MAX_BUFFER` samples: a
/// watcher's or a recorder's, which must miss nothing between two looks.
pub fn subscriber<T: Message>(node: &Node, name: &str) -> Result<Subscriber<T>, String> {
    service::<T>(node, name)?.subscriber_builder().buffer_size(T::MAX_BUFFER).create().map_err(ipc_error)
}

/// A control subscriber to `name`: it holds [`BUFFER`] samples, and the loop that reads
/// it drains it every cycle.
pub fn control_subscriber<T: Message>(node: &Node, name: &str) -> Result<Subscriber<T>, String> {
    service::<T>(node, name)?.subscriber_builder().buffer_size(BUFFER).create().map_err(ipc_error)
}

pub type Publisher<T> = iceoryx2::port::publisher::Publisher<ipc::Service, T, ()>;

/// A publisher on the service `name`.
pub fn publisher<T: Message>(node: &Node, name: &str) -> Result<Publisher<T>, String> {
    service::<T>(node, name)?.publisher_builder().create().map_err(ipc_error)
}

/// Sends `value` to every subscriber: a sample loaned, written in place and sent (no
/// allocation).
pub fn send<T: Message + Copy>(publisher: &Publisher<T>, value: T) -> Result<(), String> {
    publisher.loan_uninit().map_err(ipc_error)?.write_payload(value).send().map_err(ipc_error)?;
    Ok(())
}

/// The exit of a process's `run`: 0, or 2 with the message on stderr.
pub fn exit(program: &str, result: Result<(), String>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{program}: error: {e}");
            ExitCode::from(2)
        }
    }
}

/// The names of the services that exist under `prefix` (left behind, once a pipeline has
/// stopped: none, if every process left cleanly).
pub fn services_under(prefix: &str) -> Result<Vec<String>, String> {
    let mut names = Vec::new();
    use iceoryx2::service::Service as _;
    ipc::Service::list(iceoryx2::config::Config::global_config(), |service| {
        let name = service.static_details.name().to_string();
        if name.starts_with(prefix) {
            names.push(name);
        }
        CallbackProgression::Continue
    })
    .map_err(ipc_error)?;
    Ok(names)
}

/// Removes what processes that died without leaving iceoryx2 (SIGKILL) left behind;
/// returns how many dead nodes were cleaned.
pub fn remove_dead_nodes() -> Result<usize, String> {
    let mut dead = Vec::new();
    iceoryx2::node::Node::<ipc::Service>::list(iceoryx2::config::Config::global_config(), |state| {
        if let iceoryx2::node::NodeState::Dead(view) = state {
            dead.push(view);
        }
        CallbackProgression::Continue
    })
    .map_err(ipc_error)?;
    let n = dead.len();
    for view in dead {
        view.try_remove_stale_resources().map_err(ipc_error)?;
    }
    Ok(n)
}
