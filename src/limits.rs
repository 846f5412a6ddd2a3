//! Up-front limits: what this machine can hold, how many threads it can run,
//! and how much of a bad value an error message echoes.
//!
//! Every protocol checks its sizes here *before* it computes anything, so a
//! request that would exhaust memory or spawn threads until the OS refuses is
//! turned down at once with a message that says how much it would need.

use crate::error::{DsmError, Result, Status};

/// Longest prefix of a bad value that an error message echoes (characters).
pub const ECHO_CHARS: usize = 80;

/// `text` if it has at most [`ECHO_CHARS`] characters, else its first
/// [`ECHO_CHARS`] characters followed by `… (N more characters)`.
pub fn echo(text: &str) -> String {
    let n = text.chars().count();
    if n <= ECHO_CHARS {
        return text.to_string();
    }
    let head: String = text.chars().take(ECHO_CHARS).collect();
    format!("{head}… ({} more characters)", n - ECHO_CHARS)
}

/// Every line of a multi-line message cut by [`echo`], and at most 12 lines
/// (a parser's message may quote the offending input line in full).
pub fn echo_lines(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let mut out: Vec<String> = lines.iter().take(12).map(|l| echo(l)).collect();
    if lines.len() > 12 {
        out.push(format!("… ({} more lines)", lines.len() - 12));
    }
    out.join("\n")
}

/// Bytes of memory this process may use: the smaller of the machine's
/// physical memory (`MemTotal` of `/proc/meminfo`) and the address-space
/// limit (`ulimit -v`, from `/proc/self/limits`). `None` when neither can be
/// read (then no memory check refuses anything).
pub fn memory_bytes() -> Option<u64> {
    let total = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| parse_meminfo_total(&t));
    let cap = std::fs::read_to_string("/proc/self/limits")
        .ok()
        .and_then(|t| parse_address_space_limit(&t));
    match (total, cap) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// `MemTotal` in bytes from the text of `/proc/meminfo`.
fn parse_meminfo_total(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// The soft "Max address space" limit in bytes from `/proc/self/limits`
/// (`None` when unlimited).
fn parse_address_space_limit(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    let soft = line["Max address space".len()..]
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

/// A byte count for messages: `512 B`, `3.2 MiB`, `41.0 GiB`, ….
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = bytes;
    let mut k = 0;
    while v >= 1024.0 && k + 1 < UNITS.len() {
        v /= 1024.0;
        k += 1;
    }
    if k == 0 {
        format!("{v:.0} {}", UNITS[0])
    } else if v.is_finite() {
        format!("{v:.1} {}", UNITS[k])
    } else {
        "more than 1e19 B".to_string()
    }
}

/// Refuses `what` when its estimated memory `bytes` exceeds what this process
/// may use ([`memory_bytes`]), with [`Status::OutOfMemory`] and a message
/// giving both figures. `bytes` is a float so an estimate cannot overflow.
pub fn check_memory(what: &str, bytes: f64) -> Result<()> {
    check_memory_against(what, bytes, memory_bytes())
}

/// [`check_memory`] against a given limit (`None`: no limit known).
pub fn check_memory_against(what: &str, bytes: f64, limit: Option<u64>) -> Result<()> {
    let too_big = !bytes.is_finite() || limit.is_some_and(|l| bytes > l as f64);
    if too_big {
        let have = limit.map_or("an unknown amount".into(), |l| human_bytes(l as f64));
        return Err(DsmError::new(
            Status::OutOfMemory,
            format!(
                "{what} would need about {} of memory; this machine allows {have}",
                human_bytes(bytes)
            ),
        ));
    }
    Ok(())
}

/// Cores this process may run on (at least 1).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |c| c.get())
}

/// The thread count to use for a request of `requested` threads (`0` = all
/// cores), and a warning when it was clamped to [`cores`]: threads beyond the
/// cores only add scheduling cost, and very many would be spawned until the OS
/// refuses. Results depend on the count used, which the caller can report.
pub fn thread_count(requested: usize) -> (usize, Option<String>) {
    let c = cores();
    match requested {
        0 => (c, None),
        n if n > c => (
            c,
            Some(format!(
                "{n} threads requested, but this machine has {c} cores; using {c}"
            )),
        ),
        n => (n, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Prefixes: short text is echoed whole; long text is cut at
    /// [`ECHO_CHARS`] characters (not bytes: a multi-byte character is not split).
    #[test]
    fn echo_cuts_long_values() {
        assert_eq!(echo("abc"), "abc");
        let long = "é".repeat(10_000);
        let e = echo(&long);
        assert!(e.starts_with(&"é".repeat(ECHO_CHARS)));
        assert!(e.ends_with(&format!("({} more characters)", 10_000 - ECHO_CHARS)));
        assert!(e.len() < 300);
    }

    /// The two `/proc` formats, as the Linux kernel prints them.
    #[test]
    fn proc_files_are_parsed() {
        let meminfo = "MemTotal:       24592248 kB\nMemFree:        20000000 kB\n";
        assert_eq!(parse_meminfo_total(meminfo), Some(24592248 * 1024));
        let limits = "Limit                     Soft Limit           Hard Limit           Units     \n\
                      Max cpu time              unlimited            unlimited            seconds   \n\
                      Max address space         4096000000           unlimited            bytes     \n";
        assert_eq!(parse_address_space_limit(limits), Some(4_096_000_000));
        let unlimited = limits.replace("4096000000", "unlimited ");
        assert_eq!(parse_address_space_limit(&unlimited), None);
    }

    /// A request over the limit is refused with both sizes in the message;
    /// one under it, or with no known limit, passes; NaN never passes.
    #[test]
    fn memory_check_names_both_sizes() {
        let e = check_memory_against("a band", 3.0 * 1024f64.powi(3), Some(1 << 30)).unwrap_err();
        assert_eq!(e.status, Status::OutOfMemory);
        assert_eq!(
            e.message,
            "a band would need about 3.0 GiB of memory; this machine allows 1.0 GiB"
        );
        assert!(check_memory_against("x", 1e6, Some(1 << 30)).is_ok());
        assert!(check_memory_against("x", 1e30, None).is_ok());
        assert!(check_memory_against("x", f64::NAN, None).is_err());
    }

    /// More threads than cores are clamped with a warning; 0 means all cores.
    #[test]
    fn threads_are_clamped_to_the_cores() {
        let c = cores();
        assert_eq!(thread_count(0), (c, None));
        assert_eq!(thread_count(1), (1, None));
        let (n, w) = thread_count(99_999_999);
        assert_eq!(n, c);
        assert!(w.unwrap().starts_with("99999999 threads requested"));
    }
}
