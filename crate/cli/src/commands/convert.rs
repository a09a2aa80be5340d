//! `footpath convert`: any supported CSV into the Footpath recording format, streaming: a pass over the time
//! column (the regular clock under bunched stamps, whether there is ultrasound), then the rows, written part by
//! part to `<out>.partial` and renamed when whole. Memory stays flat on a file of any length.
use super::time_column::{is_stdin, open_rows, read_head_metadata, scan_clock, SampleTimes};
use crate::args::ConvertArgs;
use crate::inputs::*;
use footpath::calibration::Calibrator;
use footpath::recording::csv_import::{summary_warnings, CsvSample};
use footpath::recording::footpath_format::{FootpathWriter, RecordingShape};
use footpath::recording::{ImuStream, Proximity, RawCounts, Recording};
use footpath::Error;

/// Samples written per part.
const PART: usize = 8192;

pub fn run(args: ConvertArgs) -> Result<(), Error> {
    let ConvertArgs { input, out } = args;
    let file = &input.file;
    if is_stdin(file) {
        return Err(flag_error(
            "convert -",
            "convert reads a file by name (it reads its time column first)",
        ));
    }
    if input.gyro.is_some() {
        return convert_separate(&input, &out);
    }
    let columns = load_columns(&input.columns, input.sample_rate_hz)?;
    let clock = scan_clock(file, columns.as_ref())?;
    let mut metadata = read_head_metadata(file)?;
    footpath::recording::footpath_format::check_version(&file.display().to_string(), &metadata)?;
    let mut rows = open_rows(file, columns.as_ref())?;
    // Counts stay counts (marked, so the output says so), unless a calibration turns them into SI units.
    let calibration = super::track_stream::load_calibration(&input.calibration)?;
    let calibrator = match &calibration {
        Some(c) => Some(Calibrator::new(
            Some(c),
            rows.imu_count(),
            rows.raw_counts(),
        )?),
        None => None,
    };
    let counts = if calibrator.is_some() {
        RawCounts::default()
    } else {
        rows.raw_counts()
    };
    counts.write_metadata(&mut metadata);
    if let Some(c) = &calibration {
        let made = [c.device.as_str(), c.date.as_str()].join(" ");
        metadata.insert(
            "calibrated".into(),
            format!(
                "with {} ({})",
                input.calibration.as_ref().expect("given").display(),
                made.trim()
            ),
        );
    }
    let shape = RecordingShape {
        imus: rows.imu_count(),
        proximity: rows.has_proximity(),
        ultrasound_frames: clock.ultrasound_rows,
        receivers: if clock.ultrasound_rows > 0 {
            rows.ultrasound_receivers()
        } else {
            0
        },
    };
    let dt = clock.median_dt_s;
    let mut sink = PartialFile::create(&out)?;
    let written = (|| -> Result<(usize, Vec<String>, Vec<String>), Error> {
        let mut writer = FootpathWriter::new(&shape);
        let mut text = String::new();
        writer.header(&mut text, &metadata);
        let mut part = empty_part(&shape);
        let mut sample = CsvSample::default();
        let (mut k, mut times) = (0usize, SampleTimes::new(clock.regular, dt));
        let mut flush = |part: &mut Recording, text: &mut String, writer: &mut FootpathWriter| {
            writer.rows(text, part);
            *part = empty_part(&shape);
            let r = sink.write_all(text.as_bytes());
            text.clear();
            r
        };
        while rows.next_sample(&mut sample)? {
            if let Some(c) = &calibrator {
                c.apply_each(&mut sample.imus);
            }
            part.time_s.push(times.next(&sample));
            for (stream, (a, g)) in part.imus.iter_mut().zip(&sample.imus) {
                stream.accel_in_body_mps2.push(*a);
                stream.gyro_in_body_radps.push(*g);
            }
            if let (Some(p), Some([toe, heel])) = (part.proximity.as_mut(), sample.toe_heel_m) {
                p.toe_m.push(toe);
                p.heel_m.push(heel);
            }
            k += 1;
            if part.len() == PART {
                part.ultrasound = rows.take_ultrasound();
                flush(&mut part, &mut text, &mut writer)?;
            }
        }
        part.ultrasound = rows.take_ultrasound();
        flush(&mut part, &mut text, &mut writer)?;
        writer.finish(&mut text);
        flush(&mut part, &mut text, &mut writer)?;
        let mut report = rows.into_report();
        report.gaps = times.gaps;
        report.regular_clock = clock.regular;
        summary_warnings(&file.display().to_string(), &mut report, dt);
        Ok((k, report.notes, report.warnings))
    })();
    let (samples, notes, warnings) = written?;
    sink.commit()?;
    print_import_notes(&notes, &warnings);
    println!("wrote {samples} samples to {}", out.display());
    Ok(())
}

/// An accelerometer and a gyroscope saved apart (`--gyro`, phone apps): merged in memory (such files are small),
/// then written whole.
fn convert_separate(input: &crate::args::InputArgs, out: &std::path::Path) -> Result<(), Error> {
    let (mut rec, _, _) = load_input(input)?;
    if let Some(c) = super::track_stream::load_calibration(&input.calibration)? {
        let calibrator = Calibrator::new(Some(&c), rec.imus.len(), rec.raw_counts())?;
        let mut r = Vec::with_capacity(rec.imus.len());
        for i in 0..rec.len() {
            r.clear();
            r.extend(
                rec.imus
                    .iter()
                    .map(|s| (s.accel_in_body_mps2[i], s.gyro_in_body_radps[i])),
            );
            calibrator.apply_each(&mut r);
            for (s, (a, w)) in rec.imus.iter_mut().zip(&r) {
                (s.accel_in_body_mps2[i], s.gyro_in_body_radps[i]) = (*a, *w);
            }
        }
        RawCounts::default().write_metadata(&mut rec.metadata);
    }
    let mut sink = PartialFile::create(out)?;
    sink.write_all(footpath::recording::write_footpath_csv(&rec).as_bytes())?;
    sink.commit()?;
    println!("wrote {} samples to {}", rec.len(), out.display());
    Ok(())
}

/// A part with no samples, shaped like the recording.
fn empty_part(shape: &RecordingShape) -> Recording {
    Recording {
        imus: vec![ImuStream::default(); shape.imus],
        proximity: shape.proximity.then(Proximity::default),
        ..Default::default()
    }
}
