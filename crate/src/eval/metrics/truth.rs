//! Readers for ground-truth files, from bytes (no file system): footprints with their stance samples,
//! gaitmap stride borders and motion-capture markers.
use crate::error::{Error, Location, Result};

/// Read a numeric CSV with one header line; returns the header and rows. Blank lines are skipped;
/// `NaN` cells are kept as NaN (motion capture loses markers), other bad cells are errors.
pub fn numeric_table(
    file: &str,
    bytes: &[u8],
    header_rows: usize,
) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let text = String::from_utf8_lossy(bytes);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let mut header = Vec::new();
    for _ in 0..header_rows {
        let (_, l) = lines.next().ok_or_else(|| Error::File {
            file: file.into(),
            message: "no header".into(),
        })?;
        header = l.split(',').map(|s| s.trim().to_string()).collect();
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let mut row = Vec::new();
        for (c, cell) in line.split(',').enumerate() {
            let cell = cell.trim();
            let v = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                f64::NAN
            } else {
                cell.parse::<f64>().map_err(|_| Error::Parse {
                    at: Location {
                        file: file.into(),
                        line: i as u64 + 1,
                        column: Some(c + 1),
                    },
                    message: format!("expected a number, found `{cell}`"),
                })?
            };
            row.push(v);
        }
        rows.push(row);
    }
    Ok((header, rows))
}

fn column(file: &str, header: &[String], name: &str) -> Result<usize> {
    header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| Error::File {
            file: file.into(),
            message: format!("no column `{name}`; the columns are: {}", header.join(", ")),
        })
}

/// Footprints with the sample index of each one's stance, from one or two files: the indices from the file with
/// a `strideIndex` column, the positions from `gcp_x_m, gcp_y_m` (the measured floor positions, gdins `_gcp.csv`)
/// when a file has them, else from `gcpX, gcpY` (gdins's stride-index file: the footprints in the authors' own
/// INS frame, which is mirrored against ours, so errors against it are not the floor's).
pub fn indexed_footprints(files: &[(&str, &[u8])]) -> Result<(Vec<[f64; 2]>, Vec<usize>)> {
    let names = files.iter().map(|f| f.0).collect::<Vec<_>>().join(", ");
    let tables = files
        .iter()
        .map(|(name, bytes)| Ok((*name, numeric_table(name, bytes, 1)?)))
        .collect::<Result<Vec<_>>>()?;
    let has = |h: &[String], c: &str| h.iter().any(|x| x == c);
    let Some((idx_file, (ih, irows))) = tables.iter().find(|(_, (h, _))| has(h, "strideIndex"))
    else {
        return Err(Error::File {
            file: names,
            message: "no column `strideIndex` (the sample of each footprint's stance)".into(),
        });
    };
    let pick = ["gcp_x_m", "gcpX"].iter().find_map(|x| {
        let y = if *x == "gcpX" { "gcpY" } else { "gcp_y_m" };
        tables
            .iter()
            .find(|(_, (h, _))| has(h, x) && has(h, y))
            .map(|(f, (h, rows))| (*f, h, rows, *x, y))
    });
    let Some((xy_file, h, rows, xc, yc)) = pick else {
        return Err(Error::File {
            file: names,
            message: "no footprint columns (`gcp_x_m, gcp_y_m` or `gcpX, gcpY`)".into(),
        });
    };
    let (i, x, y) = (
        column(idx_file, ih, "strideIndex")?,
        column(xy_file, h, xc)?,
        column(xy_file, h, yc)?,
    );
    if irows.len() != rows.len() {
        return Err(Error::File {
            file: names,
            message: format!(
                "{idx_file} has {} stride indices but {xy_file} has {} footprints",
                irows.len(),
                rows.len()
            ),
        });
    }
    let mut xy = Vec::with_capacity(rows.len());
    let mut idx = Vec::with_capacity(rows.len());
    for (k, (ir, r)) in irows.iter().zip(rows).enumerate() {
        let cell = |row: &Vec<f64>, c: usize| row.get(c).copied().unwrap_or(f64::NAN);
        let (sample, px, py) = (cell(ir, i), cell(r, x), cell(r, y));
        if !(sample.is_finite() && sample >= 0.0 && px.is_finite() && py.is_finite()) {
            return Err(Error::File {
                file: names,
                message: format!(
                    "footprint {k}: the stride index and both coordinates must be numbers (index ≥ 0)"
                ),
            });
        }
        xy.push([px, py]);
        idx.push(sample as usize);
    }
    Ok((xy, idx))
}

/// gaitmap stride borders for one foot: (start, end) IMU sample indices.
pub fn stride_borders(file: &str, bytes: &[u8], foot: &str) -> Result<Vec<(usize, usize)>> {
    let text = String::from_utf8_lossy(bytes);
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() < 4 || cells[1] != foot {
            continue;
        }
        let parse = |c: usize| {
            cells[c].parse::<usize>().map_err(|_| Error::Parse {
                at: Location {
                    file: file.into(),
                    line: i as u64 + 1,
                    column: Some(c + 1),
                },
                message: format!("expected a sample index, found `{}`", cells[c]),
            })
        };
        out.push((parse(2)?, parse(3)?));
    }
    Ok(out)
}

/// One marker's horizontal track (x, y in metres) from a gaitmap motion-capture file (mm, two header rows).
pub fn mocap_marker_xy(file: &str, bytes: &[u8], marker: &str) -> Result<Vec<[f64; 2]>> {
    let text = String::from_utf8_lossy(bytes);
    let first = text.lines().next().unwrap_or("");
    let names: Vec<&str> = first.split(',').map(str::trim).collect();
    let x = names
        .iter()
        .position(|n| *n == marker)
        .ok_or_else(|| Error::File {
            file: file.into(),
            message: format!("no marker `{marker}`"),
        })?;
    let (_, rows) = numeric_table(file, bytes, 2)?;
    Ok(rows
        .iter()
        .map(|r| [r[x] * 1e-3, r[x + 1] * 1e-3])
        .collect())
}

/// A position track with one row per IMU sample (`X (m)`, `Y (m)`, `Z (m)` columns, as the pyshoe-vicon
/// `_vicon.csv` files give it), m. `NaN` rows (a lost marker) stay NaN.
pub fn positions_xyz(file: &str, bytes: &[u8]) -> Result<Vec<[f64; 3]>> {
    let (header, rows) = numeric_table(file, bytes, 1)?;
    let c = [
        column(file, &header, "X (m)")?,
        column(file, &header, "Y (m)")?,
        column(file, &header, "Z (m)")?,
    ];
    Ok(rows
        .iter()
        .map(|r| c.map(|k| r.get(k).copied().unwrap_or(f64::NAN)))
        .collect())
}
