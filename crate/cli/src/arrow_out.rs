//! `--out FILE.arrow` (or `.feather`, `.ipc`): the trajectory as an Arrow IPC file, written in record batches
//! as the samples come, so memory stays flat. The columns and their names are the CSV's
//! ([`footpath::export::TRAJECTORY_COLUMNS`]); every value is a float64 but the stance flag (uint8), exactly
//! the bits the tracker computed.
use crate::inputs::PartialFile;
use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt8Array};
use arrow_ipc::writer::FileWriter;
use arrow_schema::{DataType, Field, Schema};
use footpath::estimator::TrackSample;
use footpath::export::TrajectoryColumns;
use footpath::Error;
use std::path::Path;
use std::sync::Arc;

/// Rows per record batch.
const BATCH_ROWS: usize = 1 << 14;

/// Whether `path` names an Arrow IPC file (by its extension).
pub fn is_arrow(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["arrow", "feather", "ipc"].contains(&e.to_ascii_lowercase().as_str()))
}

/// A trajectory being written as Arrow IPC.
pub struct ArrowTrajectory {
    writer: FileWriter<PartialFile>,
    schema: Arc<Schema>,
    columns: TrajectoryColumns,
    /// The rows of the batch being filled, one vector per column.
    values: Vec<Vec<f64>>,
    path: String,
}

impl ArrowTrajectory {
    /// Start the file at `path` with these columns.
    pub fn create(path: &Path, columns: &TrajectoryColumns) -> Result<Self, Error> {
        let fields: Vec<Field> = columns
            .names()
            .enumerate()
            .map(|(k, name)| {
                let kind = if columns.is_flag(k) {
                    DataType::UInt8
                } else {
                    DataType::Float64
                };
                Field::new(name, kind, false)
            })
            .collect();
        let schema = Arc::new(Schema::new(fields));
        let name = path.display().to_string();
        let file = PartialFile::create(path)?;
        let writer = FileWriter::try_new(file, &schema).map_err(|e| arrow_error(&name, e))?;
        Ok(Self {
            writer,
            values: vec![Vec::with_capacity(BATCH_ROWS); schema.fields().len()],
            schema,
            columns: columns.clone(),
            path: name,
        })
    }

    /// Add the samples, writing a batch each time one is full.
    pub fn push(&mut self, samples: &[TrackSample]) -> Result<(), Error> {
        for s in samples {
            let values = &mut self.values;
            self.columns.for_each_value(s, |k, v| values[k].push(v));
            if self.values[0].len() == BATCH_ROWS {
                self.write_batch()?;
            }
        }
        Ok(())
    }

    fn write_batch(&mut self) -> Result<(), Error> {
        if self.values.first().is_none_or(|v| v.is_empty()) {
            return Ok(());
        }
        let arrays: Vec<ArrayRef> = self
            .values
            .iter_mut()
            .enumerate()
            .map(|(k, v)| -> ArrayRef {
                let column = std::mem::replace(v, Vec::with_capacity(BATCH_ROWS));
                if self.columns.is_flag(k) {
                    Arc::new(UInt8Array::from_iter_values(
                        column.iter().map(|&x| x as u8),
                    ))
                } else {
                    Arc::new(Float64Array::from(column))
                }
            })
            .collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays)
            .map_err(|e| arrow_error(&self.path, e))?;
        self.writer
            .write(&batch)
            .map_err(|e| arrow_error(&self.path, e))
    }

    /// Write the last batch and the footer, and give the file its name.
    pub fn commit(mut self) -> Result<(), Error> {
        self.write_batch()?;
        self.writer
            .finish()
            .map_err(|e| arrow_error(&self.path, e))?;
        let path = self.path.clone();
        self.writer
            .into_inner()
            .map_err(|e| arrow_error(&path, e))?
            .commit()
    }
}

fn arrow_error(file: &str, e: arrow_schema::ArrowError) -> Error {
    Error::File {
        file: file.to_string(),
        message: e.to_string(),
    }
}
