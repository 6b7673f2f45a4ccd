//! [`PlotError`], what the plotting functions return instead of panicking: bad input
//! (mismatched lengths, no data, no finite or positive values, an unmappable range),
//! I/O failures, an output that may not be replaced, rendering failures and an unloadable embedded font.

use std::path::PathBuf;

use crate::atomic::{AtomicWriteError, DestinationError};

/// Errors returned by the plotting functions.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// A field of a [`Profile`](super::Profile) does not have as many values as its `x`.
    #[error("{profile} profile: `{field}` has {found} values but `x` has {expected}")]
    LengthMismatch {
        /// Which profile (`"particles"` or `"exact"`).
        profile: &'static str,
        /// Name of the offending field.
        field: &'static str,
        /// Length of `x`.
        expected: usize,
        /// Length of the offending field.
        found: usize,
    },
    /// There is nothing to plot at all.
    #[error("{what}: no data points")]
    Empty {
        /// What was empty.
        what: String,
    },
    /// Every value (or every `(x, y)` pair) is NaN or infinite.
    #[error("{what}: none of the {count} points is finite")]
    NoFiniteData {
        /// What was being plotted.
        what: String,
        /// Number of points that were examined.
        count: usize,
    },
    /// No point is both finite and strictly positive, as logarithmic axes need.
    #[error("{what}: none of the {count} points is finite and positive (needed on log axes)")]
    NoPositiveData {
        /// What was being plotted.
        what: String,
        /// Number of points that were examined.
        count: usize,
    },
    /// The data span a range that cannot be mapped to an axis (e.g. overflow).
    #[error("{what}: data range [{min}, {max}] cannot be drawn on an axis")]
    BadRange {
        /// What was being plotted.
        what: String,
        /// Smallest finite value.
        min: f64,
        /// Largest finite value.
        max: f64,
    },
    /// Creating, writing or renaming a file failed.
    #[error("cannot {action} `{}`: {source}", path.display())]
    Io {
        /// What was being attempted.
        action: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The output file is not one that may be replaced (a folder, a device, a FIFO, a
    /// socket); nothing was written.
    #[error(transparent)]
    Refused(DestinationError),
    /// The drawing library reported an error (or panicked) while rendering.
    #[error("rendering `{}` failed: {message}", path.display())]
    Render {
        /// The destination image.
        path: PathBuf,
        /// The library's message.
        message: String,
    },
    /// The embedded font could not be parsed (a build problem, not a data problem).
    #[error("the embedded font could not be loaded")]
    Font,
    /// A Pareto-front index given to [`plot_sweep`](super::plot_sweep) names no point of the series.
    #[error(
        "sweep: the Pareto front names point {point} of series {series}, which does not exist"
    )]
    FrontOutOfRange {
        /// Index of the series.
        series: usize,
        /// Index of the point within the series.
        point: usize,
    },
}

impl From<AtomicWriteError> for PlotError {
    fn from(error: AtomicWriteError) -> Self {
        let (action, path, source) = match error {
            AtomicWriteError::Refused(DestinationError::Inspect { path, source }) => {
                ("write", path, source)
            }
            AtomicWriteError::Refused(refusal) => return PlotError::Refused(refusal),
            AtomicWriteError::CreateTemporary {
                path,
                folder,
                source,
            } => {
                let text = format!(
                    "cannot create a temporary file in `{}`: {source}",
                    folder.display()
                );
                ("write", path, std::io::Error::new(source.kind(), text))
            }
            AtomicWriteError::Write { path, source } => ("write", path, source),
            AtomicWriteError::Persist { path, source } => {
                ("move the rendered image to", path, source)
            }
        };
        PlotError::Io {
            action,
            path,
            source,
        }
    }
}
