//! Curves gathered row by row and sent as columns.
//!
//! One `log` call per point costs more on this machine than a whole training
//! trial, the curves get a dozen points a trial and the arm a few hundred,
//! and every chunk sent carries a fixed overhead (about 2 kB in the file). So
//! the scene appends points and arm poses here and sends each entity's
//! pending rows as one chunk (`send_columns`) every few hundred milliseconds:
//! the viewer stays live, the logger keeps up, the file stays small.

use super::event::Clock;
use super::paths;
use rerun::{
    BarChart, LineStrips3D, Points3D, RecordingStream, RecordingStreamResult, Scalars, TimeColumn,
};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// How long points may wait before they are sent.
pub const FLUSH_EVERY: Duration = Duration::from_millis(250);

/// Pending points that force a flush, whatever the time.
const MAX_PENDING: usize = 20_000;

#[derive(Debug, Default)]
struct Times {
    step: Vec<i64>,
    trial: Vec<i64>,
    epoch: Vec<i64>,
}

impl Times {
    fn push(&mut self, c: Clock) {
        self.step.push(c.step as i64);
        self.trial.push(c.trial as i64);
        self.epoch.push(c.epoch as i64);
    }
    fn take(&mut self) -> [TimeColumn; 3] {
        [
            TimeColumn::new_sequence(paths::STEP, std::mem::take(&mut self.step)),
            TimeColumn::new_sequence(paths::TRIAL, std::mem::take(&mut self.trial)),
            TimeColumn::new_sequence(paths::EPOCH, std::mem::take(&mut self.epoch)),
        ]
    }
}

/// Scalar series and bar charts waiting to be sent.
#[derive(Debug)]
pub struct Columns {
    scalars: BTreeMap<String, (Times, Vec<f64>)>,
    bars: BTreeMap<String, (Times, Vec<Vec<f64>>)>,
    arm: Times,
    /// Frame origins along the chain, one pose per row.
    chains: Vec<Vec<[f32; 3]>>,
    /// The hand's trail, one line per row.
    trails: Vec<Vec<[f32; 3]>>,
    pending: usize,
    last_flush: Instant,
}

impl Default for Columns {
    fn default() -> Self {
        Columns {
            scalars: BTreeMap::new(),
            bars: BTreeMap::new(),
            arm: Times::default(),
            chains: Vec::new(),
            trails: Vec::new(),
            pending: 0,
            last_flush: Instant::now(),
        }
    }
}

impl Columns {
    /// One point of the scalar series at `path`.
    pub fn scalar(&mut self, path: &str, clock: Clock, value: f64) {
        let (t, v) = self.scalars.entry(path.to_string()).or_default();
        t.push(clock);
        v.push(value);
        self.pending += 1;
    }

    /// One bar chart at `path`.
    pub fn bars(&mut self, path: &str, clock: Clock, values: Vec<f64>) {
        let (t, v) = self.bars.entry(path.to_string()).or_default();
        t.push(clock);
        v.push(values);
        self.pending += 1;
    }

    /// One pose of the arm (frame origins, hand last) with the hand's trail.
    pub fn arm(&mut self, clock: Clock, chain: Vec<[f32; 3]>, trail: Vec<[f32; 3]>) {
        self.arm.push(clock);
        self.chains.push(chain);
        self.trails.push(trail);
        self.pending += 1;
    }

    /// Is it time to send?
    pub fn due(&self) -> bool {
        self.pending >= MAX_PENDING
            || (self.pending > 0 && self.last_flush.elapsed() >= FLUSH_EVERY)
    }

    /// Send everything pending.
    pub fn flush(&mut self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        self.last_flush = Instant::now();
        if self.pending == 0 {
            return Ok(());
        }
        self.pending = 0;
        for (path, (t, v)) in &mut self.scalars {
            if v.is_empty() {
                continue;
            }
            let values = std::mem::take(v);
            rec.send_columns(
                path.as_str(),
                t.take(),
                Scalars::update_fields()
                    .with_scalars(values)
                    .columns_of_unit_batches()?,
            )?;
        }
        if !self.chains.is_empty() {
            self.flush_arm(rec)?;
        }
        for (path, (t, v)) in &mut self.bars {
            if v.is_empty() {
                continue;
            }
            let values = std::mem::take(v);
            rec.send_columns(
                path.as_str(),
                t.take(),
                BarChart::update_fields()
                    .with_many_values(values)
                    .columns_of_unit_batches()?,
            )?;
        }
        Ok(())
    }

    fn flush_arm(&mut self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        let chains = std::mem::take(&mut self.chains);
        let trails = std::mem::take(&mut self.trails);
        let n = chains.len();
        let [step, trial, epoch] = self.arm.take();
        let times = || [step.clone(), trial.clone(), epoch.clone()];
        let hands: Vec<[f32; 3]> = chains
            .iter()
            .map(|c| c.last().copied().unwrap_or_default())
            .collect();
        rec.send_columns(
            paths::JOINTS,
            times(),
            Points3D::update_fields()
                .with_positions(chains.iter().flat_map(|c| c.iter().copied()))
                .columns(chains.iter().map(Vec::len))?,
        )?;
        rec.send_columns(
            paths::LINKS,
            times(),
            LineStrips3D::update_fields()
                .with_strips(chains)
                .columns(std::iter::repeat_n(1, n))?,
        )?;
        rec.send_columns(
            paths::HAND,
            times(),
            Points3D::update_fields()
                .with_positions(hands)
                .columns_of_unit_batches()?,
        )?;
        rec.send_columns(
            paths::TRAIL,
            times(),
            LineStrips3D::update_fields()
                .with_strips(trails)
                .columns(std::iter::repeat_n(1, n))?,
        )?;
        Ok(())
    }
}
