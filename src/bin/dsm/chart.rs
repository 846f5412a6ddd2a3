//! What the charts (plotters) of every command share.

/// The result of drawing one chart: plotters' errors boxed.
pub type PlotResult = std::result::Result<(), Box<dyn std::error::Error>>;
