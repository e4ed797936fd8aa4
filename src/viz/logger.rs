//! The logger: a thread that owns the Rerun recording, fed through a bounded
//! channel so that learning never waits on it.
//!
//! Arm motion is sent with `try_send` and dropped (and counted) when the
//! channel is full; trials, evaluations and notes are sent with a blocking
//! `send`, so they are never lost. The thread sets Rerun's time and logs; no
//! other thread touches the recording.

use super::blueprint;
use super::columns::FLUSH_EVERY;
use super::event::Event;
use super::scene::Scene;
use super::target::Target;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;

/// Default channel capacity, in events.
pub const DEFAULT_CAPACITY: usize = 256;

/// What the logger did, for the end-of-run line and the bench.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LoggerStats {
    /// Events logged.
    pub logged: u64,
    /// Arm-motion events dropped because the logger was behind.
    pub dropped: u64,
    /// Events Rerun refused (logged as warnings).
    pub failed: u64,
}

/// The sending side, held by the learning thread.
pub struct Logger {
    tx: Option<SyncSender<Event>>,
    thread: Option<JoinHandle<LoggerStats>>,
    dropped: Arc<AtomicU64>,
}

#[derive(Debug, thiserror::Error)]
pub enum LoggerError {
    #[error("cannot open the Rerun recording ({target}): {source}")]
    Open {
        target: String,
        source: rerun::RecordingStreamError,
    },
    #[error("cannot start the logger thread: {0}")]
    Thread(std::io::Error),
}

impl Logger {
    /// Open `target` and start the logger thread. `name` names the recording.
    pub fn start(target: &Target, name: &str, capacity: usize) -> Result<Logger, LoggerError> {
        let rec = target
            .open(name, blueprint::layout())
            .map_err(|source| LoggerError::Open {
                target: target.to_string(),
                source,
            })?;
        Self::with_recording(rec, capacity)
    }

    /// Start the logger thread on an already opened recording.
    pub fn with_recording(
        rec: rerun::RecordingStream,
        capacity: usize,
    ) -> Result<Logger, LoggerError> {
        let (tx, rx) = sync_channel(capacity.max(1));
        let thread = std::thread::Builder::new()
            .name("grail-rerun".into())
            .spawn(move || serve(Scene::new(rec), rx))
            .map_err(LoggerError::Thread)?;
        Ok(Logger {
            tx: Some(tx),
            thread: Some(thread),
            dropped: Arc::new(AtomicU64::new(0)),
        })
    }

    /// Send an event: arm motion is dropped if the logger is behind, the rest waits.
    pub fn send(&self, event: Event) {
        let Some(tx) = &self.tx else { return };
        if event.droppable() {
            if let Err(TrySendError::Full(_)) = tx.try_send(event) {
                self.dropped.fetch_add(1, Ordering::Relaxed);
            }
        } else {
            // The thread only goes away with the recording; nothing to do then.
            let _ = tx.send(event);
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
        let mut stats = self
            .thread
            .take()
            .and_then(|t| t.join().ok())
            .unwrap_or_default();
        stats.dropped = self.dropped();
        stats
    }
}

impl Drop for Logger {
    fn drop(&mut self) {
        if self.thread.is_some() {
            self.stop();
        }
    }
}

fn serve(mut scene: Scene, rx: Receiver<Event>) -> LoggerStats {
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
    if let Err(e) = scene.recording().flush_blocking() {
        tracing::warn!("rerun: flushing the recording failed: {e}");
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::viz::event::{Clock, Frame};

    #[test]
    fn motion_is_dropped_when_behind_but_notes_never_are() {
        let (rec, _storage) = rerun::RecordingStreamBuilder::new("grail-test")
            .memory()
            .expect("memory recording");
        let logger = Logger::with_recording(rec, 1).expect("logger");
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
        // Every event was either logged or (arm motion only) dropped.
        assert_eq!(stats.logged + stats.dropped, motions + notes);
        assert!(stats.logged >= notes);
    }
}
