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
    /// An internal error (a Rust panic caught at the C boundary). Please report it.
    Internal = 99,
}

impl Status {
    /// The numeric code as it crosses the C ABI.
    pub fn code(self) -> i32 {
        self as i32
    }
}

/// An error with a stable [`Status`] and a message naming the offending input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DsmError {
    /// Stable category of the failure.
    pub status: Status,
    /// Message naming the argument and the offending entry (1-based where the caller is 1-based).
    pub message: String,
}

impl DsmError {
    /// Builds an error from a status and a message.
    pub fn new(status: Status, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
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

impl std::error::Error for DsmError {}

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
