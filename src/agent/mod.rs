//! The agent: low-level experts that learn to reach, and the high-level goal
//! selector that decides which expert practises next.
//!
//! - [`expert`]: one actor-critic learner per goal (CACLA on radial basis features).
//! - [`competence`]: competence per (key, goal) and the intrinsic reward it yields.
//! - [`selector`]: GRAIL, C-GRAIL, M-GRAIL and the random floor.

pub mod competence;
pub mod estimate;
pub mod expert;
pub mod selector;
