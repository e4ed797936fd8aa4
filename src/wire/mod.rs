//! The wire: what the actors say to each other, where, and in which bytes.
//!
//! Every role links this one protocol module, so there is exactly one
//! definition of the messages ([`messages`]), of the key expressions under
//! `grail/<run-id>/…` ([`keys`]) and of the byte format ([`codec`]: serde +
//! bincode 2 inside a versioned envelope). [`inbox`] is the one place where
//! received bytes become messages, so bad input is counted and dropped the
//! same way everywhere.

pub mod codec;
pub(crate) mod inbox;
pub mod keys;
pub mod messages;

pub use codec::{WireError, decode, encode};
pub use inbox::Inbox;
pub use keys::Keys;
pub use messages::Message;
