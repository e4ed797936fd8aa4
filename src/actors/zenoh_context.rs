//! Zenoh's errors into the shell's one error style: `anyhow` with context.
//!
//! Zenoh returns `Box<dyn Error + Send + Sync>`; formatting it into a new
//! message (`anyhow!("…: {e}")`) would keep its text and lose the error
//! itself. [`ZenohContext::zenoh`] keeps it as the source under a line that
//! says what grail was doing, so `{:#}` prints the whole chain.

use std::fmt::Display;

pub(crate) trait ZenohContext<T> {
    /// The error, if any, with `doing` as its context.
    fn zenoh(self, doing: impl Display + Send + Sync + 'static) -> anyhow::Result<T>;
    /// The same, the context made only on error (for calls on a hot path).
    fn zenoh_with<C: Display + Send + Sync + 'static>(
        self,
        doing: impl FnOnce() -> C,
    ) -> anyhow::Result<T>;
}

impl<T> ZenohContext<T> for Result<T, zenoh::Error> {
    fn zenoh(self, doing: impl Display + Send + Sync + 'static) -> anyhow::Result<T> {
        self.zenoh_with(|| doing)
    }

    fn zenoh_with<C: Display + Send + Sync + 'static>(
        self,
        doing: impl FnOnce() -> C,
    ) -> anyhow::Result<T> {
        self.map_err(|e| anyhow::Error::from_boxed(e).context(doing()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_zenoh_error_stays_the_source_under_the_context() {
        let r: Result<(), zenoh::Error> = Err("no route to router".into());
        let e = r.zenoh("queryable grail/x/selector/call").unwrap_err();
        assert_eq!(
            format!("{e:#}"),
            "queryable grail/x/selector/call: no route to router"
        );
        assert_eq!(e.chain().count(), 2);
    }
}
