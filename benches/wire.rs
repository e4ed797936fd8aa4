//! Hostile input to the wire decoder: `cargo bench --bench wire`.
//!
//! Decodes `GRAIL_FUZZ_INPUTS` inputs (default 1e6; `1e5` and `100000` both
//! parse) generated from a ChaCha8 stream seeded by `GRAIL_FUZZ_SEED`
//! (default 1), so a run is reproducible. The inputs fall into categories:
//! pure random bytes; a correct `GRL` header before a random body; valid
//! messages of every kind (each variant of [`Message`] and of its nested
//! enums), unmodified as a control, with byte flips, truncated, with
//! inserted bytes, and the head of one spliced onto the tail of another.
//!
//! Every decode runs under `catch_unwind`. The table gives, per category,
//! the inputs, how many decoded, how many were refused for each
//! [`WireError`] variant, the panics, the accepted messages that failed to
//! round-trip (re-encode, decode, and re-encode to the same bytes), and the
//! time per decode. The process exits non-zero if any input panicked or
//! failed to round-trip, and prints the first few such inputs in hex.

use grail::agent::competence::Progress;
use grail::experiment::lockstep::Outcome;
use grail::experiment::records::{EvalRecord, TrialRecord};
use grail::rng::{Rng, stream};
use grail::wire::codec::{MAGIC, VERSION, WireError, decode, encode};
use grail::wire::messages::{
    Act, Answer, Call, Command, Control, Learn, Message, Motion, Pose, SelectorCall, SelectorReply,
    StateCall, StateOp, StateReply, StepRequest,
};
use grail::world::WorldState;
use rand::Rng as _;
use std::panic::{self, AssertUnwindSafe};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Inputs generated, then decoded back to back, per timed batch.
const BATCH: usize = 4096;
/// Failing inputs printed in full.
const SHOWN: usize = 5;

/// The message kinds: one per variant of `Message` and of its nested enums.
const KINDS: usize = 18;

#[derive(Clone, Copy, PartialEq)]
enum Category {
    Random,
    Header,
    Valid,
    Flip,
    Truncate,
    Insert,
    Splice,
}

const CATEGORIES: [Category; 7] = [
    Category::Random,
    Category::Header,
    Category::Valid,
    Category::Flip,
    Category::Truncate,
    Category::Insert,
    Category::Splice,
];

impl Category {
    fn name(self) -> &'static str {
        match self {
            Category::Random => "random bytes",
            Category::Header => "header + random body",
            Category::Valid => "valid (control)",
            Category::Flip => "valid, bytes flipped",
            Category::Truncate => "valid, truncated",
            Category::Insert => "valid, bytes inserted",
            Category::Splice => "two valid, spliced",
        }
    }
}

/// The refusal reasons, in table order; the match is exhaustive so a new
/// variant cannot go uncounted.
const REASONS: [&str; 6] = [
    "TooLarge",
    "NotGrail",
    "Version",
    "Malformed",
    "Trailing",
    "Encode",
];

fn reason(e: &WireError) -> usize {
    match e {
        WireError::TooLarge(_) => 0,
        WireError::NotGrail => 1,
        WireError::Version { .. } => 2,
        WireError::Malformed(_) => 3,
        WireError::Trailing(_) => 4,
        WireError::Encode(_) => 5,
    }
}

#[derive(Default)]
struct Tally {
    inputs: usize,
    ok: usize,
    refused: [usize; REASONS.len()],
    panics: usize,
    unsound: usize,
    time: Duration,
}

impl Tally {
    fn add(&mut self, other: &Tally) {
        self.inputs += other.inputs;
        self.ok += other.ok;
        for (a, b) in self.refused.iter_mut().zip(other.refused) {
            *a += b;
        }
        self.panics += other.panics;
        self.unsound += other.unsound;
        self.time += other.time;
    }
}

/// An integer of a random varint width (1, 3, 5 or 9 bytes on the wire).
fn int(rng: &mut Rng) -> u64 {
    match rng.random_range(0..8) {
        0..=4 => rng.random_range(0..251),
        5 => rng.random_range(251..=u64::from(u16::MAX)),
        6 => rng.random_range(0..=u64::from(u32::MAX)),
        _ => rng.random(),
    }
}

fn small(rng: &mut Rng) -> usize {
    // Lengths and other `usize` fields; the platform is 64-bit.
    rng.random_range(0..600)
}

fn goal(rng: &mut Rng) -> u16 {
    if rng.random_bool(0.8) {
        rng.random_range(0..16)
    } else {
        rng.random()
    }
}

fn float(rng: &mut Rng) -> f64 {
    match rng.random_range(0..10) {
        0 => 0.0,
        1 => f64::from_bits(rng.random()),
        _ => rng.random_range(-10.0..10.0),
    }
}

fn joints(rng: &mut Rng) -> [f64; 4] {
    [float(rng), float(rng), float(rng), float(rng)]
}

fn bits(rng: &mut Rng, max: usize) -> Vec<bool> {
    let n = rng.random_range(0..=max);
    (0..n).map(|_| rng.random()).collect()
}

fn world_state(rng: &mut Rng) -> WorldState {
    WorldState {
        context: bits(rng, 3),
        on: bits(rng, 8),
    }
}

/// Mostly ASCII, with some multi-byte characters for a flip to break.
fn text(rng: &mut Rng) -> String {
    let n = rng.random_range(0..12);
    (0..n)
        .map(|_| match rng.random_range(0..10) {
            0 => 'é',
            1 => '→',
            2 => '|',
            3 => '=',
            _ => rng.random_range('a'..='z'),
        })
        .collect()
}

fn eval_records(rng: &mut Rng) -> Vec<EvalRecord> {
    let n = rng.random_range(0..6);
    (0..n)
        .map(|_| EvalRecord {
            trial: small(rng),
            goal: text(rng),
            performance: float(rng),
        })
        .collect()
}

/// A random valid message of kind `kind` (`0..KINDS`).
fn message(rng: &mut Rng, kind: usize) -> Message {
    let seq = int(rng);
    match kind {
        0 => Message::Step(StepRequest {
            seq,
            goal: goal(rng),
            begin: rng.random(),
            learn: rng.random_bool(0.7).then(|| Learn {
                reward: float(rng),
                next: joints(rng),
                success: rng.random(),
            }),
            act: rng.random_bool(0.7).then(|| Act {
                obs: joints(rng),
                explore: rng.random(),
            }),
        }),
        1 => Message::Command(Command {
            seq,
            goal: goal(rng),
            action: rng.random_bool(0.8).then(|| joints(rng)),
        }),
        2 => Message::Call(SelectorCall {
            seq,
            call: Call::Choose {
                trial: int(rng),
                state: world_state(rng),
            },
        }),
        3 => Message::Call(SelectorCall {
            seq,
            call: Call::Feedback(Outcome {
                trial: small(rng),
                state: world_state(rng),
                goal: small(rng),
                success: rng.random(),
                steps: small(rng),
                wasted: rng.random(),
                shortcut: rng.random(),
                next: rng.random_bool(0.5).then(|| world_state(rng)),
            }),
        }),
        4 => Message::Call(SelectorCall {
            seq,
            call: Call::Evaluated(eval_records(rng)),
        }),
        5 => Message::Call(SelectorCall {
            seq,
            call: Call::Finish {
                train_steps: int(rng),
                eval_steps: int(rng),
            },
        }),
        6 => Message::Reply(SelectorReply {
            seq,
            reply: Answer::Goal(goal(rng)),
        }),
        7 => Message::Reply(SelectorReply {
            seq,
            reply: Answer::Progress(Progress {
                before: float(rng),
                after: float(rng),
                im: float(rng),
            }),
        }),
        8 => Message::Reply(SelectorReply {
            seq,
            reply: Answer::Done,
        }),
        9 => Message::WorldState {
            trial: seq,
            state: world_state(rng),
        },
        10 => Message::Trial(TrialRecord {
            trial: small(rng),
            epoch: small(rng),
            goal: text(rng),
            state: text(rng),
            success: rng.random(),
            steps: small(rng),
            competence: float(rng),
            intrinsic_reward: float(rng),
            wasted: rng.random(),
            shortcut: rng.random(),
        }),
        11 => Message::Evaluation(eval_records(rng)),
        12 => Message::Values {
            trial: seq,
            goal: goal(rng),
            values: (0..rng.random_range(0..10)).map(|_| float(rng)).collect(),
        },
        13 => Message::Control(Control::End { trials: seq }),
        14 => Message::State(StateCall {
            seq,
            goal: rng.random_bool(0.5).then(|| goal(rng)),
            op: if rng.random() {
                StateOp::Save {
                    done: int(rng),
                    keep: int(rng),
                }
            } else {
                StateOp::Restore { done: int(rng) }
            },
        }),
        15 => Message::StateDone(StateReply {
            seq,
            goal: rng.random_bool(0.5).then(|| goal(rng)),
            outcome: if rng.random() {
                Ok(int(rng))
            } else {
                Err(text(rng))
            },
        }),
        16 => Message::Unsynced { seq },
        _ => Message::Motion(Motion {
            trial: seq,
            goal: goal(rng),
            step: int(rng),
            poses: (0..rng.random_range(0..40))
                .map(|_| Pose {
                    joints: joints(rng),
                    on: int(rng),
                })
                .collect(),
        }),
    }
}

/// The bytes of a random valid message; kinds take turns so every kind is
/// equally represented.
fn valid(rng: &mut Rng, i: usize) -> Vec<u8> {
    encode(&message(rng, i % KINDS)).expect("a generated message encodes")
}

fn random_bytes(rng: &mut Rng, max: usize) -> Vec<u8> {
    let n = rng.random_range(0..=max);
    let mut bytes = vec![0; n];
    rng.fill(&mut bytes[..]);
    bytes
}

fn input(rng: &mut Rng, category: Category, i: usize) -> Vec<u8> {
    match category {
        Category::Random => random_bytes(rng, 512),
        Category::Header => {
            let mut bytes = MAGIC.to_vec();
            bytes.push(VERSION as u8);
            // Half the bodies start with a real variant tag, to get past it.
            if rng.random_bool(0.5) {
                bytes.push(rng.random_range(0..10));
            }
            bytes.extend(random_bytes(rng, 512));
            bytes
        }
        Category::Valid => valid(rng, i),
        Category::Flip => {
            let mut bytes = valid(rng, i);
            for _ in 0..rng.random_range(1..=4) {
                let at = rng.random_range(0..bytes.len());
                bytes[at] ^= rng.random_range(1..=u8::MAX);
            }
            bytes
        }
        Category::Truncate => {
            let mut bytes = valid(rng, i);
            bytes.truncate(rng.random_range(0..bytes.len()));
            bytes
        }
        Category::Insert => {
            let mut bytes = valid(rng, i);
            for _ in 0..rng.random_range(1..=4) {
                let at = rng.random_range(0..=bytes.len());
                bytes.insert(at, rng.random());
            }
            bytes
        }
        Category::Splice => {
            let a = valid(rng, i);
            let other = rng.random_range(0..KINDS);
            let b = valid(rng, other);
            let mut bytes = a[..rng.random_range(0..=a.len())].to_vec();
            bytes.extend_from_slice(&b[rng.random_range(0..=b.len())..]);
            bytes
        }
    }
}

/// Accepted bytes re-encode, and those bytes decode to a message that
/// re-encodes to the same bytes (bit-exact, so NaN floats compare).
fn round_trips(message: &Message) -> bool {
    let Ok(again) = encode(message) else {
        return false;
    };
    match decode(&again) {
        Ok(back) => encode(&back).is_ok_and(|b| b == again),
        Err(_) => false,
    }
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Where the last panic happened, as the panic hook saw it.
static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

fn env_count(name: &str, default: usize) -> usize {
    match std::env::var(name) {
        Ok(v) => v
            .parse::<usize>()
            .ok()
            .or_else(|| v.parse::<f64>().ok().map(|f| f as usize))
            .unwrap_or_else(|| panic!("{name}={v:?} is not a count")),
        Err(_) => default,
    }
}

fn main() {
    let total = env_count("GRAIL_FUZZ_INPUTS", 1_000_000);
    let seed = env_count("GRAIL_FUZZ_SEED", 1) as u64;
    // Panics are expected to be caught and counted, not printed one by one.
    panic::set_hook(Box::new(|info| {
        *LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()) = info.to_string();
    }));

    println!(
        "wire decoder under hostile input: {total} inputs, seed {seed}, \
         {KINDS} message kinds"
    );
    let started = Instant::now();
    let mut failures: Vec<String> = Vec::new();
    let mut rows: Vec<(Category, Tally)> = Vec::new();
    for (c, &category) in CATEGORIES.iter().enumerate() {
        let quota = total / CATEGORIES.len() + usize::from(c < total % CATEGORIES.len());
        let mut rng = stream(seed, category.name());
        let mut tally = Tally::default();
        let mut batch: Vec<Vec<u8>> = Vec::with_capacity(BATCH);
        let mut results = Vec::with_capacity(BATCH);
        while tally.inputs < quota {
            let n = BATCH.min(quota - tally.inputs);
            batch.clear();
            batch.extend((0..n).map(|i| input(&mut rng, category, tally.inputs + i)));
            results.clear();
            let t = Instant::now();
            for bytes in &batch {
                results.push(panic::catch_unwind(AssertUnwindSafe(|| decode(bytes))));
            }
            tally.time += t.elapsed();
            for (bytes, result) in batch.iter().zip(results.drain(..)) {
                match result {
                    Ok(Ok(message)) => {
                        tally.ok += 1;
                        if !round_trips(&message) {
                            tally.unsound += 1;
                            if failures.len() < SHOWN {
                                failures.push(format!(
                                    "{}: accepted but does not round-trip: {message:?}\n    {}",
                                    category.name(),
                                    hex(bytes)
                                ));
                            }
                        }
                    }
                    Ok(Err(e)) => tally.refused[reason(&e)] += 1,
                    Err(_) => {
                        tally.panics += 1;
                        if failures.len() < SHOWN {
                            let at = LAST_PANIC.lock().unwrap_or_else(|e| e.into_inner()).clone();
                            failures.push(format!(
                                "{}: {at}\n    {} bytes: {}",
                                category.name(),
                                bytes.len(),
                                hex(bytes)
                            ));
                        }
                    }
                }
            }
            tally.inputs += n;
        }
        if category == Category::Valid && tally.ok != tally.inputs {
            failures.push(format!(
                "{}: {} of {} valid messages refused",
                category.name(),
                tally.inputs - tally.ok,
                tally.inputs
            ));
        }
        rows.push((category, tally));
    }

    let mut all = Tally::default();
    for (_, t) in &rows {
        all.add(t);
    }
    let header = format!(
        "{:<22} {:>9} {:>9} {} {:>7} {:>9} {:>9}",
        "category",
        "inputs",
        "ok",
        REASONS.map(|r| format!("{r:>9}")).join(" "),
        "panics",
        "unsound",
        "ns/decode",
    );
    println!("{header}");
    println!("{}", "-".repeat(header.len()));
    let line = |name: &str, t: &Tally| {
        println!(
            "{:<22} {:>9} {:>9} {} {:>7} {:>9} {:>9.0}",
            name,
            t.inputs,
            t.ok,
            t.refused.map(|r| format!("{r:>9}")).join(" "),
            t.panics,
            t.unsound,
            t.time.as_nanos() as f64 / t.inputs.max(1) as f64,
        );
    };
    for (category, t) in &rows {
        line(category.name(), t);
    }
    println!("{}", "-".repeat(header.len()));
    line("all", &all);
    println!(
        "decoding took {:.2} s of {:.2} s wall time (the rest is generating inputs)",
        all.time.as_secs_f64(),
        started.elapsed().as_secs_f64()
    );

    if !failures.is_empty() {
        println!("\nfailures (first {SHOWN}):");
        for f in &failures {
            println!("  {f}");
        }
    }
    if all.panics > 0 || all.unsound > 0 || !failures.is_empty() {
        std::process::exit(1);
    }
}
