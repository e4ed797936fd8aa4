//! Reports over many runs: sweeps over seeds and selectors, the tables and
//! figures that compare them, and the paper's numbers to compare against.

pub mod sweep;
