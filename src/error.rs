//! Errors returned by model construction and evaluation.
//!
//! Every error carries a stable numeric [`Status`] (the same numbers cross the
//! C ABI and are never reused) and a human-readable message that names the
//! offending argument and entry.

use std::fmt;

/// Stable status codes shared by the Rust API, the C ABI and the Fortran module.
///
/// The numbers are part of the public contract: they are never reused or renumbered.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// Success.
    Ok = 0,
    /// An argument has an invalid value (out-of-range id, wrong count, non-positive size).
    InvalidArgument = 1,
    /// An argument array has the wrong shape (length or number of columns).
    ShapeMismatch = 2,
    /// A parameter or coordinate is NaN or infinite.
    NonFinite = 3,
    /// A call that needs a model was made before one was initialised.
    NotInitialized = 4,
    /// A required pointer argument was NULL.
    NullPointer = 5,
    /// A numerical method failed (e.g. a factorisation hit a non-positive pivot).
    NumericalFailure = 6,
    /// The requested output would not fit (e.g. a message buffer that is too short).
    BufferTooSmall = 7,
    /// A buffer the input needs could not be allocated (the sizes were valid,
    /// the memory is not there); nothing was changed.
    OutOfMemory = 8,
    /// Reading or writing a file failed (the message names the path;
    /// [`DsmError::io_cause`] keeps the operating system's error).
    Io = 9,
    /// An internal error (a Rust panic caught at the C boundary). Please report it.
    Internal = 99,
}

impl Status {
    /// The numeric code as it crosses the C ABI.
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// An error with a stable [`Status`] and a message naming the offending
/// input; a file-system failure also keeps its [`std::io::Error`]
/// ([`DsmError::io_cause`], and [`std::error::Error::source`]).
#[derive(Clone, Debug)]
pub struct DsmError {
    /// Stable category of the failure.
    pub status: Status,
    /// Message naming the argument and the offending entry (1-based where the caller is 1-based).
    pub message: String,
    /// The operating system's error behind a [`Status::Io`] failure.
    cause: Option<std::sync::Arc<std::io::Error>>,
}

/// Two errors are equal when their status and message are (the kept
/// `io::Error` is not comparable; its text is in the message).
impl PartialEq for DsmError {
    fn eq(&self, other: &Self) -> bool {
        self.status == other.status && self.message == other.message
    }
}

impl Eq for DsmError {}

impl DsmError {
    /// Builds an error from a status and a message.
    pub fn new(status: Status, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
            cause: None,
        }
    }
    /// A [`Status::Io`] error: `cannot {action} {path}: {cause}`, keeping `cause`.
    pub fn io(action: &str, path: &std::path::Path, cause: std::io::Error) -> Self {
        Self {
            status: Status::Io,
            message: format!("cannot {action} {}: {cause}", path.display()),
            cause: Some(std::sync::Arc::new(cause)),
        }
    }
    /// The same error with `prefix: ` before its message (status and cause kept).
    pub fn prefixed(mut self, prefix: impl fmt::Display) -> Self {
        self.message = format!("{prefix}: {}", self.message);
        self
    }
    /// The operating system's error behind a [`Status::Io`] failure.
    pub fn io_cause(&self) -> Option<&std::io::Error> {
        self.cause.as_deref()
    }
    /// Shorthand for [`Status::InvalidArgument`].
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::new(Status::InvalidArgument, message)
    }
    /// Shorthand for [`Status::ShapeMismatch`].
    pub fn shape(message: impl Into<String>) -> Self {
        Self::new(Status::ShapeMismatch, message)
    }
    /// Shorthand for [`Status::NonFinite`].
    pub fn non_finite(message: impl Into<String>) -> Self {
        Self::new(Status::NonFinite, message)
    }
}

impl fmt::Display for DsmError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for DsmError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.cause
            .as_deref()
            .map(|e| e as &(dyn std::error::Error + 'static))
    }
}

/// A vector of `n` copies of `value`, or a [`Status::OutOfMemory`] error naming
/// `what` when the allocation fails (instead of aborting the process).
pub fn try_vec<T: Clone>(what: &str, n: usize, value: T) -> Result<Vec<T>> {
    let mut v = Vec::new();
    reserve(&mut v, what, n)?;
    v.resize(n, value);
    Ok(v)
}

/// A copy of `values`, or a [`Status::OutOfMemory`] error naming `what`.
pub fn try_copy<T: Clone>(what: &str, values: &[T]) -> Result<Vec<T>> {
    let mut v = Vec::new();
    reserve(&mut v, what, values.len())?;
    v.extend_from_slice(values);
    Ok(v)
}

/// Reserves room for `additional` more entries in `v`, or fails with
/// [`Status::OutOfMemory`] naming `what` and the size in bytes.
pub fn reserve<T>(v: &mut Vec<T>, what: &str, additional: usize) -> Result<()> {
    v.try_reserve(additional).map_err(|_| {
        let bytes = (additional as u128) * (std::mem::size_of::<T>() as u128);
        DsmError::new(
            Status::OutOfMemory,
            format!("cannot allocate {what}: {additional} entries ({bytes} bytes)"),
        )
    })
}

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, DsmError>;

/// The member of `all` whose `name` is `s`, for `FromStr` of a model
/// choice; otherwise an `InvalidArgument` error "the `what` must be a, b or
/// c (got "s")" listing the names of `all` in order.
pub fn parse_name<T: Copy>(
    all: &[T],
    name: fn(T) -> &'static str,
    what: &str,
    s: &str,
) -> Result<T> {
    if let Some(&t) = all.iter().find(|&&t| name(t) == s) {
        return Ok(t);
    }
    let names: Vec<&str> = all.iter().map(|&t| name(t)).collect();
    let list = match names.split_last() {
        Some((last, [])) => last.to_string(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    };
    Err(DsmError::invalid(format!(
        "the {what} must be {list} (got {s:?})"
    )))
}

/// Checks that every entry of `values` is finite; the error names `what` and the 1-based index.
pub fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(DsmError::non_finite(format!(
            "{what}({}) = {} is not finite",
            i + 1,
            values[i]
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file-system failure keeps its `io::Error` (kind and `source()`),
    /// through a prefix too; equality ignores the cause.
    #[test]
    fn io_errors_keep_their_cause() {
        let path = std::env::temp_dir().join(format!("dsm_no_such_file_{}", std::process::id()));
        let e = crate::io::read_text(&path).unwrap_err();
        assert_eq!(e.status, Status::Io);
        assert_eq!(e.status.code(), 9);
        assert!(e
            .message
            .starts_with(&format!("cannot read {}", path.display())));
        assert_eq!(
            e.io_cause().map(std::io::Error::kind),
            Some(std::io::ErrorKind::NotFound)
        );
        assert!(std::error::Error::source(&e).is_some());
        let p = e.clone().prefixed("scene");
        assert!(p.message.starts_with("scene: cannot read"));
        assert_eq!(
            p.io_cause().map(std::io::Error::kind),
            e.io_cause().map(std::io::Error::kind)
        );
        assert_eq!(e, DsmError::new(Status::Io, e.message.clone()));
        assert!(DsmError::invalid("x").io_cause().is_none());
        assert!(std::error::Error::source(&DsmError::invalid("x")).is_none());
    }
}
