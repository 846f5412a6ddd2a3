//! Progress of long runs on stderr: an `indicatif` bar when stderr is a
//! terminal, plain `dsm: ...` lines otherwise (at most one per stage step
//! every few seconds, so logs of long runs stay short).

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use dsm::progress::Progress;
use indicatif::{ProgressBar, ProgressStyle};

/// The CLI's progress sink (see the module docs).
pub struct CliProgress {
    terminal: bool,
    state: Mutex<State>,
}

struct State {
    bar: Option<ProgressBar>,
    stage: String,
    total: Option<u64>,
    last_line: Option<Instant>,
}

/// Least time between two plain progress lines of one stage.
const PLAIN_EVERY: Duration = Duration::from_secs(5);

impl CliProgress {
    /// A sink that draws a bar when stderr is a terminal.
    pub fn new() -> Self {
        Self {
            terminal: std::io::stderr().is_terminal(),
            state: Mutex::new(State {
                bar: None,
                stage: String::new(),
                total: None,
                last_line: None,
            }),
        }
    }

    fn state(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl Progress for CliProgress {
    fn start(&self, stage: &str, total: Option<u64>) {
        let mut s = self.state();
        if let Some(bar) = s.bar.take() {
            bar.finish_and_clear();
        }
        s.stage = stage.to_string();
        s.total = total;
        s.last_line = None;
        if self.terminal {
            let bar = match total {
                Some(n) => ProgressBar::new(n).with_style(
                    ProgressStyle::with_template(
                        "{prefix:>10} [{bar:30}] {pos}/{len} {elapsed_precise} {msg}",
                    )
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
                ),
                None => ProgressBar::new_spinner().with_style(
                    ProgressStyle::with_template(
                        "{prefix:>10} {spinner} {pos} {elapsed_precise} {msg}",
                    )
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
                ),
            };
            bar.set_prefix(stage.to_string());
            bar.enable_steady_tick(Duration::from_millis(200));
            s.bar = Some(bar);
        } else {
            eprintln!("dsm: {stage}: started");
        }
    }

    fn update(&self, done: u64, message: &str) {
        let mut s = self.state();
        if let Some(bar) = &s.bar {
            bar.set_position(done);
            bar.set_message(message.to_string());
        } else if !self.terminal && s.last_line.is_none_or(|t| t.elapsed() >= PLAIN_EVERY) {
            let of = s.total.map(|n| format!("/{n}")).unwrap_or_default();
            eprintln!("dsm: {} {done}{of}: {message}", s.stage);
            s.last_line = Some(Instant::now());
        }
    }

    fn note(&self, message: &str) {
        let s = self.state();
        match &s.bar {
            Some(bar) => bar.println(format!("dsm: {message}")),
            None => eprintln!("dsm: {message}"),
        }
    }

    fn finish(&self) {
        let mut s = self.state();
        if let Some(bar) = s.bar.take() {
            bar.finish_and_clear();
        } else if !self.terminal && !s.stage.is_empty() {
            eprintln!("dsm: {}: done", s.stage);
        }
    }
}

/// The library's `log` warnings and errors on stderr as `dsm: warning: …`
/// (the library reports through the `log` facade and never prints).
struct StderrLog;

impl log::Log for StderrLog {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Warn
    }
    fn log(&self, r: &log::Record) {
        if self.enabled(r.metadata()) {
            let level = if r.level() == log::Level::Error {
                "error"
            } else {
                "warning"
            };
            eprintln!("dsm: {level}: {}", r.args());
        }
    }
    fn flush(&self) {}
}

static STDERR_LOG: StderrLog = StderrLog;

/// Routes the library's warnings to stderr (call once, at start).
pub fn install_logger() {
    if log::set_logger(&STDERR_LOG).is_ok() {
        log::set_max_level(log::LevelFilter::Warn);
    }
}
