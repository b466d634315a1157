//! The edge between C and Rust: the panic boundary every entry point runs behind (after
//! rustls-ffi's `ffi_panic_boundary!`), pointer reads that never form a Rust reference to C
//! memory, and the error-message buffer.

use std::ffi::{c_char, c_int};
use std::fmt;
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::status::{RPS3_ERR_INTERNAL, RPS3_ERR_NULL_POINTER};

/// Runs `body`, turning a panic into `RPS3_ERR_INTERNAL`: a panic must never unwind into C
/// (undefined behaviour) or abort the host process (a PLC runtime, a simulation tool).
///
/// `AssertUnwindSafe` is sound here: after a panic nothing observes the closure's state
/// again, and the library has no shared mutable state that could be left half-updated.
pub(crate) fn guard(body: impl FnOnce() -> Result<(), c_int>) -> c_int {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => crate::status::RPS3_OK,
        Ok(Err(status)) => status,
        Err(_) => RPS3_ERR_INTERNAL,
    }
}

/// The panic boundary of the functions that return a static string: a panic returns a
/// static description of the internal error, never NULL.
pub(crate) fn guard_str(body: impl FnOnce() -> *const c_char) -> *const c_char {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|_| INTERNAL_ERROR_TEXT.as_ptr().cast())
}

const INTERNAL_ERROR_TEXT: &str = "internal error in librps3 (a bug; please report it)\0";

/// Copies `N` values from C memory.
///
/// Reading by value (instead of borrowing a `&[f64; N]`) means that inputs and outputs may
/// alias, as C callers expect of `f(x, x)`, without creating overlapping Rust references.
///
/// # Safety
/// `ptr` is NULL or points to `N` readable, aligned doubles.
pub(crate) unsafe fn read<const N: usize>(ptr: *const f64) -> Result<[f64; N], c_int> {
    if ptr.is_null() {
        return Err(RPS3_ERR_NULL_POINTER);
    }
    // SAFETY: non-null, and the caller guarantees N readable aligned doubles.
    Ok(unsafe { ptr.cast::<[f64; N]>().read() })
}

/// Copies a plain struct of doubles from C memory (any bit pattern is a valid value).
///
/// # Safety
/// `ptr` is NULL or points to a readable, aligned `T`.
pub(crate) unsafe fn read_struct<T: Copy>(ptr: *const T) -> Result<T, c_int> {
    if ptr.is_null() {
        return Err(RPS3_ERR_NULL_POINTER);
    }
    // SAFETY: non-null, and the caller guarantees a readable aligned T.
    Ok(unsafe { ptr.read() })
}

/// Fails with `RPS3_ERR_NULL_POINTER` if an output pointer is NULL; checked before any work
/// so that a call with a NULL output never half-writes the others.
pub(crate) fn non_null<T>(ptr: *mut T) -> Result<*mut T, c_int> {
    if ptr.is_null() {
        Err(RPS3_ERR_NULL_POINTER)
    } else {
        Ok(ptr)
    }
}

/// Writes `msg` into the caller's buffer `err` of `err_len` bytes, always NUL-terminated:
/// at most `err_len - 1` bytes of text, cut at a UTF-8 character boundary. A NULL buffer or
/// `err_len == 0` writes nothing (the message is optional for the caller).
///
/// # Safety
/// `err` is NULL or points to `err_len` writable bytes.
///
/// Returns the length of the whole message in bytes (without the NUL), as snprintf does:
/// a buffer of at least that plus one byte holds it uncut.
pub(crate) unsafe fn write_message(err: *mut c_char, err_len: usize, msg: &str) -> usize {
    // SAFETY: passed on from the caller.
    let mut w = unsafe { MessageWriter::new(err, err_len) };
    // Writing into the buffer never fails (it truncates).
    let _ = fmt::Write::write_str(&mut w, msg);
    w.finish()
}

/// Formats a message straight into the caller's buffer (no heap, no intermediate copy), with
/// the truncation of [`write_message`]: once a piece does not fit, it is cut at a character
/// boundary and everything after it is dropped, so the text is always a prefix of the whole
/// message. [`finish`](Self::finish) writes the terminating NUL.
pub(crate) struct MessageWriter {
    buf: *mut u8,
    /// Bytes of text that fit (err_len - 1), 0 without a buffer.
    cap: usize,
    len: usize,
    full: bool,
    present: bool,
    /// Bytes of the whole message, written or not (snprintf's return value).
    total: usize,
}

impl MessageWriter {
    /// # Safety
    /// `err` is NULL or points to `err_len` writable bytes, which stay valid and are not
    /// accessed otherwise while the writer lives.
    pub(crate) unsafe fn new(err: *mut c_char, err_len: usize) -> MessageWriter {
        let present = !err.is_null() && err_len > 0;
        MessageWriter {
            buf: err.cast(),
            cap: if present { err_len - 1 } else { 0 },
            len: 0,
            full: false,
            present,
            total: 0,
        }
    }

    /// Starts the message again from the beginning (for a message that replaces another).
    pub(crate) fn clear(&mut self) {
        self.len = 0;
        self.full = false;
        self.total = 0;
    }

    /// Terminates the text with NUL (nothing without a buffer); returns the length of the
    /// whole message in bytes, without the NUL, whether or not it fitted.
    pub(crate) fn finish(self) -> usize {
        if self.present {
            // SAFETY: len <= cap = err_len - 1, so byte len lies inside the buffer.
            unsafe { *self.buf.add(self.len) = 0 };
        }
        self.total
    }
}

impl fmt::Write for MessageWriter {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.total = self.total.saturating_add(s.len());
        if self.full {
            return Ok(());
        }
        let room = self.cap - self.len;
        let mut n = s.len();
        if n > room {
            self.full = true;
            n = room;
            while !s.is_char_boundary(n) {
                n -= 1;
            }
        }
        if n > 0 {
            // SAFETY: len + n <= cap bytes lie inside the caller's buffer; the source is a
            // live &str, which cannot overlap a buffer the caller handed us for writing.
            unsafe { std::ptr::copy_nonoverlapping(s.as_ptr(), self.buf.add(self.len), n) };
            self.len += n;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_the_internal_error_code() {
        let status = guard(|| panic!("deliberate test panic"));
        assert_eq!(status, RPS3_ERR_INTERNAL);
        assert_eq!(guard(|| Err(42)), 42);
        assert_eq!(guard(|| Ok(())), crate::status::RPS3_OK);
        let text = guard_str(|| panic!("deliberate test panic"));
        assert_eq!(text, INTERNAL_ERROR_TEXT.as_ptr().cast());
    }

    fn written(err_len: usize, msg: &str) -> Vec<u8> {
        let mut buf = vec![0xAAu8; err_len + 4];
        unsafe { write_message(buf.as_mut_ptr().cast(), err_len, msg) };
        // Nothing past err_len is touched.
        assert!(
            buf[err_len..].iter().all(|&b| b == 0xAA),
            "wrote past err_len"
        );
        buf.truncate(err_len);
        buf
    }

    #[test]
    fn messages_are_truncated_and_terminated() {
        assert_eq!(written(0, "abc"), b"");
        assert_eq!(written(1, "abc"), b"\0");
        assert_eq!(written(3, "abc"), b"ab\0");
        assert_eq!(&written(8, "abc")[..4], b"abc\0");
        // "é" is two bytes: a cut inside it backs off to the boundary before it.
        assert_eq!(&written(3, "aé")[..2], b"a\0");
        unsafe { write_message(std::ptr::null_mut(), 10, "ignored") };
    }

    fn formatted(err_len: usize, f: impl FnOnce(&mut MessageWriter)) -> Vec<u8> {
        let mut buf = vec![0xAAu8; err_len + 4];
        let mut w = unsafe { MessageWriter::new(buf.as_mut_ptr().cast(), err_len) };
        f(&mut w);
        w.finish();
        assert!(
            buf[err_len..].iter().all(|&b| b == 0xAA),
            "wrote past err_len"
        );
        buf.truncate(err_len);
        buf
    }

    #[test]
    fn formatted_messages_are_prefixes_cut_at_characters() {
        use std::fmt::Write;
        let tail = String::from("xyz");
        let msg =
            |w: &mut MessageWriter| write!(w, "leg {} length {} m é{}", 2, 0.027, tail).unwrap();
        let whole = "leg 2 length 0.027 m éxyz";
        assert_eq!(
            &formatted(64, msg)[..whole.len() + 1],
            format!("{whole}\0").as_bytes()
        );
        for len in 1..whole.len() + 2 {
            let got = formatted(len, msg);
            let end = got.iter().position(|&b| b == 0).expect("terminated");
            let text = std::str::from_utf8(&got[..end]).expect("UTF-8");
            let want = (len - 1).min(whole.len());
            assert!(whole.starts_with(text), "{text:?}");
            assert!(
                text.len() == want || (text.len() + 1 == want && !whole.is_char_boundary(want)),
                "err_len {len}: {text:?}"
            );
        }
        // A piece that does not fit drops everything after it, even what would fit.
        let two = |w: &mut MessageWriter| {
            w.write_str("abcdef").unwrap();
            w.write_str("g").unwrap();
        };
        assert_eq!(formatted(5, two), b"abcd\0");
        // clear() starts again.
        let again = |w: &mut MessageWriter| {
            w.write_str("first").unwrap();
            w.clear();
            w.write_str("2nd").unwrap();
        };
        assert_eq!(&formatted(16, again)[..4], b"2nd\0");
        assert_eq!(formatted(0, msg), b"");
        // The whole length is returned whatever the buffer, as snprintf does.
        for len in [0, 1, 5, 64] {
            let mut buf = vec![0u8; len.max(1)];
            let mut w = unsafe { MessageWriter::new(buf.as_mut_ptr().cast(), len) };
            msg(&mut w);
            assert_eq!(w.finish(), whole.len(), "err_len {len}");
        }
        assert_eq!(unsafe { write_message(std::ptr::null_mut(), 0, "abc") }, 3);
        let mut w = unsafe { MessageWriter::new(std::ptr::null_mut(), 10) };
        write!(w, "ignored {}", 1).unwrap();
        w.finish();
    }
}
