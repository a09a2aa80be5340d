//! A reader that refuses a line longer than [`MAX_LINE_BYTES`]: a CSV line is at most a few hundred bytes, so a
//! longer one is binary data or a file that is not a recording, and buffering it whole could take any amount of
//! memory (one 50 MB "line" took 395 MB). The error names the line.
use std::io::{Error, ErrorKind, Read, Result};

/// The error a line over the limit gives, inside the `io::Error` (the CSV reader turns it into a place in the
/// file: `file:line`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineTooLong {
    /// The 1-based line.
    pub line: u64,
}

impl LineTooLong {
    /// What is wrong, without the place.
    pub fn message(&self) -> String {
        format!(
            "the line is longer than {} MiB: not a CSV recording (binary data, or a file without line breaks?)",
            MAX_LINE_BYTES >> 20
        )
    }
}

impl std::fmt::Display for LineTooLong {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.message())
    }
}

impl std::error::Error for LineTooLong {}

/// The longest line read, bytes (1 MiB).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// `inner`, with every line at most [`MAX_LINE_BYTES`] long.
pub struct LineLimit<R> {
    inner: R,
    /// Bytes since the last newline, and the 1-based line they belong to.
    run: usize,
    line: u64,
}

impl<R: Read> LineLimit<R> {
    /// Read `inner` through the limit.
    pub fn new(inner: R) -> Self {
        Self {
            inner,
            run: 0,
            line: 1,
        }
    }
}

impl<R: Read> Read for LineLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize> {
        let n = self.inner.read(buf)?;
        let got = &buf[..n];
        // Whole-buffer passes (the count vectorises), so the reader's hot path stays fast.
        let Some(first) = got.iter().position(|&b| b == b'\n') else {
            self.run += n;
            return self.check(self.run, self.line).map(|_| n);
        };
        self.check(self.run + first, self.line)?;
        let last = got.iter().rposition(|&b| b == b'\n').expect("one newline");
        // A line wholly inside the buffer is shorter than the buffer: only a huge buffer needs a look.
        if n > MAX_LINE_BYTES {
            let mut line = self.line;
            for part in got[first + 1..last].split(|&b| b == b'\n') {
                line += 1;
                self.check(part.len(), line)?;
            }
        }
        self.line += got.iter().filter(|&&b| b == b'\n').count() as u64;
        self.run = n - last - 1;
        self.check(self.run, self.line).map(|_| n)
    }
}

impl<R> LineLimit<R> {
    /// An error naming `line` when `run` bytes of it are more than the limit.
    fn check(&self, run: usize, line: u64) -> Result<()> {
        if run <= MAX_LINE_BYTES {
            return Ok(());
        }
        Err(Error::new(ErrorKind::InvalidData, LineTooLong { line }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_over_the_limit_is_an_error_naming_it() {
        let mut text = b"a,b\n1,2\n".to_vec();
        text.extend(std::iter::repeat_n(b'x', MAX_LINE_BYTES + 1));
        let mut out = Vec::new();
        let e = LineLimit::new(&text[..]).read_to_end(&mut out).unwrap_err();
        assert!(
            e.to_string()
                .contains("line 3: the line is longer than 1 MiB"),
            "{e}"
        );
        // The same in one read of a buffer larger than the limit.
        let mut mid = b"a,b\n".to_vec();
        mid.extend(std::iter::repeat_n(b'y', MAX_LINE_BYTES + 5));
        mid.extend(b"\n1,2\n");
        let mut big = vec![0u8; mid.len() + 10];
        let e = LineLimit::new(&mid[..]).read(&mut big).unwrap_err();
        assert!(e.to_string().contains("line 2: the line is longer"), "{e}");
        let ok = b"a,b\n1,2\n3,4";
        let mut out = Vec::new();
        LineLimit::new(&ok[..]).read_to_end(&mut out).unwrap();
        assert_eq!(out, ok);
    }
}
