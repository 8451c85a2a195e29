//! The protocol's framing on a byte stream: header lines (`Content-Length: N`, optionally
//! `Content-Type`), a blank line, then a body of exactly N bytes.
//!
//! Nothing from the stream is trusted. A header block the reader cannot use (no or an unreadable
//! `Content-Length`, a line that is not a header, lines too long or too many, a body declared
//! larger than [`MAX_BODY`]) is reported as [`Frame::Skipped`] and the reader resynchronises:
//! it discards bytes up to the next `Content-Length:`, without storing them, so a message that
//! lies about its length costs nothing but itself. The string cannot occur by accident inside
//! a JSON body followed by a real line break (JSON strings escape line breaks), so the next
//! well-formed frame is found again.

use std::io::{self, BufRead, Read as _};

/// The largest body accepted: 64 MiB, the largest model file `emtm check` reads, as text.
pub const MAX_BODY: u64 = 64 * 1024 * 1024;

/// Longer header lines are not headers.
const MAX_HEADER_LINE: usize = 4096;

/// More header lines than this in one frame are not a header block.
const MAX_HEADER_LINES: usize = 16;

const CONTENT_LENGTH: &[u8] = b"Content-Length:";

/// What the stream holds next.
#[derive(Debug, PartialEq, Eq)]
pub enum Frame {
    /// A message body, not yet decoded.
    Body(Vec<u8>),
    /// Bytes that are not a usable frame were discarded; why.
    Skipped(String),
    /// A message declared larger than [`MAX_BODY`] was discarded: its declared size.
    TooLarge(u64),
}

pub struct FrameReader<R> {
    input: R,
    /// The next frame starts with a search for `Content-Length:`.
    lost: bool,
    /// The search consumed the `Content-Length:` of the next header line.
    found_length_name: bool,
}

enum Line {
    Text(Vec<u8>),
    TooLong,
    End,
}

impl<R: BufRead> FrameReader<R> {
    pub fn new(input: R) -> FrameReader<R> {
        FrameReader {
            input,
            lost: false,
            found_length_name: false,
        }
    }

    /// The next frame, or `None` once the stream has ended.
    pub fn next_frame(&mut self) -> io::Result<Option<Frame>> {
        if self.lost {
            if !self.skip_to_header()? {
                return Ok(None);
            }
            self.lost = false;
        }
        match self.frame()? {
            Some(Err(skipped)) => {
                self.lost = true;
                Ok(Some(skipped))
            }
            Some(Ok(body)) => Ok(Some(Frame::Body(body))),
            None => Ok(None),
        }
    }

    /// One frame: its body, why its header block is unusable, or `None` at the end.
    fn frame(&mut self) -> io::Result<Option<Result<Vec<u8>, Frame>>> {
        let mut length: Option<u64> = None;
        let mut lines = 0;
        loop {
            let line = match self.line()? {
                Line::End => return Ok(None),
                Line::TooLong => {
                    return skipped(format!("a header line longer than {MAX_HEADER_LINE} bytes"));
                }
                Line::Text(line) => line,
            };
            let mut line = line.as_slice();
            if let Some(rest) = line.strip_suffix(b"\r") {
                line = rest;
            }
            let named_length = std::mem::take(&mut self.found_length_name);
            if line.is_empty() && !named_length {
                if lines == 0 {
                    // Blank lines between frames are tolerated.
                    continue;
                }
                break;
            }
            lines += 1;
            if lines > MAX_HEADER_LINES {
                return skipped(format!("more than {MAX_HEADER_LINES} header lines"));
            }
            let Ok(text) = std::str::from_utf8(line) else {
                return skipped("a header line that is not UTF-8".to_owned());
            };
            let value = if named_length {
                text
            } else {
                let Some((name, value)) = text.split_once(':') else {
                    return skipped(format!("`{}` is not a header", clip(text)));
                };
                if !name.trim().eq_ignore_ascii_case("content-length") {
                    // `Content-Type` and any other header carry nothing the server needs.
                    continue;
                }
                value
            };
            let value = value.trim();
            let Some(declared) = value
                .bytes()
                .all(|b| b.is_ascii_digit())
                .then(|| value.parse::<u64>().ok())
                .flatten()
            else {
                return skipped(format!("`Content-Length: {}` is not a length", clip(value)));
            };
            if length.is_some_and(|first| first != declared) {
                return skipped("two different Content-Length headers".to_owned());
            }
            length = Some(declared);
        }
        let Some(length) = length else {
            return skipped("a header block without Content-Length".to_owned());
        };
        if length > MAX_BODY {
            return Ok(Some(Err(Frame::TooLarge(length))));
        }
        let mut body = Vec::with_capacity(length as usize);
        let read = (&mut self.input).take(length).read_to_end(&mut body)?;
        if (read as u64) < length {
            // The stream ended inside the body.
            return Ok(None);
        }
        Ok(Some(Ok(body)))
    }

    /// One line up to and without its `\n`, read in pieces so that a line without end costs
    /// at most [`MAX_HEADER_LINE`] bytes of memory.
    fn line(&mut self) -> io::Result<Line> {
        let mut line = Vec::new();
        loop {
            let buffer = match self.input.fill_buf() {
                Ok(buffer) => buffer,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if buffer.is_empty() {
                return Ok(Line::End);
            }
            let (taken, done) = match buffer.iter().position(|&b| b == b'\n') {
                Some(i) => (i, true),
                None => (buffer.len(), false),
            };
            let room = MAX_HEADER_LINE - line.len();
            if taken > room {
                // Keep the rest of the line for the resynchronising search.
                self.input.consume(room);
                return Ok(Line::TooLong);
            }
            line.extend_from_slice(&buffer[..taken]);
            self.input.consume(if done { taken + 1 } else { taken });
            if done {
                return Ok(Line::Text(line));
            }
        }
    }

    /// Discard bytes up to and including the next `Content-Length:`; false if the stream
    /// ended first.
    fn skip_to_header(&mut self) -> io::Result<bool> {
        // No proper prefix of the pattern is also its suffix, so on a mismatch the search
        // restarts at this byte.
        let mut matched = 0;
        loop {
            let buffer = match self.input.fill_buf() {
                Ok(buffer) => buffer,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            };
            if buffer.is_empty() {
                return Ok(false);
            }
            let mut used = buffer.len();
            for (i, &byte) in buffer.iter().enumerate() {
                matched = if byte == CONTENT_LENGTH[matched] {
                    matched + 1
                } else if byte == CONTENT_LENGTH[0] {
                    1
                } else {
                    0
                };
                if matched == CONTENT_LENGTH.len() {
                    used = i + 1;
                    break;
                }
            }
            self.input.consume(used);
            if matched == CONTENT_LENGTH.len() {
                self.found_length_name = true;
                return Ok(true);
            }
        }
    }
}

/// A frame skipped for `why`, as [`FrameReader::frame`] returns it.
fn skipped(why: String) -> io::Result<Option<Result<Vec<u8>, Frame>>> {
    Ok(Some(Err(Frame::Skipped(why))))
}

/// At most 60 characters of `text`, for a log line.
fn clip(text: &str) -> String {
    let mut clipped: String = text.chars().take(60).collect();
    if clipped.len() < text.len() {
        clipped.push('…');
    }
    clipped
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(input: &[u8]) -> Vec<Frame> {
        // A small buffer, so that headers and the search straddle refills.
        let mut reader = FrameReader::new(io::BufReader::with_capacity(7, input));
        let mut out = Vec::new();
        while let Some(frame) = reader.next_frame().expect("in-memory reads do not fail") {
            out.push(frame);
        }
        out
    }

    fn body(text: &str) -> Frame {
        Frame::Body(text.as_bytes().to_vec())
    }

    #[test]
    fn frames_are_split_by_their_lengths() {
        let input = b"Content-Length: 2\r\n\r\n{}content-length:3\r\nContent-Type: x\r\n\r\n[1]";
        assert_eq!(frames(input), [body("{}"), body("[1]")]);
    }

    #[test]
    fn a_bad_header_is_skipped_up_to_the_next_frame() {
        let input = b"Content-Length: x1\r\n\r\n{}Content-Length: 2\r\n\r\n{}";
        let out = frames(input);
        assert!(matches!(&out[0], Frame::Skipped(why) if why.contains("not a length")));
        assert_eq!(out[1..], [body("{}")]);
    }

    #[test]
    fn a_huge_length_is_refused_without_reading_it() {
        let input = b"Content-Length: 99999999999999\r\n\r\n{\"a\":1}Content-Length: 2\r\n\r\n{}";
        let out = frames(input);
        assert_eq!(out[0], Frame::TooLarge(99_999_999_999_999));
        assert_eq!(out[1..], [body("{}")]);
    }

    #[test]
    fn garbage_without_line_breaks_is_skipped() {
        let mut input = vec![b'x'; 3 * MAX_HEADER_LINE];
        input.extend_from_slice(b"Content-Length: 2\r\n\r\n{}");
        let out = frames(&input);
        assert!(matches!(&out[0], Frame::Skipped(why) if why.contains("longer")));
        assert_eq!(out[1..], [body("{}")]);
    }

    #[test]
    fn missing_or_conflicting_lengths_are_skipped() {
        let input =
            b"Content-Type: a\r\n\r\n{}Content-Length: 2\r\nContent-Length: 3\r\n\r\n{}\xff\xfe\r\n\r\nContent-Length: 2\r\n\r\n{}";
        let out = frames(input);
        assert_eq!(out.len(), 3, "{out:?}");
        assert!(matches!(&out[0], Frame::Skipped(why) if why.contains("without")));
        assert!(matches!(&out[1], Frame::Skipped(why) if why.contains("two different")));
        assert_eq!(out[2], body("{}"));
    }

    #[test]
    fn a_stream_that_ends_inside_a_body_ends_cleanly() {
        assert_eq!(frames(b"Content-Length: 10\r\n\r\n{}"), []);
        assert_eq!(frames(b"Content-Len"), []);
    }
}
