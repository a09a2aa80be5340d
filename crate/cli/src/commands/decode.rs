//! `footpath decode`: a byte capture of the board's serial stream, counted and optionally written out. The
//! capture is read in blocks, twice when written: the first pass counts and finds the header's shape (the
//! IMUs, the ultrasound receivers, the metadata of the last hello), the second writes the rows. Memory stays
//! flat on a capture of any length.
use crate::args::DecodeArgs;
use crate::inputs::*;
use footpath::recording::footpath_format::{FootpathWriter, RecordingShape};
use footpath::recording::protocol::{Decoder, DecoderStats, RecordingBuilder};
use footpath::recording::Recording;
use footpath::Error;
use std::io::Read;
use std::path::Path;

/// Bytes read at a time.
const BLOCK: usize = 1 << 16;
/// Samples built between drains of the builder.
const DRAIN_SAMPLES: usize = 8192;

pub fn run(args: DecodeArgs) -> Result<(), Error> {
    let DecodeArgs { file, out } = args;
    // First pass: the counts and the header's shape.
    let mut shape = RecordingShape::default();
    let (mut samples, mut first_s, mut last_s) = (0usize, None, 0.0);
    let (stats, builder) = decode(&file, &mut |part| {
        shape.see(part);
        if let (None, Some(&t)) = (first_s, part.time_s.first()) {
            first_s = Some(t);
        }
        if let Some(&t) = part.time_s.last() {
            last_s = t;
        }
        samples += part.len();
        Ok(())
    })?;
    let metadata = builder.recording.metadata.clone();
    // With the recording written to standard output (`--out /dev/stdout`), the summary goes to standard error.
    let to_stream = out.as_deref().is_some_and(is_stream);
    let say = |line: String| {
        if to_stream {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    };
    say(format!("file          {}", file.display()));
    say(format!(
        "bytes         {} in {} frames ({} IMU, {} ultrasound)",
        stats.bytes, stats.frames, stats.imu_frames, stats.ultrasound_frames
    ));
    say(format!(
        "errors        {} CRC errors, {} bad frames, {} IMU and {} ultrasound frames lost",
        stats.crc_errors, stats.bad_frames, stats.lost_imu_frames, stats.lost_ultrasound_frames
    ));
    if let Some(fw) = metadata.get("firmware") {
        say(format!(
            "board         {} firmware {fw}",
            metadata.get("board_id").map_or("?", |s| s.as_str())
        ));
    }
    if samples > 1 {
        let duration_s = last_s - first_s.unwrap_or(0.0);
        say(format!(
            "samples       {samples} over {duration_s:.3} s: {:.3} Hz measured",
            (samples - 1) as f64 / duration_s
        ));
    }
    if builder.restarts > 0 {
        say(format!(
            "segments      {}: the board started again {} time{} (a reset, or captures appended); each segment \
             follows the last one sample period later",
            builder.restarts + 1,
            builder.restarts,
            if builder.restarts == 1 { "" } else { "s" }
        ));
    }
    if builder.skipped > 0 {
        say(format!(
            "skipped       {} IMU frames: more than {} before the first hello, or out of order",
            builder.skipped,
            footpath::recording::capture::HELD_BEFORE_HELLO
        ));
    }
    if let Some(out) = out {
        if samples == 0 {
            return Err(file_error(&file, "no IMU samples to write"));
        }
        write_recording(&file, &out, &shape, &metadata)?;
        say(format!("wrote {}", out.display()));
    }
    Ok(())
}

/// Decode `file` block by block, handing the samples built so far to `part` every `DRAIN_SAMPLES` (and at the
/// end); returns the decoder's counts and the builder (its metadata, its skipped frames).
fn decode(
    file: &Path,
    part: &mut dyn FnMut(&Recording) -> Result<(), Error>,
) -> Result<(DecoderStats, RecordingBuilder), Error> {
    let mut f = std::fs::File::open(file).map_err(|e| file_error(file, e))?;
    let mut decoder = Decoder::new();
    let mut builder = RecordingBuilder::new();
    let mut block = vec![0u8; BLOCK];
    loop {
        let n = f.read(&mut block).map_err(|e| file_error(file, e))?;
        if n == 0 {
            break;
        }
        for m in decoder.feed(&block[..n]) {
            builder.push(&m);
        }
        if builder.recording.len() >= DRAIN_SAMPLES {
            part(&builder.drain())?;
        }
    }
    part(&builder.drain())?;
    Ok((decoder.stats, builder))
}

/// Second pass: the Footpath recording, whole or absent ([`PartialFile`]).
fn write_recording(
    file: &Path,
    out: &Path,
    shape: &RecordingShape,
    metadata: &std::collections::BTreeMap<String, String>,
) -> Result<(), Error> {
    let mut sink = PartialFile::create(out)?;
    let mut writer = FootpathWriter::new(shape);
    let mut text = String::new();
    writer.header(&mut text, metadata);
    decode(file, &mut |part| {
        writer.rows(&mut text, part);
        let r = sink.write_all(text.as_bytes());
        text.clear();
        r
    })?;
    writer.finish(&mut text);
    sink.write_all(text.as_bytes())?;
    sink.commit()
}
