//! The time series file of a case, in the format of `[output] format` (`--format`).
//!
//! | format    | file                 | layout                                                     |
//! |-----------|----------------------|------------------------------------------------------------|
//! | `csv`     | `timeseries.csv`     | a header of column names, one row per sample, shortest round-trip decimals |
//! | `parquet` | `timeseries.parquet` | one required DOUBLE column per output column, BYTE_STREAM_SPLIT, zstd level 3 |
//! | `npz`     | `timeseries.npz`     | one 1-D `<f8` array per column, named as the column        |
//!
//! Every format holds the same columns in the same order with the same values, bit for bit
//! (the CSV's decimals read back to the same f64).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result};
use spacearm::Trajectory;
use spacearm::columns::Format;

/// The file name of the time series in `format`.
pub fn file_name(format: Format) -> &'static str {
    match format {
        Format::Csv => "timeseries.csv",
        Format::Parquet => "timeseries.parquet",
        Format::Npz => "timeseries.npz",
    }
}

/// Whether this build can write `format` (Parquet needs the cargo feature `parquet`, on by
/// default).
pub fn available(format: Format) -> bool {
    format != Format::Parquet || cfg!(feature = "parquet")
}

/// Write `traj` into `dir` in `format`; returns the file's name.
pub fn write(dir: &Path, traj: &Trajectory, format: Format) -> Result<&'static str> {
    let name = file_name(format);
    let path = dir.join(name);
    match format {
        Format::Csv => write_csv(&path, traj)?,
        Format::Npz => write_npz(&path, traj)?,
        #[cfg(feature = "parquet")]
        Format::Parquet => write_parquet(&path, traj)?,
        #[cfg(not(feature = "parquet"))]
        Format::Parquet => anyhow::bail!(
            "format \"parquet\" needs a build with the cargo feature `parquet` (on by default)"
        ),
    }
    Ok(name)
}

/// Write `traj` as CSV: the header, then one row per sample.
pub fn write_csv(path: &Path, traj: &Trajectory) -> Result<()> {
    let write = || -> std::io::Result<()> {
        let mut w = BufWriter::with_capacity(1 << 16, File::create(path)?);
        w.write_all(traj.names.join(",").as_bytes())?;
        w.write_all(b"\n")?;
        for k in 0..traj.len() {
            if k % 4096 == 0 && crate::interrupt::requested().is_some() {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::Interrupted,
                    "interrupted",
                ));
            }
            for (i, col) in traj.columns.iter().enumerate() {
                if i > 0 {
                    w.write_all(b",")?;
                }
                write_number(&mut w, col[k])?;
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    };
    write().with_context(|| format!("cannot write `{}`", path.display()))
}

/// Write `x` exactly (the shortest decimal that reads back to the same bits): positional for
/// 1e-4 ≤ |x| < 1e15 and zero, scientific otherwise (`1.4617991701357344e-30` rather than 46
/// digits of zeros). Both forms are Rust's shortest round-trip formatting (`{x}`, `{x:e}`),
/// written by [`crate::decimal`].
pub fn write_number(w: &mut impl Write, x: f64) -> std::io::Result<()> {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&a) {
        crate::decimal::write_display(w, x)
    } else {
        crate::decimal::write_exponential(w, x)
    }
}

/// Rows per row group of `timeseries.parquet`.
#[cfg(feature = "parquet")]
const ROW_GROUP: usize = 1 << 20;

/// Write `traj` as `timeseries.parquet` at `path` (see the module's docs).
#[cfg(feature = "parquet")]
fn write_parquet(path: &Path, traj: &Trajectory) -> Result<()> {
    use std::sync::Arc;

    use parquet::basic::{Compression, Encoding, Repetition, Type as PhysicalType, ZstdLevel};
    use parquet::data_type::DoubleType;
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::SerializedFileWriter;
    use parquet::schema::types::Type;

    let fields = traj
        .names
        .iter()
        .map(|name| {
            Type::primitive_type_builder(name, PhysicalType::DOUBLE)
                .with_repetition(Repetition::REQUIRED)
                .build()
                .map(Arc::new)
        })
        .collect::<parquet::errors::Result<Vec<_>>>()?;
    let schema = Arc::new(
        Type::group_type_builder("timeseries")
            .with_fields(fields)
            .build()?,
    );
    let props = WriterProperties::builder()
        .set_dictionary_enabled(false)
        .set_encoding(Encoding::BYTE_STREAM_SPLIT)
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(3)?))
        .set_max_row_group_row_count(Some(ROW_GROUP))
        .build();
    let write = || -> Result<()> {
        let file = std::fs::File::create(path)?;
        let mut writer = SerializedFileWriter::new(file, schema, Arc::new(props))?;
        let len = traj.len();
        let mut start = 0;
        while start < len || (len == 0 && start == 0) {
            let end = (start + ROW_GROUP).min(len);
            if crate::interrupt::requested().is_some() {
                anyhow::bail!("interrupted");
            }
            let mut group = writer.next_row_group()?;
            let mut j = 0;
            while let Some(mut w) = group.next_column()? {
                w.typed::<DoubleType>()
                    .write_batch(&traj.columns[j][start..end], None, None)?;
                w.close()?;
                j += 1;
            }
            group.close()?;
            if len == 0 {
                break;
            }
            start = end;
        }
        writer.close()?;
        Ok(())
    };
    write().with_context(|| format!("cannot write `{}`", path.display()))
}

/// `timeseries.npz`: one array per column, streamed to the file.
fn write_npz(path: &Path, traj: &Trajectory) -> Result<()> {
    let arrays: Vec<(&str, crate::npz::Array<'_>)> = traj
        .names
        .iter()
        .zip(&traj.columns)
        .map(|(n, c)| (n.as_str(), crate::npz::Array::Vector(c)))
        .collect();
    let write = || -> std::io::Result<()> {
        let mut w = BufWriter::with_capacity(1 << 16, File::create(path)?);
        crate::npz::write_archive(&mut w, &arrays)?;
        w.flush()
    };
    write().with_context(|| format!("cannot write `{}`", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trajectory() -> Trajectory {
        let t: Vec<f64> = (0..5000).map(|k| k as f64 * 1e-3).collect();
        let x: Vec<f64> = t.iter().map(|t| (7.0 * t).sin() * 1e-3).collect();
        Trajectory {
            names: vec!["t".into(), "ender_dy".into()],
            columns: vec![t, x],
        }
    }

    /// The members of a stored (uncompressed) ZIP, read from the central directory, each
    /// checked against its CRC.
    fn zip_members(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
        let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]) as usize;
        let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
        let end = bytes.len() - 22;
        assert_eq!(u32_at(end), 0x0605_4b50);
        let (count, mut p) = (u16_at(end + 10), u32_at(end + 16));
        let mut out = Vec::new();
        for _ in 0..count {
            assert_eq!(u32_at(p), 0x0201_4b50);
            let (crc, size, name_len) = (u32_at(p + 16), u32_at(p + 20), u16_at(p + 28));
            let local = u32_at(p + 42);
            let name = String::from_utf8(bytes[p + 46..p + 46 + name_len].to_vec()).unwrap();
            let start = local + 30 + u16_at(local + 26) + u16_at(local + 28);
            let data = bytes[start..start + size].to_vec();
            assert_eq!(crate::npz::crc32(&data) as usize, crc, "{name}");
            out.push((name, data));
            p += 46 + name_len;
        }
        out
    }

    #[test]
    fn npz_holds_every_column_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let traj = trajectory();
        write(dir.path(), &traj, Format::Npz).unwrap();
        let bytes = std::fs::read(dir.path().join("timeseries.npz")).unwrap();
        let members = zip_members(&bytes);
        assert_eq!(members.len(), 2);
        for ((name, data), (want, col)) in members.iter().zip(traj.names.iter().zip(&traj.columns))
        {
            assert_eq!(name, &format!("{want}.npy"));
            let header_len = u16::from_le_bytes([data[8], data[9]]) as usize;
            let header = std::str::from_utf8(&data[10..10 + header_len]).unwrap();
            assert!(
                header.contains("'descr': '<f8'") && header.contains("'shape': (5000,)"),
                "{header}"
            );
            let values: Vec<f64> = data[10 + header_len..]
                .chunks(8)
                .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
                .collect();
            assert_eq!(
                values.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                col.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
    }

    #[cfg(feature = "parquet")]
    #[test]
    fn parquet_holds_every_column_bit_for_bit() {
        use parquet::file::reader::{FileReader, SerializedFileReader};
        let dir = tempfile::tempdir().unwrap();
        let traj = trajectory();
        write(dir.path(), &traj, Format::Parquet).unwrap();
        let r =
            SerializedFileReader::new(File::open(dir.path().join("timeseries.parquet")).unwrap())
                .unwrap();
        let meta = r.metadata();
        assert_eq!(meta.file_metadata().num_rows(), 5000);
        let names: Vec<String> = meta
            .file_metadata()
            .schema_descr()
            .columns()
            .iter()
            .map(|c| c.name().to_string())
            .collect();
        assert_eq!(names, traj.names);
        let mut got = vec![Vec::new(); 2];
        for row in r.get_row_iter(None).unwrap() {
            let row = row.unwrap();
            for (j, (_, v)) in row.get_column_iter().enumerate() {
                match v {
                    parquet::record::Field::Double(x) => got[j].push(x.to_bits()),
                    other => panic!("{other:?}"),
                }
            }
        }
        for (g, c) in got.iter().zip(&traj.columns) {
            assert_eq!(g, &c.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        }
        // zstd is what was asked for
        let col = meta.row_group(0).column(1);
        assert!(
            matches!(col.compression(), parquet::basic::Compression::ZSTD(_)),
            "{:?}",
            col.compression()
        );
    }

    #[test]
    fn numbers_round_trip_exactly_in_both_forms() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1e-4,
            9.99e-5,
            1.4617991701357344e-30,
            -3.5e244,
            123456.789,
            1e15,
            f64::MIN_POSITIVE,
        ] {
            let mut b = Vec::new();
            write_number(&mut b, x).unwrap();
            let s = String::from_utf8(b).unwrap();
            assert_eq!(
                s.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{x} -> {s}"
            );
            assert!(s.len() <= 24, "{s}");
        }
    }
}
