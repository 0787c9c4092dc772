//! Results of a run: signal selection, CSV, plots, the 3-D view.

pub mod csv;
pub mod decimate;
pub mod plot;
pub mod select;
pub mod view;

pub use csv::ResultsWriter;
pub use plot::{
    FOLLOWER_COLOUR, Figure, LEADER_COLOUR, Limit, PlotEntry, PlotSpec, Series, resolve_plot,
    write_figures,
};
pub use select::{glob_match, select_signals};
