//! The gain file contract (docs/contracts.md#gain-files): CSV, one row per input (nu rows × n columns), no header,
//! `u = -K x`.

use super::ProblemError;
use nalgebra::DMatrix;
use std::io::{Read, Write};

/// Reads a gain matrix from CSV text. `file` is used in messages only.
pub fn read_gain(reader: impl Read, file: &str) -> Result<DMatrix<f64>, ProblemError> {
    let invalid = |field: String, expected: &str, found: String| ProblemError::Invalid {
        file: file.to_string(),
        field,
        expected: expected.to_string(),
        found,
    };
    let mut csv = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .flexible(true)
        .from_reader(reader);
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (i, record) in csv.records().enumerate() {
        let record = record.map_err(|e| ProblemError::Io {
            file: file.to_string(),
            message: e.to_string(),
        })?;
        if record.iter().all(|f| f.is_empty()) {
            continue;
        }
        let mut row = Vec::with_capacity(record.len());
        for (j, field) in record.iter().enumerate() {
            let x: f64 = field.parse().map_err(|_| {
                invalid(
                    format!("row {} column {}", i + 1, j + 1),
                    "a number",
                    format!("{field:?}"),
                )
            })?;
            if !x.is_finite() {
                return Err(invalid(
                    format!("row {} column {}", i + 1, j + 1),
                    "a finite number",
                    field.to_string(),
                ));
            }
            row.push(x);
        }
        if let Some(first) = rows.first() {
            if first.len() != row.len() {
                return Err(invalid(
                    format!("row {}", i + 1),
                    &format!("{} columns like row 1", first.len()),
                    format!("{} columns", row.len()),
                ));
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(invalid(
            "K".into(),
            "a non-empty gain matrix (nu rows x n columns)",
            "an empty file".into(),
        ));
    }
    let (r, c) = (rows.len(), rows[0].len());
    Ok(DMatrix::from_row_iterator(r, c, rows.into_iter().flatten()))
}

/// Writes a gain matrix as CSV (full precision, round-trips exactly).
pub fn write_gain(mut writer: impl Write, k: &DMatrix<f64>) -> std::io::Result<()> {
    for i in 0..k.nrows() {
        let row: Vec<String> = (0..k.ncols()).map(|j| format!("{:e}", k[(i, j)])).collect();
        writeln!(writer, "{}", row.join(","))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact() {
        let k = DMatrix::from_row_slice(2, 3, &[1.0 / 3.0, -2e-17, 5.0, 1e300, -0.0, 7.25]);
        let mut buf = Vec::new();
        write_gain(&mut buf, &k).unwrap();
        assert_eq!(read_gain(&buf[..], "k.csv").unwrap(), k);
    }

    #[test]
    fn bad_gain_files() {
        let e = read_gain("1,2\n3\n".as_bytes(), "k.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 2") && e.contains("2 columns"), "{e}");
        let e = read_gain("1,x\n".as_bytes(), "k.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("column 2"), "{e}");
        let e = read_gain("1,NaN\n".as_bytes(), "k.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("finite"), "{e}");
        assert!(read_gain("".as_bytes(), "k.csv").is_err());
    }
}
