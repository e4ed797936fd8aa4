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
pub const VERSION: u16 = 3;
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
    use crate::experiment::records::{EvalRecord, TrialRecord};
    use crate::wire::messages::*;
    use crate::world::WorldState;
    use proptest::prelude::*;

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
            b'G', b'R', b'L', 3,            // magic, version 3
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
            b'G', b'R', b'L', 3,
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
            b'G', b'R', b'L', 3,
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

    /// `message` encodes to exactly `golden`, and `golden` decodes back to it.
    fn assert_golden(message: &Message, golden: &[u8]) {
        assert_eq!(encode(message).unwrap(), golden, "encoding of {message:?}");
        assert_eq!(&decode(golden).unwrap(), message);
    }

    fn step() -> Message {
        Message::Step(StepRequest {
            seq: 70_000,
            goal: 1,
            begin: true,
            learn: Some(Learn {
                reward: 1.0,
                next: [0.5, -0.5, 0.25, 0.0],
                success: true,
            }),
            act: Some(Act {
                obs: [1.0, 2.0, -1.0, 0.75],
                explore: false,
            }),
        })
    }

    #[test]
    fn golden_bytes_of_a_step_request() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,            // magic, version 3
            0,                              // variant 0: Step
            252, 0x70, 0x11, 0x01, 0x00,    // seq 70000 (varint: 252 then u32 LE)
            1,                              // goal
            1,                              // begin: true
            1,                              // learn: Some
            0, 0, 0, 0, 0, 0, 0xf0, 0x3f,   //   reward 1.0
            0, 0, 0, 0, 0, 0, 0xe0, 0x3f,   //   next[0] 0.5
            0, 0, 0, 0, 0, 0, 0xe0, 0xbf,   //   next[1] -0.5
            0, 0, 0, 0, 0, 0, 0xd0, 0x3f,   //   next[2] 0.25
            0, 0, 0, 0, 0, 0, 0, 0,         //   next[3] 0.0
            1,                              //   success: true
            1,                              // act: Some
            0, 0, 0, 0, 0, 0, 0xf0, 0x3f,   //   obs[0] 1.0
            0, 0, 0, 0, 0, 0, 0, 0x40,      //   obs[1] 2.0
            0, 0, 0, 0, 0, 0, 0xf0, 0xbf,   //   obs[2] -1.0
            0, 0, 0, 0, 0, 0, 0xe8, 0x3f,   //   obs[3] 0.75
            0,                              //   explore: false
        ];
        assert_golden(&step(), &golden);
    }

    #[test]
    fn golden_bytes_of_a_bare_step_request() {
        let m = Message::Step(StepRequest {
            seq: 0,
            goal: 1000,
            begin: false,
            learn: None,
            act: None,
        });
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            0,                  // variant 0: Step
            0,                  // seq
            251, 0xe8, 0x03,    // goal 1000 (varint: 251 then u16 LE)
            0,                  // begin: false
            0,                  // learn: None
            0,                  // act: None
        ];
        assert_golden(&m, &golden);
    }

    fn reply_goal() -> Message {
        Message::Reply(SelectorReply {
            seq: 10,
            reply: Answer::Goal(3),
        })
    }

    #[test]
    fn golden_bytes_of_a_goal_reply() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            3,          // variant 3: Reply
            10,         // seq
            0,          // Answer::Goal
            3,          // goal
        ];
        assert_golden(&reply_goal(), &golden);
    }

    fn reply_progress() -> Message {
        Message::Reply(SelectorReply {
            seq: 11,
            reply: Answer::Progress(crate::agent::competence::Progress {
                before: 0.25,
                after: 0.75,
                im: 0.5,
            }),
        })
    }

    #[test]
    fn golden_bytes_of_a_progress_reply() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            3,                              // variant 3: Reply
            11,                             // seq
            1,                              // Answer::Progress
            0, 0, 0, 0, 0, 0, 0xd0, 0x3f,   // before 0.25
            0, 0, 0, 0, 0, 0, 0xe8, 0x3f,   // after 0.75
            0, 0, 0, 0, 0, 0, 0xe0, 0x3f,   // im 0.5
        ];
        assert_golden(&reply_progress(), &golden);
    }

    #[test]
    fn golden_bytes_of_a_done_reply() {
        let m = Message::Reply(SelectorReply {
            seq: 300,
            reply: Answer::Done,
        });
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            3,                  // variant 3: Reply
            251, 0x2c, 0x01,    // seq 300
            2,                  // Answer::Done (a unit variant: no body)
        ];
        assert_golden(&m, &golden);
    }

    fn evaluated() -> Message {
        Message::Call(SelectorCall {
            seq: 12,
            call: Call::Evaluated(vec![
                EvalRecord {
                    trial: 0,
                    goal: "a".into(),
                    performance: 1.0,
                },
                EvalRecord {
                    trial: 300,
                    goal: "bc".into(),
                    performance: 0.5,
                },
            ]),
        })
    }

    #[test]
    fn golden_bytes_of_an_evaluation_call() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            2,                              // variant 2: Call
            12,                             // seq
            2,                              // Call::Evaluated
            2,                              // records: len 2
            0,                              // [0] trial
            1, b'a',                        // [0] goal: len 1, "a"
            0, 0, 0, 0, 0, 0, 0xf0, 0x3f,   // [0] performance 1.0
            251, 0x2c, 0x01,                // [1] trial 300
            2, b'b', b'c',                  // [1] goal: len 2, "bc"
            0, 0, 0, 0, 0, 0, 0xe0, 0x3f,   // [1] performance 0.5
        ];
        assert_golden(&evaluated(), &golden);
    }

    fn finish() -> Message {
        Message::Call(SelectorCall {
            seq: 13,
            call: Call::Finish {
                train_steps: 70_000,
                eval_steps: 20,
            },
        })
    }

    #[test]
    fn golden_bytes_of_a_finish_call() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            2,                              // variant 2: Call
            13,                             // seq
            3,                              // Call::Finish
            252, 0x70, 0x11, 0x01, 0x00,    // train_steps 70000
            20,                             // eval_steps
        ];
        assert_golden(&finish(), &golden);
    }

    fn world_state() -> Message {
        Message::WorldState {
            trial: 1 << 32,
            state: WorldState {
                context: vec![false, true],
                on: vec![true, true, false],
            },
        }
    }

    #[test]
    fn golden_bytes_of_a_world_state() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            4,                                          // variant 4: WorldState
            253, 0, 0, 0, 0, 0x01, 0, 0, 0,             // trial 2^32 (varint: 253 then u64 LE)
            2, 0, 1,                                    // context: len 2, false, true
            3, 1, 1, 0,                                 // on: len 3, true, true, false
        ];
        assert_golden(&world_state(), &golden);
    }

    fn trial() -> Message {
        Message::Trial(TrialRecord {
            trial: 12,
            epoch: 3,
            goal: "b".into(),
            state: "cf=1|a=0".into(),
            success: true,
            steps: 251,
            competence: 0.75,
            intrinsic_reward: -0.5,
            wasted: false,
            shortcut: true,
        })
    }

    #[test]
    fn golden_bytes_of_a_trial_record() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            5,                              // variant 5: Trial
            12,                             // trial
            3,                              // epoch
            1, b'b',                        // goal: len 1, "b"
            8, b'c', b'f', b'=', b'1',      // state: len 8, "cf=1|a=0"
               b'|', b'a', b'=', b'0',
            1,                              // success
            251, 0xfb, 0x00,                // steps 251 (the first two-byte varint)
            0, 0, 0, 0, 0, 0, 0xe8, 0x3f,   // competence 0.75
            0, 0, 0, 0, 0, 0, 0xe0, 0xbf,   // intrinsic_reward -0.5
            0,                              // wasted
            1,                              // shortcut
        ];
        assert_golden(&trial(), &golden);
    }

    fn evaluation() -> Message {
        Message::Evaluation(vec![EvalRecord {
            trial: 100,
            goal: "c".into(),
            performance: 0.125,
        }])
    }

    #[test]
    fn golden_bytes_of_an_evaluation() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            6,                              // variant 6: Evaluation
            1,                              // records: len 1
            100,                            // trial
            1, b'c',                        // goal: len 1, "c"
            0, 0, 0, 0, 0, 0, 0xc0, 0x3f,   // performance 0.125
        ];
        assert_golden(&evaluation(), &golden);
        #[rustfmt::skip]
        let empty: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            6,                              // variant 6: Evaluation
            0,                              // records: len 0
        ];
        assert_golden(&Message::Evaluation(vec![]), &empty);
    }

    fn values() -> Message {
        Message::Values {
            trial: 7,
            goal: 1000,
            values: vec![0.5, -2.0, 1.5],
        }
    }

    #[test]
    fn golden_bytes_of_values() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            7,                              // variant 7: Values
            7,                              // trial
            251, 0xe8, 0x03,                // goal 1000
            3,                              // values: len 3
            0, 0, 0, 0, 0, 0, 0xe0, 0x3f,   // 0.5
            0, 0, 0, 0, 0, 0, 0, 0xc0,      // -2.0
            0, 0, 0, 0, 0, 0, 0xf8, 0x3f,   // 1.5
        ];
        assert_golden(&values(), &golden);
    }

    fn end() -> Message {
        Message::Control(Control::End { trials: 6000 })
    }

    #[test]
    fn golden_bytes_of_the_end() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            8,                  // variant 8: Control
            0,                  // Control::End
            251, 0x70, 0x17,    // trials 6000
        ];
        assert_golden(&end(), &golden);
    }

    #[test]
    fn golden_bytes_of_state_calls_and_replies() {
        let save = Message::State(StateCall {
            seq: 5,
            goal: Some(2),
            op: StateOp::Save {
                done: 300,
                keep: 100,
            },
        });
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            10,                 // variant 10: State
            5,                  // seq
            1, 2,               // Some(goal 2)
            0,                  // StateOp::Save
            251, 0x2c, 0x01,    // done 300
            100,                // keep 100
        ];
        assert_golden(&save, &golden);
        let restore = Message::State(StateCall {
            seq: 6,
            goal: None,
            op: StateOp::Restore { done: 0 },
        });
        assert_golden(&restore, &[b'G', b'R', b'L', 3, 10, 6, 0, 1, 0]);
        let saved = Message::StateDone(StateReply {
            seq: 7,
            goal: Some(1),
            outcome: Ok(300),
        });
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            11,                 // variant 11: StateDone
            7,                  // seq
            1, 1,               // Some(goal 1)
            0,                  // Ok
            251, 0x2c, 0x01,    // 300
        ];
        assert_golden(&saved, &golden);
        let refused = Message::StateDone(StateReply {
            seq: 8,
            goal: None,
            outcome: Err("no".into()),
        });
        assert_golden(&refused, &[b'G', b'R', b'L', 3, 11, 8, 0, 1, 2, b'n', b'o']);
        let unsynced = Message::Unsynced { seq: 9 };
        assert_golden(&unsynced, &[b'G', b'R', b'L', 3, 12, 9]);
    }

    fn motion() -> Message {
        Message::Motion(Motion {
            trial: 2,
            goal: 0,
            step: 480,
            poses: vec![
                Pose {
                    joints: [0.0, 0.5, 1.0, -1.0],
                    on: 0,
                },
                Pose {
                    joints: [0.25, -0.5, 2.0, 1.5],
                    on: 0b101,
                },
            ],
        })
    }

    #[test]
    fn golden_bytes_of_a_motion() {
        #[rustfmt::skip]
        let golden: Vec<u8> = vec![
            b'G', b'R', b'L', 3,
            9,                              // variant 9: Motion
            2,                              // trial
            0,                              // goal
            251, 0xe0, 0x01,                // step 480
            2,                              // poses: len 2
            0, 0, 0, 0, 0, 0, 0, 0,         // [0] joints[0] 0.0
            0, 0, 0, 0, 0, 0, 0xe0, 0x3f,   // [0] joints[1] 0.5
            0, 0, 0, 0, 0, 0, 0xf0, 0x3f,   // [0] joints[2] 1.0
            0, 0, 0, 0, 0, 0, 0xf0, 0xbf,   // [0] joints[3] -1.0
            0,                              // [0] on
            0, 0, 0, 0, 0, 0, 0xd0, 0x3f,   // [1] joints[0] 0.25
            0, 0, 0, 0, 0, 0, 0xe0, 0xbf,   // [1] joints[1] -0.5
            0, 0, 0, 0, 0, 0, 0, 0x40,      // [1] joints[2] 2.0
            0, 0, 0, 0, 0, 0, 0xf8, 0x3f,   // [1] joints[3] 1.5
            0b101,                          // [1] on: spheres 0 and 2
        ];
        assert_golden(&motion(), &golden);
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
        let mut huge = vec![b'G', b'R', b'L', 3, 6, 252];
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

    /// Valid messages of most shapes, for the fuzz below to mutate.
    fn samples() -> Vec<Message> {
        vec![
            command(),
            step(),
            reply_goal(),
            reply_progress(),
            evaluated(),
            finish(),
            world_state(),
            trial(),
            evaluation(),
            values(),
            end(),
            motion(),
            Message::State(StateCall {
                seq: 5,
                goal: Some(2),
                op: StateOp::Save {
                    done: 300,
                    keep: 100,
                },
            }),
            Message::StateDone(StateReply {
                seq: 8,
                goal: None,
                outcome: Err("no".into()),
            }),
            Message::Unsynced { seq: 9 },
        ]
    }

    /// One edit of a valid encoding; positions are reduced modulo its length.
    #[derive(Debug, Clone)]
    enum Mutation {
        /// XOR the byte at a position with a nonzero mask.
        Flip(usize, u8),
        /// Keep only a prefix.
        Truncate(usize),
        /// Insert a byte before a position.
        Insert(usize, u8),
    }

    fn mutation() -> impl Strategy<Value = Mutation> {
        prop_oneof![
            (any::<usize>(), 1..=u8::MAX).prop_map(|(i, mask)| Mutation::Flip(i, mask)),
            any::<usize>().prop_map(Mutation::Truncate),
            (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Insert(i, b)),
        ]
    }

    fn mutate(mut bytes: Vec<u8>, mutations: &[Mutation]) -> Vec<u8> {
        for m in mutations {
            match *m {
                Mutation::Flip(i, mask) if !bytes.is_empty() => {
                    let i = i % bytes.len();
                    bytes[i] ^= mask;
                }
                Mutation::Flip(..) => {}
                Mutation::Truncate(n) => bytes.truncate(n % (bytes.len() + 1)),
                Mutation::Insert(i, b) => bytes.insert(i % (bytes.len() + 1), b),
            }
        }
        bytes
    }

    /// `decode` refuses or accepts `bytes` without panicking (a panic fails
    /// the case), and anything it accepts survives a round trip: it
    /// re-encodes, and those bytes decode to the same message. Equality is
    /// bit-exact on the re-encoding, so a flipped float that became NaN
    /// still compares.
    fn decodes_soundly(bytes: &[u8]) -> Result<(), TestCaseError> {
        if let Ok(m) = decode(bytes) {
            let again = encode(&m);
            prop_assert!(
                again.is_ok(),
                "accepted {m:?} does not re-encode: {again:?}"
            );
            let again = again.unwrap();
            let back = decode(&again);
            prop_assert!(back.is_ok(), "re-encoding of {m:?} refused: {back:?}");
            let back = back.unwrap();
            prop_assert_eq!(encode(&back).unwrap(), again);
            let same = back == m || format!("{back:?}") == format!("{m:?}");
            prop_assert!(same, "{:?} came back as {:?}", m, back);
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1000))]

        #[test]
        fn fuzz_random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..=512)) {
            decodes_soundly(&bytes)?;
        }

        #[test]
        fn fuzz_random_bodies_behind_a_good_header(
            body in prop::collection::vec(any::<u8>(), 0..=512),
        ) {
            let mut bytes = vec![b'G', b'R', b'L', VERSION as u8];
            bytes.extend_from_slice(&body);
            decodes_soundly(&bytes)?;
        }

        #[test]
        fn fuzz_mutated_messages(
            which in any::<prop::sample::Index>(),
            mutations in prop::collection::vec(mutation(), 1..=4),
        ) {
            let samples = samples();
            let good = encode(which.get(&samples)).unwrap();
            decodes_soundly(&mutate(good, &mutations))?;
        }

        #[test]
        fn fuzz_spliced_messages(
            a in any::<prop::sample::Index>(),
            b in any::<prop::sample::Index>(),
            cut_a in any::<prop::sample::Index>(),
            cut_b in any::<prop::sample::Index>(),
        ) {
            // The head of one valid message followed by the tail of another.
            let samples = samples();
            let a = encode(a.get(&samples)).unwrap();
            let b = encode(b.get(&samples)).unwrap();
            let mut bytes = a[..cut_a.index(a.len() + 1)].to_vec();
            bytes.extend_from_slice(&b[cut_b.index(b.len() + 1)..]);
            decodes_soundly(&bytes)?;
        }
    }
}
