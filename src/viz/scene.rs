//! What each event becomes in Rerun: the entities, archetypes and colours.
//!
//! A [`Scene`] lives on the logger thread and is the only code that calls
//! `set_time_*` or `log` (Rerun's time is per thread, so both must happen on
//! the same one).

use super::columns::Columns;
use super::event::{Clock, Event, Frame, RunInfo, TrialDone};
use super::milestones::{Milestones, MovingMean, WastedRate};
use super::{blueprint, palette, paths};
use rerun::{
    Ellipsoids3D, FillMode, LineStrips3D, Points3D, RecordingStream, RecordingStreamResult,
    SeriesLines, SeriesPoints, TextLog, ViewCoordinates,
};
use std::collections::VecDeque;

/// Hand positions kept in the trail.
pub const TRAIL_LEN: usize = 40;

/// Trials of one goal in the mean drawn over its competence estimates.
pub const COMPETENCE_MEAN_OVER: usize = 20;

/// The recording and what it must remember between events.
pub struct Scene {
    rec: RecordingStream,
    info: Option<RunInfo>,
    milestones: Option<Milestones>,
    wasted: WastedRate,
    /// Per goal, the mean of its last competence estimates (state-keyed
    /// competence only).
    competence_means: Vec<MovingMean>,
    /// Last logged state of each sphere: (on, current goal).
    spheres: Vec<Option<(bool, bool)>>,
    trail: VecDeque<[f32; 3]>,
    trail_trial: u64,
    columns: Columns,
}

impl Scene {
    pub fn new(rec: RecordingStream) -> Self {
        // Only our timelines: smaller files, and the same run gives the same data.
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Scene {
            rec,
            info: None,
            milestones: None,
            wasted: WastedRate::new(1),
            competence_means: Vec::new(),
            spheres: Vec::new(),
            trail: VecDeque::with_capacity(TRAIL_LEN),
            trail_trial: 0,
            columns: Columns::default(),
        }
    }

    pub fn recording(&self) -> &RecordingStream {
        &self.rec
    }

    fn clock(&self, c: Clock) {
        self.rec.set_time_sequence(paths::STEP, c.step as i64);
        self.rec.set_time_sequence(paths::TRIAL, c.trial as i64);
        self.rec.set_time_sequence(paths::EPOCH, c.epoch as i64);
    }

    pub fn handle(&mut self, event: Event) -> RecordingStreamResult<()> {
        match event {
            Event::Start(info) => self.start(info),
            Event::Motion {
                clock,
                goal,
                frames,
            } => self.motion(clock, goal, frames),
            Event::Trial(t) => self.trial(&t),
            Event::Evaluation { clock, performance } => self.evaluation(clock, &performance),
            Event::Note { clock, text } => {
                self.clock(clock);
                self.note(&text)
            }
        }
    }

    fn note(&self, text: &str) -> RecordingStreamResult<()> {
        self.rec.log(
            paths::LOG,
            &TextLog::new(text).with_level(rerun::TextLogLevel::INFO),
        )
    }

    /// Static styling: coordinates, series names and colours.
    fn start(&mut self, info: RunInfo) -> RecordingStreamResult<()> {
        let r = &self.rec;
        blueprint::send(r, &info)?;
        r.log_static(paths::WORLD, &ViewCoordinates::RIGHT_HAND_Z_UP())?;
        let line = |name: &str, colour: [u8; 4], width: f32| {
            SeriesLines::new()
                .with_names([name])
                .with_colors([colour])
                .with_widths([width])
        };
        for (g, name) in info.goals.iter().enumerate() {
            let c = palette::goal(g);
            if info.competence_by_state {
                // The estimates jump between states: faint points, and
                // their recent mean as the goal's line (one legend entry:
                // both carry the goal's name).
                let [red, green, blue, _] = c;
                r.log_static(
                    paths::competence(name),
                    &SeriesPoints::new()
                        .with_names([name.as_str()])
                        .with_colors([[red, green, blue, 90]])
                        .with_marker_sizes([1.0]),
                )?;
                r.log_static(paths::competence_mean(name), &line(name, c, 2.5))?;
            } else {
                r.log_static(paths::competence(name), &line(name, c, 2.0))?;
            }
            r.log_static(paths::performance(name), &line(name, c, 2.0))?;
            r.log_static(paths::value(name), &line(name, c, 1.5))?;
        }
        r.log_static(paths::OVERALL, &line("overall", palette::OVERALL, 3.5))?;
        r.log_static(
            paths::INTRINSIC,
            &line("intrinsic reward", palette::INTRINSIC, 1.0),
        )?;
        r.log_static(
            paths::WASTED,
            &line(
                &format!("wasted trials (last {})", info.wasted_window),
                palette::WASTED,
                2.0,
            ),
        )?;
        r.log_static(
            paths::LINKS,
            &LineStrips3D::update_fields()
                .with_colors([palette::LINKS])
                .with_radii([0.008]),
        )?;
        r.log_static(
            paths::JOINTS,
            &Points3D::update_fields()
                .with_colors([palette::JOINTS])
                .with_radii([0.011]),
        )?;
        r.log_static(
            paths::HAND,
            &Points3D::update_fields()
                .with_colors([palette::HAND])
                .with_radii([info.hand_radius]),
        )?;
        r.log_static(
            paths::TRAIL,
            &LineStrips3D::update_fields()
                .with_colors([palette::TRAIL])
                .with_radii([0.002]),
        )?;
        r.log_static(
            paths::GOAL_MARK,
            &Ellipsoids3D::update_fields()
                .with_colors([palette::GOAL_MARK])
                .with_fill_mode(FillMode::MajorWireframe)
                .with_line_radii([0.0015]),
        )?;
        self.clock(Clock::default());
        self.note(&format!("run started: {}", info.title))?;
        self.spheres = vec![None; info.goals.len()];
        for g in 0..info.goals.len() {
            self.sphere(&info, g, false, false)?;
        }
        self.labels(&info)?;
        self.milestones = Some(Milestones::new(info.goals.clone(), info.learned));
        self.competence_means = if info.competence_by_state {
            vec![MovingMean::new(COMPETENCE_MEAN_OVER); info.goals.len()]
        } else {
            Vec::new()
        };
        self.wasted = WastedRate::new(info.wasted_window);
        self.info = Some(info);
        Ok(())
    }

    /// Log sphere `g` if its state changed; says whether it did.
    fn sphere(
        &mut self,
        info: &RunInfo,
        g: usize,
        on: bool,
        goal: bool,
    ) -> RecordingStreamResult<bool> {
        if self.spheres[g] == Some((on, goal)) {
            return Ok(false);
        }
        self.spheres[g] = Some((on, goal));
        let colour = if on {
            palette::sphere_on(g)
        } else {
            palette::sphere_off(g)
        };
        self.rec.log(
            paths::sphere(&info.goals[g]),
            &Ellipsoids3D::from_centers_and_radii([info.centres[g]], [info.radii[g]])
                .with_colors([colour])
                .with_fill_mode(FillMode::Solid),
        )?;
        Ok(true)
    }

    /// Log every sphere's label as it now stands (`a`, `a (on)`, `f ← goal`):
    /// on a point above the sphere (and the goal's shell), in its goal's colour at full
    /// strength, so a faded (off) sphere's name reads as well as a lit one's.
    fn labels(&self, info: &RunInfo) -> RecordingStreamResult<()> {
        let labels = info.goals.iter().enumerate().map(|(g, name)| {
            match self.spheres.get(g).copied().flatten().unwrap_or_default() {
                (false, false) => name.clone(),
                (true, false) => format!("{name} (on)"),
                (false, true) => format!("{name} ← goal"),
                (true, true) => format!("{name} (on) ← goal"),
            }
        });
        let tops = info
            .centres
            .iter()
            .zip(&info.radii)
            .map(|(c, r)| [c[0], c[1], c[2] + 1.35 * r + 0.025]);
        self.rec.log(
            paths::LABELS,
            &Points3D::new(tops)
                .with_radii([0.001])
                .with_colors((0..info.goals.len()).map(palette::goal))
                .with_labels(labels),
        )
    }

    fn motion(
        &mut self,
        clock: Clock,
        goal: usize,
        frames: Vec<Frame>,
    ) -> RecordingStreamResult<()> {
        let Some(info) = self.info.take() else {
            return Ok(());
        };
        let result = self.motion_with(&info, clock, goal, frames);
        self.info = Some(info);
        result
    }

    fn motion_with(
        &mut self,
        info: &RunInfo,
        clock: Clock,
        goal: usize,
        frames: Vec<Frame>,
    ) -> RecordingStreamResult<()> {
        if frames.is_empty() {
            return Ok(());
        }
        if clock.trial != self.trail_trial {
            self.trail.clear();
            self.trail_trial = clock.trial;
        }
        // Spheres change a few times a trial at most: logged row by row, on change.
        let mut c = clock;
        for (i, f) in frames.iter().enumerate() {
            c.step = f.step;
            let changed = (0..info.goals.len())
                .any(|g| self.spheres[g] != Some((f.on & (1 << g) != 0, g == goal)));
            if i > 0 && !changed {
                continue;
            }
            self.clock(c);
            if i == 0 {
                self.rec.log(
                    paths::GOAL_MARK,
                    &Ellipsoids3D::from_centers_and_radii(
                        [info.centres[goal]],
                        [info.radii[goal] * 1.35],
                    ),
                )?;
            }
            let mut relabel = false;
            for g in 0..info.goals.len() {
                relabel |= self.sphere(info, g, f.on & (1 << g) != 0, g == goal)?;
            }
            if relabel {
                self.labels(info)?;
            }
        }
        // The arm moves every frame: its poses go out in batches.
        for f in frames {
            let Some(&hand) = f.chain.last() else {
                continue;
            };
            if self.trail.len() == TRAIL_LEN {
                self.trail.pop_front();
            }
            self.trail.push_back(hand);
            c.step = f.step;
            self.columns
                .arm(c, f.chain, self.trail.iter().copied().collect());
        }
        Ok(())
    }

    fn trial(&mut self, t: &TrialDone) -> RecordingStreamResult<()> {
        let Some(info) = &self.info else {
            return Ok(());
        };
        let c = t.clock;
        let cols = &mut self.columns;
        let goal = &info.goals[t.goal];
        cols.scalar(&paths::competence(goal), c, t.competence);
        if let Some(mean) = self.competence_means.get_mut(t.goal) {
            cols.scalar(&paths::competence_mean(goal), c, mean.push(t.competence));
        }
        cols.scalar(paths::INTRINSIC, c, t.intrinsic_reward);
        cols.scalar(paths::WASTED, c, self.wasted.push(t.wasted));
        for (g, v) in t.values.iter().enumerate() {
            cols.scalar(&paths::value(&info.goals[g]), c, *v);
        }
        if !t.values.is_empty() {
            cols.bars(paths::VALUES, c, t.values.clone());
        }
        let note = self
            .milestones
            .as_mut()
            .and_then(|m| m.trial(c.trial, c.epoch, t.goal, t.success));
        if let Some(text) = note {
            self.clock(c);
            self.note(&text)?;
        }
        Ok(())
    }

    fn evaluation(&mut self, clock: Clock, performance: &[f64]) -> RecordingStreamResult<()> {
        let Some(info) = &self.info else {
            return Ok(());
        };
        for (g, p) in performance.iter().enumerate() {
            self.columns
                .scalar(&paths::performance(&info.goals[g]), clock, *p);
        }
        let overall = performance.iter().sum::<f64>() / performance.len().max(1) as f64;
        self.columns.scalar(paths::OVERALL, clock, overall);
        let notes = self
            .milestones
            .as_mut()
            .map(|m| m.evaluation(clock.trial, clock.epoch, performance))
            .unwrap_or_default();
        self.clock(clock);
        for text in notes {
            self.note(&text)?;
        }
        Ok(())
    }

    /// Send pending curve points if they have waited long enough.
    pub fn tick(&mut self) -> RecordingStreamResult<()> {
        if self.columns.due() {
            self.columns.flush(&self.rec)?;
        }
        Ok(())
    }

    /// Send every pending curve point now.
    pub fn flush(&mut self) -> RecordingStreamResult<()> {
        self.columns.flush(&self.rec)
    }
}
