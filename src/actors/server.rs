//! The query server every answering role runs: the expert's step queries and
//! the selector's calls go through the same code, run in Zenoh's delivery
//! callback (no task hop per query).
//!
//! Per query: decode the payload (a bad one is counted by the inbox and
//! dropped), let the role check that it is a request it serves, and answer.
//! The sim resends a request it got no reply to with the same `seq`; a
//! request already answered gets the remembered answer again, without the
//! role acting twice, and one older than the last answered is dropped. This
//! is the role's half of exactly-once (docs/design.md, "The wire").

use super::zenoh_context::ZenohContext;
use crate::wire::{Inbox, Message, encode};
use anyhow::Result;
use std::sync::{Arc, Mutex};
use zenoh::bytes::ZBytes;
use zenoh::key_expr::KeyExpr;
use zenoh::query::{Query, Queryable};
use zenoh::{Session, Wait};

/// What a role does with the requests it serves. It answers inside Zenoh's
/// delivery callback, so it must not wait on anything async.
pub(super) trait Responder: Send + 'static {
    type Request;
    /// The request carried by `message` and its `seq`, or why it is not one
    /// this role serves.
    fn accept(&self, message: Message) -> Result<(u64, Self::Request), &'static str>;
    /// Answer a request seen for the first time, or say why it makes no sense.
    fn respond(&mut self, request: Self::Request) -> Result<Message, &'static str>;
    /// Checked after every reply: whether to stop serving.
    fn finished(&self) -> bool {
        false
    }
}

/// The last answer given, to repeat it when the sim resends.
#[derive(Debug, Default)]
struct LastAnswer {
    /// Shared bytes: repeating or keeping an answer copies nothing.
    last: Option<(u64, ZBytes)>,
}

enum Seen {
    Repeat(ZBytes),
    Stale,
    New,
}

impl LastAnswer {
    fn check(&self, seq: u64) -> Seen {
        match &self.last {
            Some((s, bytes)) if *s == seq => Seen::Repeat(bytes.clone()),
            Some((s, _)) if *s > seq => Seen::Stale,
            _ => Seen::New,
        }
    }
}

/// A responder with the memory of its last answer, shared with the callback.
struct Served<R> {
    /// Taken back when serving ends; a query arriving after is dropped.
    responder: Option<R>,
    answers: LastAnswer,
    /// Told once the responder is finished.
    done: Option<tokio::sync::oneshot::Sender<()>>,
}

/// A responder serving on its key.
pub(super) struct Server<R> {
    key: String,
    queryable: Queryable<()>,
    served: Arc<Mutex<Served<R>>>,
    done: tokio::sync::oneshot::Receiver<()>,
}

/// Serve `responder` on `key` from now on.
///
/// The queryable answers in Zenoh's delivery callback, on whichever thread
/// delivers the query: there is no hop to a task per query, and within one
/// process a query is answered on the sim's own thread. Dropping the server
/// undeclares the queryable.
pub(super) async fn declare<R: Responder>(
    session: &Session,
    key: &str,
    inbox: Arc<Inbox>,
    responder: R,
) -> Result<Server<R>> {
    let (tx, done) = tokio::sync::oneshot::channel();
    let served = Arc::new(Mutex::new(Served {
        responder: Some(responder),
        answers: LastAnswer::default(),
        done: Some(tx),
    }));
    // Parsed once: every reply goes on this key.
    let name: KeyExpr<'static> = KeyExpr::try_from(key.to_string()).zenoh(format!("key {key}"))?;
    let shared = served.clone();
    let queryable = session
        .declare_queryable(name.clone())
        .callback(move |query| answer(&shared, &name, &inbox, query))
        .await
        .zenoh(format!("queryable {key}"))?;
    Ok(Server {
        key: key.to_string(),
        queryable,
        served,
        done,
    })
}

impl<R: Responder> Server<R> {
    /// Wait until the responder is finished; stop serving and give it back.
    pub async fn finished(self) -> Result<R> {
        let key = self.key;
        // An error here means the sender is gone: never while declared.
        let _ = self.done.await;
        self.queryable
            .undeclare()
            .await
            .zenoh(format!("undeclare {key}"))?;
        // The callback that finished it may still be returning: the lock
        // waits for it.
        let mut served = self.served.lock().unwrap_or_else(|p| p.into_inner());
        served
            .responder
            .take()
            .ok_or_else(|| anyhow::anyhow!("the responder on {key} was taken"))
    }
}

/// One query: decode, check, answer (from memory when repeated).
fn answer<R: Responder>(
    served: &Mutex<Served<R>>,
    key_expr: &KeyExpr<'static>,
    inbox: &Inbox,
    query: Query,
) {
    let key = key_expr.as_str();
    let Some(payload) = query.payload() else {
        inbox.unexpected(key, "a query without payload");
        return;
    };
    let Some(message) = inbox.open(key, &payload.to_bytes()) else {
        return;
    };
    let mut guard = served
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    let s = &mut *guard;
    let Some(responder) = s.responder.as_mut() else {
        return;
    };
    let (seq, request) = match responder.accept(message) {
        Ok(r) => r,
        Err(why) => {
            inbox.unexpected(key, why);
            return;
        }
    };
    let bytes = match s.answers.check(seq) {
        Seen::Repeat(bytes) => bytes,
        Seen::Stale => {
            inbox.unexpected(key, "a request older than the last answered");
            return;
        }
        Seen::New => {
            let answer = match responder.respond(request) {
                Ok(a) => a,
                Err(why) => {
                    inbox.unexpected(key, why);
                    return;
                }
            };
            match encode(&answer) {
                Ok(b) => {
                    let b = ZBytes::from(b);
                    s.answers.last = Some((seq, b.clone()));
                    b
                }
                Err(e) => {
                    tracing::warn!("cannot encode an answer on {key}: {e}");
                    return;
                }
            }
        }
    };
    if let Err(e) = query.reply(key_expr.clone(), bytes).wait() {
        tracing::warn!("cannot answer on {key}: {e}");
    }
    if responder.finished()
        && let Some(done) = s.done.take()
    {
        let _ = done.send(());
    }
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resent_request_gets_the_same_answer_and_an_old_one_none() {
        let mut a = LastAnswer::default();
        assert!(matches!(a.check(1), Seen::New));
        a.last = Some((5, ZBytes::from(vec![7u8, 8])));
        assert!(matches!(a.check(5), Seen::Repeat(b) if b.to_bytes()[..] == [7, 8]));
        assert!(matches!(a.check(4), Seen::Stale));
        assert!(matches!(a.check(6), Seen::New));
    }
}
