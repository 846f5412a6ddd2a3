//! Progress of long library runs (surveys, scans, band optimisations).
//!
//! The library never prints. A long protocol takes a `&dyn Progress` and
//! reports stages and steps to it; the `dsm` CLI turns them into a progress
//! bar (terminal) or plain lines (otherwise), a test passes [`Silent`], and a
//! program that uses the `log` facade passes [`LogProgress`].

/// A sink for progress reports. Every method has an empty default.
pub trait Progress: Send + Sync {
    /// A new stage starts (e.g. `"indent"`), with `total` steps when known.
    fn start(&self, _stage: &str, _total: Option<u64>) {}
    /// `done` steps of the current stage are finished; `message` is a short status.
    fn update(&self, _done: u64, _message: &str) {}
    /// A one-line result worth keeping (e.g. `"cap 3: barrier 1.23e-2"`).
    fn note(&self, _message: &str) {}
    /// The current stage is over.
    fn finish(&self) {}
}

/// Reports nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Progress for Silent {}

/// Forwards every report to the `log` facade (`info` for stages and notes,
/// `debug` for steps), target `"dsm"`.
#[derive(Clone, Copy, Debug, Default)]
pub struct LogProgress;

impl Progress for LogProgress {
    fn start(&self, stage: &str, total: Option<u64>) {
        match total {
            Some(n) => log::info!(target: "dsm", "{stage}: {n} steps"),
            None => log::info!(target: "dsm", "{stage}"),
        }
    }
    fn update(&self, done: u64, message: &str) {
        log::debug!(target: "dsm", "{done}: {message}");
    }
    fn note(&self, message: &str) {
        log::info!(target: "dsm", "{message}");
    }
}
