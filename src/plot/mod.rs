//! PNG figures for `sph1d`: shock-tube profiles ([`plot_profiles`]), the
//! accuracy/cost figure of a parameter sweep ([`plot_sweep`]), and log-log points with
//! their fitted power laws ([`plot_power_laws`]: `scaling.png`, `convergence.png`).
//!
//! The input types ([`Profile`], [`SweepSeries`]) are in `input` and [`PlotError`] in
//! `error`; the embedded font, text sizes and grid colours that both figures share are in
//! `style`, and the rendering of a figure into a PNG file and its title line in `render`.
//! [`axes`] provides the axes (ranges, ticks, tick labels) and the fitting of text into a
//! width, [`markers`] the sweep's point markers, [`profile`] draws the 2×2 profile figure
//! [`sweep`] the Pareto figure and [`power_law`] the power-law panels. This module only declares them and re-exports the
//! public items, so `sph1d::plot::plot_profiles` and the like keep their paths.
//!
//! Everything is drawn with `plotters` on its pure-Rust bitmap backend. Text
//! uses a DejaVu Sans subset embedded in the binary (`data/fonts/`), so no
//! system font, fontconfig or C graphics library is needed at build or run
//! time.
//!
//! Both entry points validate their input and return a [`PlotError`] instead
//! of panicking: mismatched lengths, empty data, data with no finite values
//! (or, on logarithmic axes, no positive values) and I/O failures are all
//! reported with the name of the offending array or path. Individual
//! non-finite (and, on log axes, non-positive) points are skipped. Files are
//! written atomically ([`crate::atomic`]): the image is rendered in memory, encoded
//! as PNG and written to a temporary file in the destination folder that is then
//! renamed over the destination.

pub mod axes;
mod error;
mod input;
pub mod markers;
pub mod power_law;
pub mod profile;
mod render;
mod style;
pub mod sweep;
#[cfg(test)]
mod testing;

pub use error::PlotError;
pub use input::{Profile, SweepPoint, SweepSeries, Units};
pub use power_law::{plot_power_laws, PowerLawLine, PowerLawPanel};
pub use profile::{
    plot_profiles, plot_profiles_in_window, plot_samples_in_window, PARTICLES_LABEL,
};
pub use sweep::plot_sweep;
