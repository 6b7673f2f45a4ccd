//! Progress bars on stderr, the one kind every long command draws: a run's bar (the
//! fraction of its end time reached) and a scaling study's (points measured of all).
//! A bar is drawn only when asked for and stderr is a terminal, so that logs and pipes
//! get no control sequences; without one, commands print a line per finished item
//! instead (`sph1d sweep`'s `[3/8] N = ...`).

use std::io::IsTerminal;

pub use indicatif::ProgressBar;

/// What a bar counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Counting {
    /// A fraction, shown in percent: the bar's length is its whole.
    Percent,
    /// Items done of all, shown as `3/8`.
    Items,
}

/// A bar of `length` steps, or `None` when not `wanted` or stderr is no terminal.
pub fn bar(wanted: bool, length: u64, counting: Counting) -> Option<ProgressBar> {
    if !wanted || !std::io::stderr().is_terminal() {
        return None;
    }
    let template = match counting {
        Counting::Percent => "{bar:40} {percent:>3}% {elapsed_precise} {msg}",
        Counting::Items => "{bar:40} {pos}/{len} {elapsed_precise} {msg}",
    };
    let bar = ProgressBar::new(length);
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    Some(bar)
}
