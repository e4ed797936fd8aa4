//! Rerun logging: watch a run learn, live or from a saved `.rrd`.
//!
//! Numbers in `trials.csv` say *whether* the arm learned; the viewer shows
//! *how*: the arm reaching in 3D, spheres lighting up, and the competence
//! curves climbing goal by goal while the selector's values shift. This
//! module exists so that can be watched without slowing the learning down.
//!
//! The pieces, in the order data flows through them:
//! - [`observer`]: an [`Observer`](crate::experiment::Observer) on the
//!   learning thread that turns steps and records into plain [`event`]s,
//!   thinning the arm's motion;
//! - [`logger`]: a bounded channel to a thread that owns the Rerun
//!   recording; arm motion is dropped when the thread falls behind, records
//!   never are;
//! - [`scene`]: on that thread, each event becomes entities
//!   ([`paths`]) coloured by [`palette`], with [`milestones`] for the text
//!   log, and curve points sent in batches ([`columns`]);
//! - [`blueprint`]: the layout the viewer opens on; [`target`]: spawn a
//!   viewer, connect to one, or save a file.
//!
//! The core (`world`, `agent`, `experiment`) never imports this module.

pub(crate) mod blueprint;
pub(crate) mod columns;
pub(crate) mod event;
pub mod logger;
pub(crate) mod milestones;
pub(crate) mod observer;
pub(crate) mod palette;
pub mod paths;
pub(crate) mod scene;
pub(crate) mod target;

pub use logger::{Logger, LoggerStats};
pub use observer::{RerunObserver, Thinning};
pub use target::Target;
