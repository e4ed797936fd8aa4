//! The query server every answering role runs: the expert's step queries and
//! the selector's calls go through the same loop.
//!
//! Per query: decode the payload (a bad one is counted by the inbox and
//! dropped), let the role check that it is a request it serves, and answer.
//! The sim resends a request it got no reply to with the same `seq`; a
//! request already answered gets the remembered answer again, without the
//! role acting twice, and one older than the last answered is dropped. This
//! is the role's half of exactly-once (docs/design.md, "The wire").

use crate::wire::{Inbox, Message, encode};
use zenoh::handlers::FifoChannelHandler;
use zenoh::query::{Query, Queryable};

/// What a role does with the requests it serves.
pub(super) trait Responder {
    type Request;
    /// The request carried by `message` and its `seq`, or why it is not one
    /// this role serves.
    fn accept(&self, message: Message) -> Result<(u64, Self::Request), &'static str>;
    /// Answer a request seen for the first time, or say why it makes no sense.
    async fn respond(&mut self, request: Self::Request) -> Result<Message, &'static str>;
    /// Checked after every reply: whether to stop serving.
    fn finished(&self) -> bool {
        false
    }
}

/// The last answer given, to repeat it when the sim resends.
#[derive(Debug, Default)]
struct LastAnswer {
    last: Option<(u64, Vec<u8>)>,
}

enum Seen {
    Repeat(Vec<u8>),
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

/// Answer the queries on `key` until the queryable closes (returns false)
/// or the responder is finished (returns true).
pub(super) async fn serve<R: Responder>(
    queryable: &Queryable<FifoChannelHandler<Query>>,
    key: &str,
    inbox: &Inbox,
    responder: &mut R,
) -> bool {
    let mut answers = LastAnswer::default();
    while let Ok(query) = queryable.recv_async().await {
        let Some(payload) = query.payload() else {
            inbox.unexpected(key, "a query without payload");
            continue;
        };
        let Some(message) = inbox.open(key, &payload.to_bytes()) else {
            continue;
        };
        let (seq, request) = match responder.accept(message) {
            Ok(r) => r,
            Err(why) => {
                inbox.unexpected(key, why);
                continue;
            }
        };
        let bytes = match answers.check(seq) {
            Seen::Repeat(bytes) => bytes,
            Seen::Stale => {
                inbox.unexpected(key, "a request older than the last answered");
                continue;
            }
            Seen::New => {
                let answer = match responder.respond(request).await {
                    Ok(a) => a,
                    Err(why) => {
                        inbox.unexpected(key, why);
                        continue;
                    }
                };
                match encode(&answer) {
                    Ok(b) => {
                        answers.last = Some((seq, b.clone()));
                        b
                    }
                    Err(e) => {
                        tracing::warn!("cannot encode an answer on {key}: {e}");
                        continue;
                    }
                }
            }
        };
        if let Err(e) = query.reply(key, bytes).await {
            tracing::warn!("cannot answer on {key}: {e}");
        }
        if responder.finished() {
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resent_request_gets_the_same_answer_and_an_old_one_none() {
        let mut a = LastAnswer::default();
        assert!(matches!(a.check(1), Seen::New));
        a.last = Some((5, vec![7, 8]));
        assert!(matches!(a.check(5), Seen::Repeat(b) if b == vec![7, 8]));
        assert!(matches!(a.check(4), Seen::Stale));
        assert!(matches!(a.check(6), Seen::New));
    }
}
