//! Results of a run: signal selection, CSV, plots.

pub mod csv;
pub mod plot;
pub mod select;
pub mod view;

pub use csv::ResultsWriter;
pub use plot::{PlotEntry, PlotSpec, Series, resolve_plot, write_plot};
pub use select::{glob_match, select_signals};
