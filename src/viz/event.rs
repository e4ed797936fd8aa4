//! What the logger thread is told: plain data, no Rerun types.
//!
//! The learning thread builds these from the world and the run's records and
//! sends them down a channel; only the logger thread turns them into Rerun
//! archetypes. Keeping them plain keeps the learning side cheap and lets any
//! source (the headless runner today, a Zenoh subscriber later) feed the same
//! logger.

/// Where the run is on each timeline when an event happens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Clock {
    /// Training control steps so far (the `step` timeline).
    pub step: u64,
    /// The trial: the one in progress for arm motion, trials done for
    /// records and evaluations (the `trial` timeline).
    pub trial: u64,
    /// The epoch of `trial` (the `epoch` timeline).
    pub epoch: u64,
}

/// The arm after one control step.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Training control steps so far, this step included.
    pub step: u64,
    /// Origin of every frame along the kinematic chain, base first, hand last.
    pub chain: Vec<[f32; 3]>,
    /// Sphere on/off bits (bit i = sphere i).
    pub on: u64,
}

/// Static facts about the run, sent once before anything else.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInfo {
    /// One line for the text log: scenario, selector, seed.
    pub title: String,
    /// Goal (sphere) names, in goal order.
    pub goals: Vec<String>,
    /// Sphere centres, root frame, metres.
    pub centres: Vec<[f32; 3]>,
    pub radii: Vec<f32>,
    pub hand_radius: f32,
    /// Performance at or above which a goal counts as learned.
    pub learned: f64,
    pub trials_per_epoch: u64,
    /// Trials in the moving window of the wasted-trial rate.
    pub wasted_window: usize,
    /// Competence is kept per (state, goal), so one goal's points jump
    /// between states: drawn as points rather than a line.
    pub competence_by_state: bool,
    /// The arm's frame origins at its home posture, base first: with the
    /// spheres, what the 3D view must frame.
    pub home: Vec<[f32; 3]>,
}

/// One finished training trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialDone {
    pub clock: Clock,
    pub goal: usize,
    pub success: bool,
    /// The selector's competence for (state, goal) after the trial.
    pub competence: f64,
    pub intrinsic_reward: f64,
    pub wasted: bool,
    /// The selector's value of every goal in the state the trial began in,
    /// after learning from it.
    pub values: Vec<f64>,
}

/// Everything the logger thread can be sent.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    Start(RunInfo),
    /// The arm moving during one trial toward `goal` (may be dropped).
    Motion {
        clock: Clock,
        goal: usize,
        frames: Vec<Frame>,
    },
    Trial(TrialDone),
    /// Per-goal greedy performance, in goal order.
    Evaluation {
        clock: Clock,
        performance: Vec<f64>,
    },
    /// A line for the text log.
    Note {
        clock: Clock,
        text: String,
    },
}

impl Event {
    /// Arm motion may be dropped when the logger falls behind; nothing else may.
    pub fn droppable(&self) -> bool {
        matches!(self, Event::Motion { .. })
    }
}
