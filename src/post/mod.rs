//! Post-processing: reads results (history CSV, summaries, frames), never the solver.
//!
//! - `history`: the history CSV read back, column by column.
//! - `impact`: the definitions of P0, P1, P2 and the dynamic factors of a force history.
//! - `passage`: where the rail joint is and when the first wheel reaches it.
//! - `run_impact`: the impact of a run (the one source of the run summary, summary.json,
//!   the figures and `railfe post impact`).
//! - `energy`: the energy balance against the deformable bodies' energies, ETOTAL jumps.
//! - `spectrum`: amplitude spectra and transfer functions (rustfft).
//! - `envelope`: maxima of |U2| and |A2| along the track (spatial displacement figures).
//! - `formula`: the closed forms of the source papers (Jenkins, British Rail, Mandal, ...).
//! - `plot`: PNG figures (plotters, embedded font); `figures`: the figures of every run.
//! - `cli`: the `railfe post` and `railfe formula` commands.

pub mod cli;
pub mod energy;
pub mod envelope;
pub mod figures;
pub mod formula;
pub mod history;
pub mod impact;
pub mod passage;
pub mod plot;
pub mod run_impact;
pub mod spectrum;
pub mod track_params;
