//! `footpath decode`: a byte capture of the board's serial stream, counted and optionally written out.
use crate::args::DecodeArgs;
use crate::inputs::*;
use footpath::recording::write_footpath_csv;
use footpath::Error;

pub fn run(args: DecodeArgs) -> Result<(), Error> {
    let DecodeArgs { file, out } = args;
    let bytes = read(&file)?;
    let (rec, stats, skipped) = footpath::recording::protocol::decode_capture(&bytes);
    println!("file          {}", file.display());
    println!(
        "bytes         {} in {} frames ({} IMU, {} ultrasound)",
        stats.bytes, stats.frames, stats.imu_frames, stats.ultrasound_frames
    );
    println!(
        "errors        {} CRC errors, {} bad frames, {} IMU and {} ultrasound frames lost",
        stats.crc_errors, stats.bad_frames, stats.lost_imu_frames, stats.lost_ultrasound_frames
    );
    if let Some(fw) = rec.metadata.get("firmware") {
        println!(
            "board         {} firmware {fw}",
            rec.metadata.get("board_id").map_or("?", |s| s.as_str())
        );
    }
    if rec.len() > 1 {
        println!(
            "samples       {} over {:.3} s: {:.3} Hz measured",
            rec.len(),
            rec.duration_s(),
            (rec.len() - 1) as f64 / rec.duration_s()
        );
    }
    if skipped > 0 {
        println!("skipped       {skipped} IMU frames before the first hello or out of order");
    }
    if let Some(out) = out {
        if rec.is_empty() {
            return Err(file_error(&file, "no IMU samples to write"));
        }
        std::fs::write(&out, write_footpath_csv(&rec)).map_err(|e| file_error(&out, e))?;
        println!("wrote {}", out.display());
    }

    Ok(())
}
