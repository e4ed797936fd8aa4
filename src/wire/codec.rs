//! The byte format, in one entry point: [`encode`] and [`decode`].
//!
//! A payload is an envelope: the magic bytes `GRL`, the protocol
//! [`VERSION`], then one [`Message`], all serde + bincode 2 in its standard
//! configuration (little-endian, variable-length integers). Decoding refuses
//! anything larger than [`MAX_BYTES`], anything not starting with the magic,
//! another version (reported as such, with both numbers) and trailing bytes.
//! The golden-byte tests below pin the format: changing them means bumping
//! [`VERSION`].

use super::messages::Message;
use bincode::config::{Configuration, Limit, LittleEndian, Varint};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The protocol version this build speaks.
pub const VERSION: u16 = 2;
/// Marks a grail envelope.
pub const MAGIC: [u8; 3] = *b"GRL";
/// The largest payload accepted or produced.
pub const MAX_BYTES: usize = 64 * 1024;

type Config = Configuration<LittleEndian, Varint, Limit<MAX_BYTES>>;

fn config() -> Config {
    bincode::config::standard().with_limit::<MAX_BYTES>()
}

#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum WireError {
    #[error("payload of {0} bytes exceeds the limit of {MAX_BYTES}")]
    TooLarge(usize),
    #[error("not a grail envelope")]
    NotGrail,
    #[error("protocol version {theirs} met this build's version {ours}")]
    Version { theirs: u16, ours: u16 },
    #[error("malformed payload: {0}")]
    Malformed(String),
    #[error("{0} trailing bytes after the message")]
    Trailing(usize),
    #[error("cannot encode: {0}")]
    Encode(String),
}

#[derive(Serialize, Deserialize)]
struct Header {
    magic: [u8; 3],
    version: u16,
}

#[derive(Serialize)]
struct Envelope<'a> {
    magic: [u8; 3],
    version: u16,
    payload: &'a Message,
}

/// The bytes of `message` in this build's envelope.
pub fn encode(message: &Message) -> Result<Vec<u8>, WireError> {
    encode_as(VERSION, message)
}

/// The bytes of `message` in an envelope claiming `version`; only tests
/// and tools that imitate other builds need anything but [`encode`].
pub fn encode_as(version: u16, message: &Message) -> Result<Vec<u8>, WireError> {
    let envelope = Envelope {
        magic: MAGIC,
        version,
        payload: message,
    };
    let bytes = bincode::serde::encode_to_vec(&envelope, config())
        .map_err(|e| WireError::Encode(e.to_string()))?;
    if bytes.len() > MAX_BYTES {
        return Err(WireError::TooLarge(bytes.len()));
    }
    Ok(bytes)
}

/// The message in `bytes`, which must be exactly one envelope of this version.
pub fn decode(bytes: &[u8]) -> Result<Message, WireError> {
    if bytes.len() > MAX_BYTES {
        return Err(WireError::TooLarge(bytes.len()));
    }
    let (header, used): (Header, usize) =
        bincode::serde::decode_from_slice(bytes, config()).map_err(|_| WireError::NotGrail)?;
    if header.magic != MAGIC {
        return Err(WireError::NotGrail);
    }
    if header.version != VERSION {
        return Err(WireError::Version {
            theirs: header.version,
            ours: VERSION,
        });
    }
    let rest = &bytes[used..];
    let (message, n): (Message, usize) = bincode::serde::decode_from_slice(rest, config())
        .map_err(|e| WireError::Malformed(e.to_string()))?;
    if n != rest.len() {
        return Err(WireError::Trailing(rest.len() - n));
    }
    Ok(message)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::messages::*;
    use crate::world::WorldState;

    fn command() -> Message {
        Message::Command(Command {
            seq: 300,
            goal: 2,
            action: Some([0.5, -1.0, 0.0, 1.0]),
        })
    }

    #[test]
    fn golden_bytes_of_a_command() {
        let bytes = encode(&command()).unwrap();
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 2,            // magic, version 2
            1,                              // variant 1: Command
            251, 0x2c, 0x01,                // seq 300 (varint: 251 then u16 LE)
            2,                              // goal
            1,                              // Some
            0, 0, 0, 0, 0, 0, 0xe0, 0x3f,   // 0.5
            0, 0, 0, 0, 0, 0, 0xf0, 0xbf,   // -1.0
            0, 0, 0, 0, 0, 0, 0, 0,         // 0.0
            0, 0, 0, 0, 0, 0, 0xf0, 0x3f,   // 1.0
        ];
        assert_eq!(bytes, golden);
        assert_eq!(decode(&golden).unwrap(), command());
    }

    #[test]
    fn golden_bytes_of_a_choice_request() {
        let m = Message::Call(SelectorCall {
            seq: 7,
            call: Call::Choose {
                trial: 4,
                state: WorldState {
                    context: vec![true],
                    on: vec![false, true],
                },
            },
        });
        let bytes = encode(&m).unwrap();
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 2,
            2,          // variant 2: Call
            7,          // seq
            0,          // Call::Choose
            4,          // trial
            1, 1,       // context: len 1, true
            2, 0, 1,    // on: len 2, false, true
        ];
        assert_eq!(bytes, golden);
        assert_eq!(decode(&golden).unwrap(), m);
    }

    #[test]
    fn golden_bytes_of_feedback() {
        // Version 2 added `shortcut` to the outcome (and to trial records).
        let m = Message::Call(SelectorCall {
            seq: 9,
            call: Call::Feedback(crate::experiment::lockstep::Outcome {
                trial: 3,
                state: WorldState {
                    context: vec![],
                    on: vec![true],
                },
                goal: 1,
                success: true,
                steps: 12,
                wasted: false,
                shortcut: true,
                next: None,
            }),
        });
        let bytes = encode(&m).unwrap();
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 2,
            2,          // variant 2: Call
            9,          // seq
            1,          // Call::Feedback
            3,          // trial
            0,          // context: len 0
            1, 1,       // on: len 1, true
            1,          // goal
            1,          // success
            12,         // steps
            0,          // wasted
            1,          // shortcut
            0,          // next: None
        ];
        assert_eq!(bytes, golden);
        assert_eq!(decode(&golden).unwrap(), m);
    }

    #[test]
    fn refusals_name_what_is_wrong() {
        let good = encode(&command()).unwrap();
        let mut trailing = good.clone();
        trailing.push(0);
        assert_eq!(decode(&trailing), Err(WireError::Trailing(1)));
        assert!(matches!(
            decode(&good[..good.len() - 3]),
            Err(WireError::Malformed(_))
        ));
        assert_eq!(decode(b"garbage!"), Err(WireError::NotGrail));
        assert_eq!(decode(&[]), Err(WireError::NotGrail));
        let other = encode_as(9, &command()).unwrap();
        assert_eq!(
            decode(&other),
            Err(WireError::Version {
                theirs: 9,
                ours: VERSION
            })
        );
        assert_eq!(
            decode(&vec![0; MAX_BYTES + 1]),
            Err(WireError::TooLarge(MAX_BYTES + 1))
        );
        // A claimed vector longer than the limit is refused before allocating.
        let mut huge = vec![b'G', b'R', b'L', 2, 6, 252];
        huge.extend_from_slice(&u32::MAX.to_le_bytes());
        assert!(matches!(decode(&huge), Err(WireError::Malformed(_))));
    }

    #[test]
    fn every_prefix_of_a_message_is_refused_without_panic() {
        let m = Message::Call(SelectorCall {
            seq: 1,
            call: Call::Finish {
                train_steps: 10,
                eval_steps: 20,
            },
        });
        let bytes = encode(&m).unwrap();
        for n in 0..bytes.len() {
            assert!(decode(&bytes[..n]).is_err(), "prefix {n} accepted");
        }
        assert_eq!(decode(&bytes).unwrap(), m);
    }
}
