//! The per-thread last-error message and status names.

use std::cell::RefCell;
use std::ffi::c_char;

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

/// Records `msg` as this thread's last error.
pub(crate) fn set_last_error(msg: &str) {
    LAST_ERROR.with(|e| {
        let mut e = e.borrow_mut();
        e.clear();
        // A C string cannot hold NUL bytes; none of our messages has one, but be safe.
        e.extend(msg.chars().map(|c| if c == '\0' { '?' } else { c }));
    });
}

/// Clears this thread's last error (after a successful call).
pub(crate) fn clear_last_error() {
    LAST_ERROR.with(|e| e.borrow_mut().clear());
}

/// This thread's last error message (empty after a successful call).
pub(crate) fn last_error_string() -> String {
    LAST_ERROR.with(|e| e.borrow().clone())
}

/// Copies this thread's last error message into `buf` (`len` bytes, NUL-terminated,
/// truncated to `len - 1` bytes if needed; nothing is written when `buf` is NULL or
/// `len == 0`). Returns the full message length in bytes without the NUL, like
/// `snprintf`, so a caller can size its buffer (`len = returned + 1`). The message
/// belongs to the most recent failed `dsm_*` call on this thread; it is empty after
/// a successful call. Never fails.
///
/// # Safety
/// `buf` must be NULL or valid for writes of `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn dsm_last_error_message(buf: *mut c_char, len: usize) -> usize {
    let msg = super::quietly(last_error_string).unwrap_or_default();
    let bytes = msg.as_bytes();
    if !buf.is_null() && len > 0 {
        let n = bytes.len().min(len - 1);
        // SAFETY: the caller guarantees `buf` holds `len` writable bytes and
        // `n + 1 <= len`; the source is our own string, not overlapping `buf`.
        unsafe {
            std::ptr::copy_nonoverlapping(bytes.as_ptr(), buf as *mut u8, n);
            *buf.add(n) = 0;
        }
    }
    bytes.len()
}

/// A static, NUL-terminated name for a status code (e.g. `"DSM_SHAPE_MISMATCH"`),
/// `"DSM_UNKNOWN_STATUS"` for a number that is not a status. Never NULL, never freed.
#[no_mangle]
pub extern "C" fn dsm_status_name(status: i32) -> *const c_char {
    let s: &'static [u8] = match status {
        0 => b"DSM_OK\0",
        1 => b"DSM_INVALID_ARGUMENT\0",
        2 => b"DSM_SHAPE_MISMATCH\0",
        3 => b"DSM_NON_FINITE\0",
        4 => b"DSM_NOT_INITIALIZED\0",
        5 => b"DSM_NULL_POINTER\0",
        6 => b"DSM_NUMERICAL_FAILURE\0",
        7 => b"DSM_BUFFER_TOO_SMALL\0",
        8 => b"DSM_OUT_OF_MEMORY\0",
        9 => b"DSM_IO\0",
        99 => b"DSM_INTERNAL\0",
        _ => b"DSM_UNKNOWN_STATUS\0",
    };
    s.as_ptr() as *const c_char
}
