//! The wire: the messages phim's processes share through iceoryx2, and their services.
//!
//! Every payload is `#[repr(C)]`, fixed-size and `ZeroCopySend`: arrays and a count, no
//! `String`, `Vec` or pointer, so it can live in shared memory. Fields that carry a choice
//! (a tag's role, a command's mode) are plain integers, not Rust enums: a subscriber must
//! never materialise an invalid enum from bytes another process wrote. Every receiver
//! calls the type's `validate` before using a message: finite numbers, counts within the
//! arrays, known codes; a message that fails is rejected, not partly used.
//!
//! Service names live in [`services`], with the wire version in each name, so that two
//! builds with different layouts never talk to each other.

mod messages;
pub mod process;
pub mod services;
mod validate;

pub use messages::*;
pub use validate::{Field, WireError, MAX_DISTANCE, MAX_JOINT};
