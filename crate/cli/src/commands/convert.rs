//! `footpath convert`: any supported CSV into the Footpath recording format.
use crate::args::ConvertArgs;
use crate::inputs::*;
use footpath::recording::write_footpath_csv;

pub fn run(args: ConvertArgs) -> Result<(), String> {
    let ConvertArgs { input, out } = args;
    let (rec, _) = load_input(&input)?;
    std::fs::write(&out, write_footpath_csv(&rec))
        .map_err(|e| format!("{}: {e}", out.display()))?;
    println!("wrote {} samples to {}", rec.len(), out.display());

    Ok(())
}
