//! Where received bytes become messages: each role decodes through one
//! [`Inbox`], which drops what does not decode (logged with its key and
//! counted), reports a peer on another protocol version once, and keeps the
//! counts for the role's report.

use super::codec::{WireError, decode};
use super::messages::Message;
use std::fmt;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

#[derive(Debug, Default)]
pub struct Inbox {
    received: AtomicU64,
    dropped: AtomicU64,
    wrong_version: AtomicU64,
    unexpected: AtomicU64,
    version_reported: AtomicBool,
}

/// A snapshot of an [`Inbox`]'s counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counts {
    /// Payloads that decoded.
    pub received: u64,
    /// Payloads that did not decode.
    pub dropped: u64,
    /// Envelopes of another protocol version.
    pub wrong_version: u64,
    /// Messages that decoded but made no sense where they arrived.
    pub unexpected: u64,
}

impl fmt::Display for Counts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "received {}, dropped {} undecodable, {} of another version, {} unexpected",
            self.received, self.dropped, self.wrong_version, self.unexpected
        )
    }
}

impl Inbox {
    /// The message in `bytes` that arrived on `key`, or `None` (and a count).
    pub fn open(&self, key: &str, bytes: &[u8]) -> Option<Message> {
        match decode(bytes) {
            Ok(m) => {
                self.received.fetch_add(1, Ordering::Relaxed);
                Some(m)
            }
            Err(WireError::Version { theirs, ours }) => {
                self.wrong_version.fetch_add(1, Ordering::Relaxed);
                if !self.version_reported.swap(true, Ordering::Relaxed) {
                    tracing::warn!(
                        "a peer speaks grail protocol version {theirs}, this build speaks {ours}: ignoring its messages (first seen on {key})"
                    );
                }
                None
            }
            Err(e) => {
                self.dropped.fetch_add(1, Ordering::Relaxed);
                tracing::warn!("dropped a payload on {key}: {e}");
                None
            }
        }
    }

    /// A message that decoded but is not what `key` carries.
    pub fn unexpected(&self, key: &str, what: &str) {
        self.unexpected.fetch_add(1, Ordering::Relaxed);
        tracing::warn!("ignored a message on {key}: {what}");
    }

    pub fn counts(&self) -> Counts {
        Counts {
            received: self.received.load(Ordering::Relaxed),
            dropped: self.dropped.load(Ordering::Relaxed),
            wrong_version: self.wrong_version.load(Ordering::Relaxed),
            unexpected: self.unexpected.load(Ordering::Relaxed),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::codec::{encode, encode_as};
    use crate::wire::messages::Control;

    #[test]
    fn counts_drops_and_versions() {
        let inbox = Inbox::default();
        let m = Message::Control(Control::End { trials: 3 });
        assert_eq!(inbox.open("k", &encode(&m).unwrap()), Some(m.clone()));
        assert_eq!(inbox.open("k", b"\xff\x00junk"), None);
        assert_eq!(inbox.open("k", &encode_as(7, &m).unwrap()), None);
        assert_eq!(inbox.open("k", &encode_as(7, &m).unwrap()), None);
        let c = inbox.counts();
        assert_eq!((c.received, c.dropped, c.wrong_version), (1, 1, 2));
    }
}
