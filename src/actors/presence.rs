//! Which roles of a run are present, from their Zenoh liveliness tokens
//! `grail/<run-id>/alive/<role>/<id>`, and waiting until the needed ones are.
//!
//! Roles say on stderr how they meet ("waiting for the sim", "found the
//! sim, going on", "expert: hosting goals a, b"): a person starting
//! processes by hand, on one machine or several, reads there who is still
//! missing. Roles that are tasks of one process (`grail run --transport
//! zenoh`) meet at once and say nothing of it ([`tell_meetings`]).

use super::zenoh_context::ZenohContext;
use crate::wire::Keys;
use anyhow::{Result, bail};
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use tokio::sync::watch;
use zenoh::Session;
use zenoh::sample::SampleKind;

/// Whether this process's roles tell how they meet (yes unless turned off).
static MEETINGS: AtomicBool = AtomicBool::new(true);

/// Have this process's roles tell how they meet, or not. Only the lines
/// about meeting go: how the run goes on (from a checkpoint, stopping on a
/// signal) and every error are told either way.
pub fn tell_meetings(on: bool) {
    MEETINGS.store(on, Ordering::Relaxed);
}

/// Tell one line about meeting, if this process tells them. A closed
/// stderr is no reason to stop a role.
pub fn told(line: std::fmt::Arguments) {
    if MEETINGS.load(Ordering::Relaxed) {
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), "{line}");
    }
}

/// The live `role/id` set of one run, kept current by a background task.
#[derive(Clone)]
pub struct Presence {
    rx: watch::Receiver<BTreeSet<String>>,
}

impl Presence {
    pub async fn watch(session: &Session, keys: &Keys) -> Result<Presence> {
        let sub = session
            .liveliness()
            .declare_subscriber(keys.alive_all())
            .history(true)
            .await
            .zenoh("liveliness subscriber")?;
        let (tx, rx) = watch::channel(BTreeSet::new());
        let keys = keys.clone();
        tokio::spawn(async move {
            while let Ok(s) = sub.recv_async().await {
                let Some(who) = keys.alive_suffix(s.key_expr().as_str()) else {
                    continue;
                };
                let who = who.to_string();
                tx.send_modify(|set| {
                    match s.kind() {
                        SampleKind::Put => set.insert(who),
                        SampleKind::Delete => set.remove(&who),
                    };
                });
            }
        });
        Ok(Presence { rx })
    }

    /// Is some instance of `role` present?
    /// (The sim asks before every query: no allocation.)
    pub fn has_role(&self, role: &str) -> bool {
        self.rx
            .borrow()
            .iter()
            .any(|k| Self::id_of(k, role).is_some())
    }

    /// Is instance `id` of `role` present?
    pub fn has(&self, role: &str, id: &str) -> bool {
        self.rx
            .borrow()
            .iter()
            .any(|k| Self::id_of(k, role) == Some(id))
    }

    /// The instance named by a `<role>/<id>` entry, if it is of `role`.
    fn id_of<'k>(entry: &'k str, role: &str) -> Option<&'k str> {
        entry.strip_prefix(role)?.strip_prefix('/')
    }

    /// Wait, saying nothing, until `done` holds; false if it did not within
    /// `timeout`.
    pub async fn until(&mut self, done: impl Fn(&Presence) -> bool, timeout: Duration) -> bool {
        let deadline = tokio::time::Instant::now() + timeout;
        while !done(self) {
            match tokio::time::timeout_at(deadline, self.rx.changed()).await {
                Ok(Ok(())) => {}
                _ => return done(self),
            }
        }
        true
    }

    /// Wait until `missing` returns nothing, printing what is awaited (via
    /// `describe`) once; give up after `timeout`.
    pub async fn wait(
        &mut self,
        missing: impl Fn(&Presence) -> Vec<String>,
        describe: impl Fn(&[String]) -> String,
        timeout: Duration,
    ) -> Result<()> {
        let first = missing(self);
        if first.is_empty() {
            return Ok(());
        }
        let what = describe(&first);
        told(format_args!("waiting for {what}"));
        let deadline = tokio::time::Instant::now() + timeout;
        loop {
            if missing(self).is_empty() {
                told(format_args!("found {what}, going on"));
                return Ok(());
            }
            match tokio::time::timeout_at(deadline, self.rx.changed()).await {
                Ok(Ok(())) => {}
                Ok(Err(_)) => bail!("lost the liveliness subscriber"),
                Err(_) => bail!(
                    "gave up waiting for {} after {:.0} s",
                    describe(&missing(self)),
                    timeout.as_secs_f64()
                ),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Presence;

    #[test]
    fn an_entry_names_an_instance_of_exactly_its_role() {
        assert_eq!(Presence::id_of("expert/a", "expert"), Some("a"));
        assert_eq!(Presence::id_of("experts/a", "expert"), None);
        assert_eq!(Presence::id_of("sim/1", "expert"), None);
        assert_eq!(Presence::id_of("expert", "expert"), None);
    }
}
