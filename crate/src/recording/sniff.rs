//! What a file's first bytes say it is when it is not CSV text: a gzip or zip archive (an `.xlsx` workbook is
//! one), a PDF or an image, UTF-16 text, a raw capture of the board's serial stream, or other binary data. The
//! CSV reader refuses such a file by naming what it is, never printing its bytes.

/// Bytes looked at.
pub const HEAD_BYTES: usize = 512;

/// What the head of a file is, when it cannot be CSV text: `None` for text (UTF-8, with or without a BOM).
pub fn not_text(head: &[u8]) -> Option<&'static str> {
    let starts = |magic: &[u8]| head.starts_with(magic);
    if starts(&[0x1f, 0x8b]) {
        return Some("a gzip archive: unpack it first (gunzip)");
    }
    if starts(b"PK\x03\x04") || starts(b"PK\x05\x06") {
        return Some(
            "a zip archive (an .xlsx workbook is one): unzip it, or save the sheet as CSV",
        );
    }
    if starts(b"%PDF") {
        return Some("a PDF document, not a recording");
    }
    if starts(b"\x89PNG") || starts(&[0xff, 0xd8, 0xff]) || starts(b"GIF8") {
        return Some("an image, not a recording");
    }
    if starts(&[0xff, 0xfe]) || starts(&[0xfe, 0xff]) {
        return Some(
            "UTF-16 text: save it as UTF-8 (most spreadsheet programs offer \"CSV UTF-8\")",
        );
    }
    // Text has no NUL bytes and few control bytes; binary data (a board capture, a .mat file) has many.
    let control = head
        .iter()
        .filter(|&&b| b == 0 || (b < 0x20 && !matches!(b, b'\n' | b'\r' | b'\t' | 0x0c)))
        .count();
    if !head.is_empty() && (head.contains(&0) || control * 20 > head.len()) {
        return Some(
            "binary data, not CSV text (a raw capture of the board opens with `footpath decode`, or on the \
             page as a .bin file)",
        );
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn archives_documents_and_binary_are_named() {
        assert!(not_text(&[0x1f, 0x8b, 8, 0]).unwrap().contains("gzip"));
        assert!(not_text(b"PK\x03\x04rest").unwrap().contains("zip"));
        assert!(not_text(&[0xff, 0xfe, b'T', 0]).unwrap().contains("UTF-16"));
        assert!(not_text(&[0x7e, 0x01, 0x00, 0x9c, 0x02, 0x03])
            .unwrap()
            .contains("binary"));
        assert_eq!(not_text(b"\xef\xbb\xbfTime (s),a\n0,1\n"), None);
        assert_eq!(not_text(b"Time (s),\xc2\xb5s\t\n"), None);
        assert_eq!(not_text(b""), None);
    }
}
