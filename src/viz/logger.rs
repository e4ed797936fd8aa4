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
//!
//! A file is different: Rerun writes its footer (the manifest `rerun rrd
//! verify` looks for, a third of a short run's file) only when the sink is
//! dropped, on a writer thread of its own. So for a file the thread
//! finishes the recording, reads the footer back, and only then sends its
//! stats: when [`Logger::finish`] returns, the file is whole, and a process
//! may exit. The same bound holds; a file not finished within it is named
//! as incomplete ([`Saved::Incomplete`]).

use super::columns::FLUSH_EVERY;
use super::event::Event;
use super::scene::Scene;
use super::target::Target;
use std::path::{Path, PathBuf};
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
    /// What reached the file, for a file.
    pub saved: Saved,
}

/// How a recording ended up in its file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Saved {
    /// Not a file (a viewer): what it received is not known here.
    #[default]
    NotAFile,
    /// Finished, its footer read back: the file's size.
    Complete { bytes: u64 },
    /// Not finished within the stall bound, or no footer at its end.
    Incomplete,
}

impl LoggerStats {
    /// The end-of-run line about the recording sent to `target`: `Ok` when
    /// it holds every event logged (and, for a file, its footer), `Err`
    /// naming what is incomplete otherwise.
    pub fn line(&self, target: &Target) -> Result<String, String> {
        let dropped = self.dropped;
        let not_sent = Err(format!(
            "rerun: {target} did not take the recording, which is incomplete \
             ({} events not sent); the run's records are complete",
            self.abandoned
        ));
        match self.saved {
            Saved::Incomplete => Err(format!(
                "rerun: {target} is incomplete: it does not end with its footer; \
                 the run's records are complete"
            )),
            // A file whose last flush was slow is still finished whole:
            // only events never sent are missing from it.
            Saved::Complete { .. } if self.abandoned > 0 => not_sent,
            Saved::NotAFile if self.stalled || self.abandoned > 0 => not_sent,
            Saved::Complete { bytes } => Ok(format!(
                "rerun: {} events in {target} ({:.1} kB with its footer), \
                 {dropped} trials of arm motion dropped",
                self.logged,
                bytes as f64 / 1000.0
            )),
            Saved::NotAFile => Ok(format!(
                "rerun: {} events sent to {target}, {dropped} trials of arm motion dropped",
                self.logged
            )),
        }
    }
}

/// The sending side, held by the learning thread.
pub struct Logger {
    tx: Option<SyncSender<Event>>,
    /// The thread's stats, sent once it has flushed (and finished a file).
    done: Option<Receiver<LoggerStats>>,
    dropped: Arc<AtomicU64>,
    abandoned: AtomicU64,
    stalled: AtomicBool,
    /// Where the recording goes, for the warnings.
    target: String,
    /// [`STALL`], shorter in tests; it bounds the thread's last flush too.
    stall: Duration,
    /// Whether the recording goes to a file (finished before the stats).
    to_file: bool,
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
        let rec = target.open(name).map_err(|cause| LoggerError::Open {
            target: target.to_string(),
            cause,
        })?;
        let file = match target {
            Target::Save(path) => Some(path.clone()),
            _ => None,
        };
        let mut logger = Self::with_recording(rec, capacity, STALL, file)?;
        logger.target = target.to_string();
        Ok(logger)
    }

    /// Start the logger thread on an already opened recording, counting as
    /// stalled after `stall` ([`STALL`] but in tests). `file` is the `.rrd`
    /// the recording writes, if it writes one: it is then finished, and its
    /// footer checked, before the stats are reported.
    pub fn with_recording(
        rec: rerun::RecordingStream,
        capacity: usize,
        stall: Duration,
        file: Option<PathBuf>,
    ) -> Result<Logger, LoggerError> {
        let (tx, rx) = sync_channel(capacity.max(1));
        let (done_tx, done) = sync_channel(1);
        let to_file = file.is_some();
        // The handle is not kept: a thread stuck in Rerun's sink is left
        // behind rather than joined (see `stop`).
        std::thread::Builder::new()
            .name("grail-rerun".into())
            .spawn(move || {
                let mut scene = Scene::new(rec);
                let mut stats = serve(&mut scene, rx, stall);
                match file {
                    Some(path) => {
                        // The file sink writes its footer when it is
                        // dropped, on its own writer thread, which it joins:
                        // finished here, so the stats say what is on disk.
                        scene.recording().finalize_deferred_sinks();
                        drop(scene);
                        stats.saved = saved(&path);
                        let _ = done_tx.send(stats);
                    }
                    None => {
                        // Dropping the recording flushes it again, and waits
                        // on the viewer as long as Rerun likes: the stats go
                        // first.
                        let _ = done_tx.send(stats);
                        drop(scene);
                    }
                }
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
            to_file,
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
        // for its last flush (itself bounded by the stall time) and, for a
        // file, for finishing it.
        let stalled = self.stalled.load(Ordering::Relaxed);
        let wait = if stalled {
            Duration::ZERO
        } else {
            2 * self.stall
        };
        let mut stats = match done.recv_timeout(wait) {
            Ok(stats) => stats,
            Err(_) => {
                if !self.to_file {
                    self.stall();
                } else if !self.stalled.swap(true, Ordering::Relaxed) {
                    tracing::warn!(
                        "rerun: {} was not finished within {wait:?}; it is incomplete",
                        self.target
                    );
                }
                LoggerStats {
                    saved: if self.to_file {
                        Saved::Incomplete
                    } else {
                        Saved::NotAFile
                    },
                    ..LoggerStats::default()
                }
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

/// What reached `path`, read back once its sink has finished: its size if
/// it ends with a footer whose checksum holds, as Rerun's own reader checks
/// it (`re_log_encoding::footer_reader`).
fn saved(path: &Path) -> Saved {
    match footer_end(path) {
        Ok(Some(bytes)) => Saved::Complete { bytes },
        Ok(None) => Saved::Incomplete,
        Err(e) => {
            tracing::warn!("rerun: cannot read {} back: {e}", path.display());
            Saved::Incomplete
        }
    }
}

/// The size of the `.rrd` at `path` if its last bytes are a stream footer
/// pointing at an intact RRD footer; `None` if they are not.
fn footer_end(path: &Path) -> std::io::Result<Option<u64>> {
    use rerun::external::re_log_encoding::{Decodable, StreamFooter};
    use std::io::{Read, Seek, SeekFrom};
    let mut file = std::fs::File::open(path)?;
    let len = file.metadata()?.len();
    let tail = StreamFooter::ENCODED_SIZE_BYTES as u64;
    if len < tail {
        return Ok(None);
    }
    let mut buf = vec![0u8; StreamFooter::ENCODED_SIZE_BYTES];
    file.seek(SeekFrom::Start(len - tail))?;
    file.read_exact(&mut buf)?;
    let Ok(footer) = StreamFooter::from_rrd_bytes(&buf) else {
        return Ok(None);
    };
    let Some(entry) = footer.entries.first() else {
        return Ok(None);
    };
    let span = entry.rrd_footer_byte_span_from_start_excluding_header;
    if span.start.saturating_add(span.len) > len - tail {
        return Ok(None);
    }
    let mut payload = vec![0u8; span.len as usize];
    file.seek(SeekFrom::Start(span.start))?;
    file.read_exact(&mut payload)?;
    Ok((StreamFooter::compute_crc(&payload) == entry.crc_excluding_header).then_some(len))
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

    /// Rerun's file sink, slow to finish: its footer is written only after
    /// a pause, as on a machine whose cores are busy elsewhere.
    struct SlowFile(Option<rerun::sink::FileSink>, Duration);

    impl Drop for SlowFile {
        fn drop(&mut self) {
            std::thread::sleep(self.1);
            drop(self.0.take());
        }
    }

    /// A recording to `path` whose file sink finishes `delay` late.
    fn slow_file(path: &Path, delay: Duration) -> rerun::RecordingStream {
        let rec = rerun::RecordingStreamBuilder::new("grail-test")
            .buffered()
            .expect("buffered recording");
        let file = rerun::sink::FileSink::new(path).expect("file sink");
        rec.set_sink(Box::new(SlowFile(Some(file), delay)));
        rec
    }

    impl rerun::sink::LogSink for SlowFile {
        fn send(&self, msg: rerun::log::LogMsg) {
            if let Some(f) = &self.0 {
                f.send(msg);
            }
        }
        fn flush_blocking(&self, timeout: Duration) -> Result<(), rerun::sink::SinkFlushError> {
            if let Some(f) = &self.0 {
                f.flush_blocking(timeout)
                    .map_err(|e| rerun::sink::SinkFlushError::failed(e.to_string()))?;
            }
            Ok(())
        }
        fn defers_finalization_to_shutdown(&self) -> bool {
            true
        }
    }

    fn note(i: u64) -> Event {
        Event::Note {
            clock: Clock {
                step: i,
                trial: i + 1,
                epoch: 1,
            },
            text: format!("note {i}"),
        }
    }

    #[test]
    fn a_file_is_finished_with_its_footer_before_the_stats_come_back() {
        let dir = std::env::temp_dir().join(format!("grail-logger-slow-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("slow.rrd");
        let rec = slow_file(&path, Duration::from_millis(300));
        let logger = Logger::with_recording(rec, 8, STALL, Some(path.clone())).expect("logger");
        for i in 0..50 {
            logger.send(note(i));
        }
        let stats = logger.finish();
        let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        let footer = footer_end(&path).ok().flatten();
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(footer, Some(len), "no footer at the end of {len} bytes");
        assert_eq!(stats.saved, Saved::Complete { bytes: len }, "{stats:?}");
        assert_eq!(stats.logged, 50, "{stats:?}");
        assert!(stats.line(&Target::Save(path)).is_ok(), "{stats:?}");
    }

    #[test]
    fn a_file_not_finished_within_the_bound_is_named_incomplete() {
        let dir = std::env::temp_dir().join(format!("grail-logger-late-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("late.rrd");
        let stall = Duration::from_millis(50);
        let rec = slow_file(&path, Duration::from_millis(1000));
        let mut logger = Logger::with_recording(rec, 8, stall, Some(path.clone())).expect("logger");
        logger.target = path.display().to_string();
        logger.send(note(0));
        let stats = logger.finish();
        assert_eq!(stats.saved, Saved::Incomplete, "{stats:?}");
        let e = stats.line(&Target::Save(path.clone())).unwrap_err();
        assert!(
            e.contains(&format!("{} is incomplete", path.display())),
            "{e}"
        );
        // The thread left behind still finishes the file (a generous deadline).
        let deadline = Instant::now() + Duration::from_secs(20);
        while footer_end(&path).ok().flatten().is_none() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(saved(&path) != Saved::Incomplete, "never finished");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_file_without_its_footer_is_not_complete() {
        let dir = std::env::temp_dir().join(format!("grail-logger-cut-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("cut.rrd");
        let logger = Logger::start(&Target::Save(path.clone()), "test", 8).expect("logger");
        logger.send(note(0));
        assert!(matches!(logger.finish().saved, Saved::Complete { .. }));
        let whole = std::fs::read(&path).unwrap();
        assert_eq!(
            saved(&path),
            Saved::Complete {
                bytes: whole.len() as u64
            }
        );
        // Cut anywhere in the footer (the last third of a short file).
        for cut in [1, 12, 40, whole.len() / 3] {
            std::fs::write(&path, &whole[..whole.len() - cut]).unwrap();
            assert_eq!(saved(&path), Saved::Incomplete, "cut {cut}");
        }
        let _ = std::fs::remove_dir_all(&dir);
        let stats = LoggerStats {
            saved: Saved::Incomplete,
            ..LoggerStats::default()
        };
        let e = stats.line(&Target::Save("runs/q1.rrd".into())).unwrap_err();
        assert!(e.contains("runs/q1.rrd is incomplete"), "{e}");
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
        let logger =
            Logger::with_recording(rec, 4, Duration::from_millis(50), None).expect("logger");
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
            to_file: false,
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
        let logger = Logger::with_recording(rec, 1, STALL, None).expect("logger");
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
