//! `footpath convert`: any supported CSV into the Footpath recording format.
use crate::args::ConvertArgs;
use crate::inputs::*;
use footpath::recording::write_footpath_csv;
use footpath::Error;

pub fn run(args: ConvertArgs) -> Result<(), Error> {
    let ConvertArgs { input, out } = args;
    let (rec, _) = load_input(&input)?;
    std::fs::write(&out, write_footpath_csv(&rec)).map_err(|e| file_error(&out, e))?;
    println!("wrote {} samples to {}", rec.len(), out.display());

    Ok(())
}
