//! Post-processing: reads results (history CSV, summaries, frames), never the solver.
//!
//! - `history`: the history CSV read back, column by column.
//! - `impact`: P1/P2 impact peaks and dynamic impact factors of a force history.
//! - `spectrum`: amplitude spectra and transfer functions (rustfft).
//! - `envelope`: maxima of |U2| and |A2| along the track (spatial displacement figures).
//! - `formula`: the closed forms of the source papers (Jenkins, British Rail, Mandal, ...).
//! - `plot`: PNG plots of histories (plotters, embedded font).
//! - `cli`: the `railfe post` and `railfe formula` commands.

pub mod cli;
pub mod envelope;
pub mod formula;
pub mod history;
pub mod impact;
pub mod plot;
pub mod spectrum;
