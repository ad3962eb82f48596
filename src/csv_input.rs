//! The one CSV reader of every CSV input (`impactless compare`'s walk CSV, `impactless
//! dynamics --states`), on the `csv` crate (RFC 4180), with one error convention (README
//! "Input files"):
//!
//! - `FILE:LINE:COLUMN: message` for a field at fault, LINE the physical line (from 1) of its
//!   record (where it ends, for a quoted field over several lines), COLUMN the field's number
//!   in the record (from 1, the CSV column);
//! - `FILE:LINE: message` for a record or a line as a whole (its number of fields, its
//!   length, an empty file).
//!
//! A UTF-8 byte-order mark before the first record and CRLF line ends are accepted; a field
//! that is not UTF-8 is named by line and column; blank lines (empty, or only spaces) are
//! skipped; every field is trimmed of surrounding white space. The file is read a record at a
//! time and a record is bounded while reading ([`MAX_RECORD_BYTES`]), so memory does not
//! grow with the file, whatever it is (a pipe, a FIFO, `/dev/zero`).

use crate::failure::BadInput;
use std::collections::VecDeque;
use std::fmt;
use std::io::{self, Read};

/// Longest record of a CSV read (a resource limit, applied while reading): a row of the walk
/// at the largest precision, 42 fields of ⌈65536·log10 2⌉ + 1 digits, is about 830 kB.
pub const MAX_RECORD_BYTES: usize = 4 << 20;

/// The UTF-8 byte-order mark.
const BOM: &[u8] = b"\xef\xbb\xbf";

/// The csv reader's buffer; also how far the byte count of a record may run ahead of the
/// record (the reader reads a buffer ahead).
const BUFFER: usize = 1 << 16;

/// The marker of the error [`Bounded`] returns for a record over [`MAX_RECORD_BYTES`].
#[derive(Debug)]
struct TooLong;

impl fmt::Display for TooLong {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "record longer than {MAX_RECORD_BYTES} bytes")
    }
}

impl std::error::Error for TooLong {}

/// A reader that refuses to deliver more than [`MAX_RECORD_BYTES`] + [`BUFFER`] bytes
/// since the count was last reset (at the start of each record): what bounds the memory of a
/// record that never ends. It also keeps the offsets of the line ends it delivered that the
/// csv reader may not have consumed yet, to number lines (the csv crate's own line of a
/// record is that of the end of the previous one, before a CRLF's LF and blank lines).
struct Bounded<R> {
    inner: R,
    since_record: usize,
    /// Bytes delivered.
    delivered: u64,
    /// Line ends before the first of `newlines`.
    passed: u64,
    /// Offsets of the line ends delivered and not yet passed by [`Self::line_of`].
    newlines: VecDeque<u64>,
}

impl<R> Bounded<R> {
    /// The line (from 1) of the byte at `offset`; offsets asked must not decrease.
    fn line_of(&mut self, offset: u64) -> u64 {
        while self.newlines.front().is_some_and(|&n| n < offset) {
            self.newlines.pop_front();
            self.passed += 1;
        }
        1 + self.passed
    }

    /// The line where the next byte after `offset`'s line end starts, when the byte at
    /// `offset` is a line end; otherwise [`Self::line_of`].
    fn line_after(&mut self, offset: u64) -> u64 {
        let line = self.line_of(offset);
        line + u64::from(self.newlines.front() == Some(&offset))
    }
}

impl<R: Read> Read for Bounded<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        if self.since_record > MAX_RECORD_BYTES + BUFFER {
            return Err(io::Error::other(TooLong));
        }
        let n = self.inner.read(buf)?;
        for (i, _) in buf[..n].iter().enumerate().filter(|(_, &b)| b == b'\n') {
            self.newlines.push_back(self.delivered + i as u64);
        }
        self.delivered += n as u64;
        self.since_record += n;
        Ok(n)
    }
}

/// A CSV read record by record (module documentation).
pub struct CsvInput<R: Read> {
    reader: csv::Reader<Bounded<R>>,
    path: String,
    record: csv::ByteRecord,
    /// The line where the last record read starts.
    line: u64,
    /// No record has been read yet.
    first: bool,
    /// The record last read is the first and starts with a byte-order mark.
    bom: bool,
}

impl<R: Read> CsvInput<R> {
    /// Reads the CSV from `reader`; `path` names the file in messages.
    pub fn new(reader: R, path: &str) -> Self {
        let reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .buffer_capacity(BUFFER)
            .from_reader(Bounded {
                inner: reader,
                since_record: 0,
                delivered: 0,
                passed: 0,
                newlines: VecDeque::new(),
            });
        CsvInput {
            reader,
            path: path.to_string(),
            record: csv::ByteRecord::new(),
            line: 0,
            first: true,
            bom: false,
        }
    }

    /// The file's name as messages give it.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The line where the last record read starts (0 before the first).
    pub fn line(&self) -> u64 {
        self.line
    }

    /// The error `FILE:LINE: message` (`line` as [`Self::line`]).
    pub fn error_at(&self, line: u64, message: impl fmt::Display) -> BadInput {
        BadInput(format!("{}:{line}: {message}", self.path))
    }

    /// The error `FILE:LINE:COLUMN: message` of field `column` (from 1) on `line`.
    pub fn field_error(&self, line: u64, column: usize, message: impl fmt::Display) -> BadInput {
        BadInput(format!("{}:{line}:{column}: {message}", self.path))
    }

    /// Reads the next record that is not blank and checks that its fields are UTF-8 text;
    /// `false` at the end of the file. Its fields are then [`Self::fields`], its line
    /// [`Self::line`].
    pub fn next_record(&mut self) -> Result<bool, BadInput> {
        loop {
            let start = self.reader.position().byte();
            self.reader.get_mut().since_record = 0;
            let read = self.reader.read_byte_record(&mut self.record);
            let more = match read {
                Ok(more) => more,
                Err(e) => {
                    let line = self.reader.get_mut().line_after(start);
                    return Err(self.read_error(line, e));
                }
            };
            if !more {
                return Ok(false);
            }
            // The record's last byte (or its line end) is the one before the reader's
            // position: its line is the record's (every CSV the crate writes has one line a
            // record).
            let end = self.reader.position().byte();
            self.line = self.reader.get_mut().line_of(end.saturating_sub(1));
            if (end - start) as usize > MAX_RECORD_BYTES {
                return Err(self.too_long(self.line));
            }
            // A byte-order mark (spreadsheets write one): not part of the first column.
            self.bom = std::mem::replace(&mut self.first, false)
                && self.record.get(0).is_some_and(|f| f.starts_with(BOM));
            let blank = self.record.len() == 1 && self.field_bytes(0).trim_ascii().is_empty();
            if !blank {
                break;
            }
        }
        for i in 0..self.record.len() {
            if let Err(e) = std::str::from_utf8(self.field_bytes(i)) {
                return Err(self.field_error(
                    self.line,
                    i + 1,
                    format!("not UTF-8 text (byte {} of the field)", e.valid_up_to() + 1),
                ));
            }
        }
        Ok(true)
    }

    /// Field `i` of the record as read, without the byte-order mark.
    fn field_bytes(&self, i: usize) -> &[u8] {
        let f = &self.record[i];
        if i == 0 && self.bom {
            &f[BOM.len()..]
        } else {
            f
        }
    }

    /// The fields of the record last read (checked UTF-8 by [`Self::next_record`]), trimmed.
    pub fn fields(&self) -> Vec<&str> {
        (0..self.record.len())
            .map(|i| {
                std::str::from_utf8(self.field_bytes(i))
                    .expect("checked by next_record")
                    .trim()
            })
            .collect()
    }

    fn too_long(&self, line: u64) -> BadInput {
        self.error_at(
            line,
            format!(
                "the line is longer than {MAX_RECORD_BYTES} bytes \
                 (a row of `impactless walk` at 65536 bits has about 830 000)"
            ),
        )
    }

    fn read_error(&self, line: u64, e: csv::Error) -> BadInput {
        if let csv::ErrorKind::Io(io) = e.kind() {
            if io.get_ref().is_some_and(|inner| inner.is::<TooLong>()) {
                return self.too_long(line);
            }
            return BadInput(format!("cannot read `{}`: {io}", self.path));
        }
        BadInput(format!("cannot read `{}`: {e}", self.path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(text: &[u8]) -> Result<Vec<(u64, Vec<String>)>, BadInput> {
        let mut csv = CsvInput::new(text, "f.csv");
        let mut out = Vec::new();
        while csv.next_record()? {
            let r: Vec<String> = csv.fields().into_iter().map(String::from).collect();
            out.push((csv.line(), r));
        }
        Ok(out)
    }

    #[test]
    fn bom_crlf_blank_lines_and_spaces_are_accepted_and_lines_counted() {
        let rows = all(b"\xef\xbb\xbfa, b\r\n\r\n  \r\n1 ,2\r\n").unwrap();
        assert_eq!(
            rows,
            vec![
                (1, vec!["a".to_string(), "b".to_string()]),
                (4, vec!["1".to_string(), "2".to_string()])
            ]
        );
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let e = all(b"a,b\n1,\xff\n").unwrap_err();
        assert_eq!(e.0, "f.csv:2:2: not UTF-8 text (byte 1 of the field)");
        // CRLF and a blank line before it: still the line the bad field is on.
        let e = all(b"a,b\r\n\r\n1,\xff\r\n").unwrap_err();
        assert_eq!(e.0, "f.csv:3:2: not UTF-8 text (byte 1 of the field)");
        // A too-long line after a CRLF line: its own number.
        let mut long = b"a,b\r\n".to_vec();
        long.extend(vec![b'7'; 3 * MAX_RECORD_BYTES]);
        let e = all(&long).unwrap_err();
        assert!(e.0.starts_with("f.csv:2: the line is longer than"), "{e}");
        // One byte over the limit, and exactly at it (the record without its line end).
        let over = vec![b'1'; MAX_RECORD_BYTES + 1];
        let e = all(&over).unwrap_err();
        assert!(e.0.starts_with("f.csv:1: the line is longer than"), "{e}");
        let mut at = vec![b'1'; MAX_RECORD_BYTES - 1];
        at.push(b'\n');
        assert_eq!(all(&at).unwrap().len(), 1);
        // A record that never ends is stopped while reading (memory stays bounded).
        let e = all(&vec![b'0'; 3 * MAX_RECORD_BYTES]).unwrap_err();
        assert!(e.0.starts_with("f.csv:1: the line is longer than"), "{e}");
    }
}
