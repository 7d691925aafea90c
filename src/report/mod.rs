//! The reporting layer: SVG charts (plotters) and self-contained HTML reports. No physics
//! here: it draws what the study computed.

pub mod analysis;
pub mod chart;
pub mod comfort;
pub mod design;
mod design_input;
mod design_text;
pub mod figures;
pub mod guideway;
pub mod html;

pub use figures::Report;

use thiserror::Error;

/// Why a report could not be drawn.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReportError {
    /// plotters failed.
    #[error("plotting failed: {0}")]
    Plot(String),
    /// A physics computation for the report failed.
    #[error(transparent)]
    Physics(#[from] crate::Error),
}
