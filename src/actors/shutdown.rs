//! Every grace period and timeout of stopping, in one place, because they
//! only work in the right order: a role that stops too early loses the
//! sim's last save, one that stops too late is killed by `grail launch`.
//!
//! Two paths end a run's processes.
//!
//! **A signal** (SIGINT, SIGTERM; `grail launch` and a shell's Ctrl-C send
//! it to every process at once). The sim has [`STOP_GRACE`] to have every
//! role save at the next trial boundary and return; the expert and
//! selector roles go on answering for [`SERVE_GRACE`], longer, so that last
//! save finds them; a logger, which saves nothing, stops at once
//! ([`LOGGER_GRACE`]). Then each role is dropped (its liveliness tokens
//! withdrawn) and its session closed, all by [`ROLE_STOP`] after the signal
//! (docs/design.md promises 2 s). `grail launch` waits [`LAUNCH_GRACE`]
//! after its SIGTERM before it kills what is left.
//!
//! **The end of the run.** The sim gets the selector's answer to `Finish`,
//! publishes `End` and waits up to [`EXPERTS_LEAVE`] for the experts to
//! leave (their acknowledgement); the selector, once `Finish` is served
//! (up to [`FINISH_SERVED`] for the news of it), writes the run folder and
//! waits up to [`SIM_LEAVES`] for the sim to leave (the acknowledgement of
//! its answer); a logger reads what is still on its way for
//! [`LOGGER_DRAIN`]. Every role then closes its session within
//! [`SESSION_CLOSE`].
//!
//! The `order` test below holds the relations these reasons require.

use std::time::Duration;

/// How long the sim has, after SIGINT or SIGTERM, to have every role save
/// at the next trial boundary and return before it is dropped. Shorter than
/// [`SERVE_GRACE`]: the roles must still answer when the sim's last save
/// reaches them.
pub const STOP_GRACE: Duration = Duration::from_millis(1000);

/// How long a role that answers the sim (experts, selector) goes on serving
/// after SIGINT or SIGTERM: longer than the sim's own grace
/// ([`STOP_GRACE`]), so that when every process gets the signal at once
/// (`grail launch`, a shell's Ctrl-C) the sim's last save at the next trial
/// boundary still finds every role. Shorter than [`ROLE_STOP`], which leaves
/// the rest for closing the session.
pub const SERVE_GRACE: Duration = Duration::from_millis(1500);

/// How long a logger goes on after SIGINT or SIGTERM: not at all. It only
/// listens and saves nothing, so nothing waits for it.
pub const LOGGER_GRACE: Duration = Duration::ZERO;

/// Everything a role binary does after SIGINT or SIGTERM (its grace, then
/// closing its session) ends this long after the signal: within the 2 s
/// docs/design.md promises, with room for the process to exit. Longer than
/// every role's grace, so the session close after it has time; shorter than
/// [`LAUNCH_GRACE`], so `grail launch` never kills a role that keeps to it.
pub const ROLE_STOP: Duration = Duration::from_millis(1900);

/// The default of `grail launch --grace`: how long its processes have to
/// exit after its SIGTERM before SIGKILL. Longer than [`ROLE_STOP`] (a role
/// signalled mid-run) and than [`SESSION_CLOSE`] (a role signalled while
/// closing its session at the end of the run, when it no longer watches
/// for signals), so a default launch kills no role that works.
pub const LAUNCH_GRACE: Duration = Duration::from_secs(5);

/// How long a role waits for its Zenoh session to close at the end of a
/// run (or of `grail router`) before it gives up and exits anyway. After a
/// signal the close is cut short at [`ROLE_STOP`] instead. Shorter than
/// [`LAUNCH_GRACE`].
pub const SESSION_CLOSE: Duration = Duration::from_secs(3);

/// How long one query of the sim waits for its answer before it is sent
/// again with the same `seq` (answered from memory if it was acted on). On
/// the way out it bounds how long the sim waits on a query that a role took
/// with it when it stopped, before it looks at presence again and finds the
/// role gone. No stop waits for it: the sim's last save after a signal gets
/// one try within [`STOP_GRACE`], and a save that misses it leaves the run
/// at its previous checkpoint, as a kill would.
pub const REPLY_TIMEOUT: Duration = Duration::from_secs(2);

/// How long the sim, having published `End`, waits for the experts to
/// leave: their leaving is the acknowledgement that `End` reached them. The
/// run is complete either way. No longer than [`SIM_LEAVES`]: the sim
/// leaves only after this wait, and the selector waits for that.
pub const EXPERTS_LEAVE: Duration = Duration::from_secs(2);

/// How long the selector, having seen the sim's `End`, waits for the news
/// that it served `Finish` (answered in Zenoh's callback, which `End` can
/// overtake) before it calls the run ended too soon.
pub const FINISH_SERVED: Duration = Duration::from_secs(2);

/// How long the selector, with the run folder written, waits for the sim to
/// leave: the acknowledgement that the answer to `Finish` reached it. The
/// run is written either way. At least [`EXPERTS_LEAVE`], which the sim
/// may spend first.
pub const SIM_LEAVES: Duration = Duration::from_secs(2);

/// How long a logger, once the sim has ended the run, goes on reading the
/// records still on their way (the wait restarts with each one).
pub const LOGGER_DRAIN: Duration = Duration::from_millis(300);

#[cfg(test)]
mod tests {
    use super::*;

    /// The relations the reasons above require (REPLY_TIMEOUT, FINISH_SERVED
    /// and LOGGER_DRAIN bound waits no other one depends on); changing one
    /// constant without its neighbours fails here.
    #[test]
    fn order() {
        // The roles answer the sim's last save after a signal.
        assert!(STOP_GRACE < SERVE_GRACE);
        // Every role's grace ends before its deadline, leaving time to close.
        for grace in [LOGGER_GRACE, STOP_GRACE, SERVE_GRACE] {
            assert!(grace < ROLE_STOP, "{grace:?} leaves no time to close");
        }
        // The promise of docs/design.md: every role binary stops within 2 s.
        assert!(ROLE_STOP <= Duration::from_secs(2));
        // `grail launch` kills no role that stops as it should, after a
        // signal mid-run or while it closes its session at the end.
        assert!(ROLE_STOP < LAUNCH_GRACE);
        assert!(SESSION_CLOSE < LAUNCH_GRACE);
        // The selector's wait for the sim covers the sim's wait for the experts.
        assert!(EXPERTS_LEAVE <= SIM_LEAVES);
    }
}
