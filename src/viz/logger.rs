//! The logger: a thread that owns the Rerun recording, fed through a bounded
//! channel so that learning never waits on it.
//!
//! Arm motion is sent with `try_send` and dropped (and counted) when the
//! channel is full; trials, evaluations and notes wait for room, so they
//! are never lost while the recording is being taken. The thread sets
//! Rerun's time and logs; no other thread touches the recording.
//!
//! A viewer that never takes the stream (`connect` to an address where
//! nothing listens) blocks Rerun's gRPC sink, and with it the thread. The
//! learning thread then waits at most [`STALL`] for room: after that the
//! logger counts as stalled, warns once, and every later event is counted
//! in [`LoggerStats::abandoned`] instead of sent, so the run, its records
//! and its signal handling go on. Stopping waits at most twice [`STALL`]
//! for the thread's stats (its last flush is bounded by [`STALL`], and a
//! flush that does not end in time counts as a stall), then leaves the
//! thread behind, still dropping the recording.

use super::blueprint;
use super::columns::FLUSH_EVERY;
use super::event::Event;
use super::scene::Scene;
use super::target::Target;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::time::{Duration, Instant};

/// Default channel capacity, in events.
pub const DEFAULT_CAPACITY: usize = 256;

/// How long the learning thread waits for room in the channel, and
/// stopping for the thread to end, before the logger counts as stalled.
pub const STALL: Duration = Duration::from_secs(10);

/// What the logger did, for the end-of-run line and the bench.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LoggerStats {
    /// Events logged.
    pub logged: u64,
    /// Arm-motion events dropped because the logger was behind.
    pub dropped: u64,
    /// Events Rerun refused (logged as warnings).
    pub failed: u64,
    /// Events not sent because the logger had stalled (a viewer that does
    /// not take the stream).
    pub abandoned: u64,
    /// Whether it stalled: it took nothing for the stall time, or its last
    /// flush did not end within it. The recording is then incomplete.
    pub stalled: bool,
}

/// The sending side, held by the learning thread.
pub struct Logger {
    tx: Option<SyncSender<Event>>,
    /// The thread's stats, sent once it has flushed and is about to end.
    done: Option<Receiver<LoggerStats>>,
    dropped: Arc<AtomicU64>,
    abandoned: AtomicU64,
    stalled: AtomicBool,
    /// Where the recording goes, for the warnings.
    target: String,
    /// [`STALL`], shorter in tests; it bounds the thread's last flush too.
    stall: Duration,
}

#[derive(Debug, thiserror::Error)]
pub enum LoggerError {
    #[error("cannot open the Rerun recording ({target}): {cause}")]
    Open {
        target: String,
        cause: rerun::RecordingStreamError,
    },
    #[error("cannot start the logger thread: {0}")]
    Thread(std::io::Error),
}

impl Logger {
    /// Open `target` and start the logger thread. `name` names the recording.
    pub fn start(target: &Target, name: &str, capacity: usize) -> Result<Logger, LoggerError> {
        let rec = target
            .open(name, blueprint::layout())
            .map_err(|cause| LoggerError::Open {
                target: target.to_string(),
                cause,
            })?;
        let mut logger = Self::with_recording(rec, capacity, STALL)?;
        logger.target = target.to_string();
        Ok(logger)
    }

    /// Start the logger thread on an already opened recording, counting as
    /// stalled after `stall` ([`STALL`] but in tests).
    pub fn with_recording(
        rec: rerun::RecordingStream,
        capacity: usize,
        stall: Duration,
    ) -> Result<Logger, LoggerError> {
        let (tx, rx) = sync_channel(capacity.max(1));
        let (done_tx, done) = sync_channel(1);
        // The handle is not kept: a thread stuck in Rerun's sink is left
        // behind rather than joined (see `stop`).
        std::thread::Builder::new()
            .name("grail-rerun".into())
            .spawn(move || {
                let mut scene = Scene::new(rec);
                let _ = done_tx.send(serve(&mut scene, rx, stall));
                // Dropping the recording flushes it again, and waits on
                // the viewer as long as Rerun likes: the stats go first.
                drop(scene);
            })
            .map_err(LoggerError::Thread)?;
        Ok(Logger {
            tx: Some(tx),
            done: Some(done),
            dropped: Arc::new(AtomicU64::new(0)),
            abandoned: AtomicU64::new(0),
            stalled: AtomicBool::new(false),
            target: "the recording".into(),
            stall,
        })
    }

    /// Send an event: arm motion is dropped if the logger is behind, the
    /// rest waits for room, up to the stall time.
    pub fn send(&self, event: Event) {
        let Some(tx) = &self.tx else { return };
        if self.stalled.load(Ordering::Relaxed) {
            self.abandoned.fetch_add(1, Ordering::Relaxed);
            return;
        }
        if event.droppable() {
            if let Err(TrySendError::Full(_)) = tx.try_send(event) {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
            return;
        }
        let deadline = Instant::now() + self.stall;
        let mut event = event;
        loop {
            match tx.try_send(event) {
                // Disconnected: the thread only goes away with the
                // recording; nothing to do then.
                Ok(()) | Err(TrySendError::Disconnected(_)) => return,
                Err(TrySendError::Full(back)) if Instant::now() < deadline => {
                    event = back;
                    std::thread::sleep(Duration::from_millis(1));
                }
                Err(TrySendError::Full(_)) => {
                    self.stall();
                    self.abandoned.fetch_add(1, Ordering::Relaxed);
                    return;
                }
            }
        }
    }

    fn stall(&self) {
        if !self.stalled.swap(true, Ordering::Relaxed) {
            tracing::warn!(
                "rerun: {} has taken nothing for {:?}; the recording stops here, the run goes on",
                self.target,
                self.stall
            );
        }
    }

    /// Arm-motion events dropped so far.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }

    /// Drain the channel, flush the recording and stop the thread.
    pub fn finish(mut self) -> LoggerStats {
        self.stop()
    }

    fn stop(&mut self) -> LoggerStats {
        drop(self.tx.take());
        let Some(done) = self.done.take() else {
            return LoggerStats::default();
        };
        // A stalled thread is not waited for again; a live one gets time
        // for its last flush (itself bounded by the stall time) and more.
        let wait = if self.stalled.load(Ordering::Relaxed) {
            Duration::ZERO
        } else {
            2 * self.stall
        };
        let mut stats = match done.recv_timeout(wait) {
            Ok(stats) => stats,
            Err(_) => {
                self.stall();
                LoggerStats::default()
            }
        };
        stats.dropped = self.dropped();
        stats.abandoned = self.abandoned.load(Ordering::Relaxed);
        stats.stalled |= self.stalled.load(Ordering::Relaxed);
        stats
    }
}

impl Drop for Logger {
    fn drop(&mut self) {
        if self.done.is_some() {
            self.stop();
        }
    }
}

fn serve(scene: &mut Scene, rx: Receiver<Event>, stall: Duration) -> LoggerStats {
    let mut stats = LoggerStats::default();
    let mut count = |r: rerun::RecordingStreamResult<()>, logged: u64| match r {
        Ok(()) => stats.logged += logged,
        Err(e) => {
            if stats.failed == 0 {
                tracing::warn!("rerun: {e}");
            }
            stats.failed += 1;
        }
    };
    loop {
        match rx.recv_timeout(FLUSH_EVERY) {
            Ok(event) => {
                count(scene.handle(event), 1);
                count(scene.tick(), 0);
            }
            Err(RecvTimeoutError::Timeout) => count(scene.flush(), 0),
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    count(scene.flush(), 0);
    // A last flush that does not end in time leaves the recording incomplete.
    if let Err(e) = scene.recording().flush_with_timeout(stall) {
        tracing::warn!("rerun: flushing the recording failed: {e}");
        stats.stalled = true;
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::viz::event::{Clock, Frame};

    /// A sink that takes nothing once armed: every send then blocks for
    /// good, as Rerun's gRPC sink does when no viewer listens. (Unarmed
    /// while `set_sink` hands it the recording's first messages.)
    struct Deaf {
        armed: Arc<AtomicBool>,
        gate: std::sync::Mutex<(SyncSender<()>, Receiver<()>)>,
    }

    impl rerun::sink::LogSink for Deaf {
        fn send(&self, _msg: rerun::log::LogMsg) {
            if self.armed.load(Ordering::SeqCst) {
                let _ = self.gate.lock().map(|g| g.1.recv());
            }
        }
        fn flush_blocking(&self, timeout: Duration) -> Result<(), rerun::sink::SinkFlushError> {
            std::thread::sleep(timeout.min(Duration::from_millis(10)));
            Err(rerun::sink::SinkFlushError::Timeout)
        }
    }

    #[test]
    fn a_viewer_that_takes_nothing_stalls_the_logger_not_the_run() {
        let rec = rerun::RecordingStreamBuilder::new("grail-test")
            .buffered()
            .expect("buffered recording");
        let armed = Arc::new(AtomicBool::new(false));
        rec.set_sink(Box::new(Deaf {
            armed: armed.clone(),
            gate: sync_channel(0).into(),
        }));
        armed.store(true, Ordering::SeqCst);
        let logger = Logger::with_recording(rec, 4, Duration::from_millis(50)).expect("logger");
        for i in 0..200 {
            logger.send(Event::Note {
                clock: Clock {
                    step: i,
                    trial: i + 1,
                    epoch: 1,
                },
                text: "x".repeat(64),
            });
        }
        // Rerun's channels are unbounded, so the sends went through; it
        // is the last flush that never ends. Reaching here at all is the
        // point: finishing gave up on the thread instead of joining it.
        let stats = logger.finish();
        assert!(stats.stalled, "{stats:?}");
        assert_eq!(stats.abandoned, 0, "{stats:?}");
    }

    #[test]
    fn a_logger_that_takes_nothing_abandons_later_events_and_counts_them() {
        // A logger whose thread never reads: the first note fills the
        // channel, the second waits the stall time and gives up, and every
        // later event (arm motion too) is counted and not sent.
        let (tx, _unread) = sync_channel(1);
        let (_never, done) = sync_channel(1);
        let logger = Logger {
            tx: Some(tx),
            done: Some(done),
            dropped: Arc::new(AtomicU64::new(0)),
            abandoned: AtomicU64::new(0),
            stalled: AtomicBool::new(false),
            target: "a test".into(),
            stall: Duration::from_millis(20),
        };
        let clock = Clock {
            step: 0,
            trial: 1,
            epoch: 1,
        };
        let note = || Event::Note {
            clock,
            text: "x".into(),
        };
        logger.send(note());
        assert!(!logger.stalled.load(Ordering::Relaxed));
        logger.send(note());
        assert!(logger.stalled.load(Ordering::Relaxed));
        logger.send(note());
        logger.send(Event::Motion {
            clock,
            goal: 0,
            frames: Vec::new(),
        });
        let stats = logger.finish();
        assert_eq!(
            (stats.stalled, stats.abandoned, stats.dropped, stats.logged),
            (true, 3, 0, 0),
            "{stats:?}"
        );
    }

    #[test]
    fn motion_is_dropped_when_behind_but_notes_never_are() {
        let (rec, _storage) = rerun::RecordingStreamBuilder::new("grail-test")
            .memory()
            .expect("memory recording");
        let logger = Logger::with_recording(rec, 1, STALL).expect("logger");
        let (mut motions, mut notes) = (0u64, 0u64);
        for i in 0..3000u64 {
            let clock = Clock {
                step: i,
                trial: i + 1,
                epoch: 1,
            };
            if i % 100 == 0 {
                logger.send(Event::Note {
                    clock,
                    text: format!("note {i}"),
                });
                notes += 1;
            }
            logger.send(Event::Motion {
                clock,
                goal: 0,
                frames: vec![Frame {
                    step: i,
                    chain: vec![[0.0; 3]; 11],
                    on: 0,
                }],
            });
            motions += 1;
        }
        let stats = logger.finish();
        assert_eq!(stats.failed, 0);
        assert!(!stats.stalled && stats.abandoned == 0, "{stats:?}");
        // Every event was either logged or (arm motion only) dropped.
        assert_eq!(stats.logged + stats.dropped, motions + notes);
        assert!(stats.logged >= notes);
    }
}
