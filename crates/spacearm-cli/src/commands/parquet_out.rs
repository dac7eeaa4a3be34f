//! `results.parquet` for `spacearm sweep --parquet` (cargo feature `parquet`, on by default;
//! `timeseries.parquet` is [`crate::timeseries`]'s).
//!
//! Written from the finished `results.csv`, with the same columns and rows: `run` as INT64, the
//! metrics as DOUBLE, `status` as a UTF-8 string; a parameter column is DOUBLE when every value
//! is a number, a UTF-8 string otherwise. Uncompressed, one row group.

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, Result, anyhow};
use parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

/// Split one CSV line of `results.csv` (fields may be double-quoted, `""` is a quote).
fn split(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Convert `csv` (a complete `results.csv`) into `out`.
pub fn write(csv: &Path, out: &Path) -> Result<()> {
    let text =
        std::fs::read_to_string(csv).with_context(|| format!("cannot read `{}`", csv.display()))?;
    let mut lines = text.lines();
    let header = split(
        lines
            .next()
            .ok_or_else(|| anyhow!("`{}` is empty", csv.display()))?,
    );
    let rows: Vec<Vec<String>> = lines.map(split).collect();
    let ncol = header.len();
    if let Some((i, r)) = rows.iter().enumerate().find(|(_, r)| r.len() != ncol) {
        return Err(anyhow!(
            "row {i} of `{}` has {} fields, expected {ncol}",
            csv.display(),
            r.len()
        ));
    }
    let col = |j: usize| rows.iter().map(move |r| r[j].as_str());
    let numeric = |j: usize| col(j).all(|v| v.parse::<f64>().is_ok());
    // schema: run INT64, numbers DOUBLE, text UTF-8
    let kinds: Vec<u8> = (0..ncol)
        .map(|j| match j {
            0 => 0,
            _ if header[j] == "status" || !numeric(j) => 2,
            _ => 1,
        })
        .collect();
    let fields = header
        .iter()
        .zip(&kinds)
        .map(|(name, k)| {
            let b = match k {
                0 => Type::primitive_type_builder(name, PhysicalType::INT64),
                1 => Type::primitive_type_builder(name, PhysicalType::DOUBLE),
                _ => Type::primitive_type_builder(name, PhysicalType::BYTE_ARRAY)
                    .with_logical_type(Some(LogicalType::String)),
            };
            b.with_repetition(Repetition::REQUIRED)
                .build()
                .map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    let schema = Arc::new(
        Type::group_type_builder("results")
            .with_fields(fields)
            .build()?,
    );
    let tmp = out.with_extension("parquet.tmp");
    let file = std::fs::File::create(&tmp)
        .with_context(|| format!("cannot create `{}`", tmp.display()))?;
    let mut writer =
        SerializedFileWriter::new(file, schema, Arc::new(WriterProperties::builder().build()))?;
    let mut group = writer.next_row_group()?;
    let mut j = 0;
    while let Some(mut w) = group.next_column()? {
        match kinds[j] {
            0 => {
                let v: Vec<i64> = col(j).map(|x| x.parse().unwrap_or(-1)).collect();
                w.typed::<Int64Type>().write_batch(&v, None, None)?;
            }
            1 => {
                let v: Vec<f64> = col(j).map(|x| x.parse().unwrap_or(f64::NAN)).collect();
                w.typed::<DoubleType>().write_batch(&v, None, None)?;
            }
            _ => {
                let v: Vec<ByteArray> = col(j)
                    .map(|x| ByteArray::from(x.as_bytes().to_vec()))
                    .collect();
                w.typed::<ByteArrayType>().write_batch(&v, None, None)?;
            }
        }
        w.close()?;
        j += 1;
    }
    group.close()?;
    writer.close()?;
    std::fs::rename(&tmp, out).with_context(|| format!("cannot write `{}`", out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use parquet::file::reader::{FileReader, SerializedFileReader};

    #[test]
    fn a_results_file_round_trips_through_parquet() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("results.csv");
        std::fs::write(
            &csv,
            "run,joint[0].stiffness,solver.method,ender_dy.peak_abs,status\n0,200.0,dop853,0.5,ok\n1,300.0,rk4,NaN,\"failed: x, y\"\n",
        )
        .unwrap();
        let pq = dir.path().join("results.parquet");
        write(&csv, &pq).unwrap();
        let r = SerializedFileReader::new(std::fs::File::open(&pq).unwrap()).unwrap();
        assert_eq!(r.metadata().file_metadata().num_rows(), 2);
        let rows: Vec<String> = r
            .get_row_iter(None)
            .unwrap()
            .map(|x| x.unwrap().to_string())
            .collect();
        assert!(
            rows[0].contains("run: 0") && rows[0].contains("joint[0].stiffness: 200.0"),
            "{rows:?}"
        );
        assert!(
            rows[1].contains("solver.method: \"rk4\"") && rows[1].contains("failed: x, y"),
            "{rows:?}"
        );
    }
}
