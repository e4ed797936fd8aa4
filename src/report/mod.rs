//! Reports over many runs: sweeps over seeds and selectors, the tables and
//! figures that compare them, and the paper's numbers to compare against.

pub mod data;
pub mod figures;
pub mod paper;
pub mod stats;
pub mod sweep;
pub mod table;

use std::path::Path;

/// Write the figures, `table.md` and `table.json` of the sweep in `sweep` into `out`.
pub fn report(sweep: &Path, out: &Path, learned: f64) -> Result<table::Table, String> {
    let data = data::SweepData::load(sweep, learned)?;
    write(&data, out)
}

/// Write the figures and tables of loaded data into `out`.
pub fn write(data: &data::SweepData, out: &Path) -> Result<table::Table, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    figures::write_all(data, out)?;
    let t = table::table(data);
    let io = |e: std::io::Error| format!("{}: {e}", out.display());
    std::fs::write(out.join("table.md"), t.markdown()).map_err(io)?;
    let json = serde_json::to_string_pretty(&t).map_err(|e| e.to_string())?;
    std::fs::write(out.join("table.json"), json + "\n").map_err(io)?;
    Ok(t)
}
