//! NumPy `.npz` archives: an uncompressed ZIP of `.npy` files, readable by `numpy.load`.
//!
//! `.npy` version 1.0 (NumPy's `format.py`): the magic `\x93NUMPY`, version 1.0, a
//! little-endian u16 header length, an ASCII Python dict `{'descr': …, 'fortran_order': False,
//! 'shape': (…), }` padded with spaces and ended by `\n` so that the data start at a multiple
//! of 64 bytes, then the data in C order: `<f8` (little-endian f64) for matrices, `<U{n}`
//! (UTF-32LE, zero-padded to n characters) for names. The ZIP (PKWARE APPNOTE 6.3) stores each
//! member without compression, with its CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320).

use std::io::Write;

/// One array of an archive.
pub enum Array<'a> {
    /// A row-major matrix of `rows` × `cols` f64.
    Matrix {
        rows: usize,
        cols: usize,
        data: &'a [f64],
    },
    /// A 1-D array of f64 (one column of a time series).
    Vector(&'a [f64]),
    /// A 1-D array of strings.
    Strings(&'a [String]),
}

impl Array<'_> {
    /// The `.npy` header (magic, version, length, dict) and the data bytes of the array, as
    /// chunks (the f64 data are converted a block at a time, so no copy of a column is held).
    fn npy(&self) -> (Vec<u8>, Data<'_>) {
        let (descr, shape, data) = match self {
            Array::Matrix { rows, cols, data } => (
                "<f8".to_string(),
                format!("({rows}, {cols})"),
                Data::Floats(data),
            ),
            Array::Vector(data) => (
                "<f8".to_string(),
                format!("({},)", data.len()),
                Data::Floats(data),
            ),
            Array::Strings(names) => {
                let width = names
                    .iter()
                    .map(|s| s.chars().count())
                    .max()
                    .unwrap_or(0)
                    .max(1);
                let mut data = Vec::with_capacity(names.len() * width * 4);
                for s in names.iter() {
                    let n = s.chars().count();
                    for c in s.chars().chain(std::iter::repeat_n('\0', width - n)) {
                        data.extend_from_slice(&(c as u32).to_le_bytes());
                    }
                }
                (
                    format!("<U{width}"),
                    format!("({},)", names.len()),
                    Data::Bytes(data),
                )
            }
        };
        let mut header =
            format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
        // magic (6) + version (2) + length (2) + header + '\n' ≡ 0 (mod 64)
        let pad = (64 - (10 + header.len() + 1) % 64) % 64;
        header.push_str(&" ".repeat(pad));
        header.push('\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        (out, data)
    }
}

/// The data of one `.npy` member.
enum Data<'a> {
    /// f64, written little-endian.
    Floats(&'a [f64]),
    /// Bytes as they are.
    Bytes(Vec<u8>),
}

impl Data<'_> {
    /// Number of bytes.
    fn len(&self) -> usize {
        match self {
            Data::Floats(x) => 8 * x.len(),
            Data::Bytes(b) => b.len(),
        }
    }

    /// Call `f` with the bytes, a block at a time.
    fn chunks(&self, f: &mut dyn FnMut(&[u8]) -> std::io::Result<()>) -> std::io::Result<()> {
        match self {
            Data::Bytes(b) => f(b),
            Data::Floats(x) => {
                let mut block = Vec::with_capacity(8 * 4096);
                for c in x.chunks(4096) {
                    block.clear();
                    block.extend(c.iter().flat_map(|v| v.to_le_bytes()));
                    f(&block)?;
                }
                Ok(())
            }
        }
    }
}

/// The CRC-32 (IEEE) table of the reflected polynomial 0xEDB88320, one entry per byte value.
const CRC_TABLE: [u32; 256] = {
    let mut table = [0u32; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u32;
        let mut k = 0;
        while k < 8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
            k += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
};

/// A running CRC-32 (IEEE): start with `!0`, [`crc32_update`] each block, finish with `!`.
fn crc32_update(mut crc: u32, bytes: &[u8]) -> u32 {
    for &b in bytes {
        crc = CRC_TABLE[((crc ^ u32::from(b)) & 0xFF) as usize] ^ (crc >> 8);
    }
    crc
}

/// CRC-32 (IEEE) of `bytes`.
#[cfg(test)]
pub fn crc32(bytes: &[u8]) -> u32 {
    !crc32_update(!0, bytes)
}

/// The bytes of an `.npz` archive holding `arrays` as `NAME.npy`.
pub fn archive(arrays: &[(&str, Array<'_>)]) -> Vec<u8> {
    let mut out = Vec::new();
    write_archive(&mut out, arrays).expect("writing to memory cannot fail");
    out
}

/// Too big for a ZIP without its 64-bit extension (4 GiB or 65 535 members).
fn too_big() -> std::io::Error {
    std::io::Error::other("the archive would exceed the 4 GiB of a ZIP32 file")
}

/// Write an `.npz` archive holding `arrays` as `NAME.npy` to `w`, streaming: each member's
/// CRC is computed in a first pass over its data, then the member is written.
pub fn write_archive(w: &mut impl Write, arrays: &[(&str, Array<'_>)]) -> std::io::Result<()> {
    let mut central = Vec::new();
    let mut offset: u64 = 0;
    if arrays.len() > usize::from(u16::MAX) {
        return Err(too_big());
    }
    for (name, array) in arrays {
        let file = format!("{name}.npy");
        let (header, data) = array.npy();
        let mut crc = crc32_update(!0, &header);
        data.chunks(&mut |b| {
            crc = crc32_update(crc, b);
            Ok(())
        })?;
        let crc = !crc;
        let size = u32::try_from(header.len() + data.len()).map_err(|_| too_big())?;
        let local = u32::try_from(offset).map_err(|_| too_big())?;
        // the fields shared by the local header and the central directory, from "version
        // needed": version 2.0, no flags, stored, 1980-01-01 00:00, CRC, sizes, name length
        let mut common = Vec::new();
        for v in [20u16, 0, 0, 0, 0x21] {
            common.extend_from_slice(&v.to_le_bytes());
        }
        common.extend_from_slice(&crc.to_le_bytes());
        common.extend_from_slice(&size.to_le_bytes());
        common.extend_from_slice(&size.to_le_bytes());
        common.extend_from_slice(&(file.len() as u16).to_le_bytes());
        common.extend_from_slice(&0u16.to_le_bytes());
        // local file header, name, data
        w.write_all(&0x0403_4b50u32.to_le_bytes())?;
        w.write_all(&common)?;
        w.write_all(file.as_bytes())?;
        w.write_all(&header)?;
        data.chunks(&mut |b| w.write_all(b))?;
        offset += (4 + common.len() + file.len()) as u64 + u64::from(size);
        // central directory entry: made by 2.0, the common fields, no comment, disk 0, no
        // attributes, the local header's offset, the name
        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&20u16.to_le_bytes());
        central.extend_from_slice(&common);
        for v in [0u16, 0, 0] {
            central.extend_from_slice(&v.to_le_bytes());
        }
        central.extend_from_slice(&0u32.to_le_bytes());
        central.extend_from_slice(&local.to_le_bytes());
        central.extend_from_slice(file.as_bytes());
    }
    let cd_offset = u32::try_from(offset).map_err(|_| too_big())?;
    let cd_size = u32::try_from(central.len()).map_err(|_| too_big())?;
    w.write_all(&central)?;
    // end of central directory
    w.write_all(&0x0605_4b50u32.to_le_bytes())?;
    for v in [0u16, 0, arrays.len() as u16, arrays.len() as u16] {
        w.write_all(&v.to_le_bytes())?;
    }
    w.write_all(&cd_size.to_le_bytes())?;
    w.write_all(&cd_offset.to_le_bytes())?;
    w.write_all(&0u16.to_le_bytes())
}

/// Write `bytes` to `path` atomically (a temporary sibling renamed into place).
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let result = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_of_the_check_string() {
        // the standard check value of CRC-32/ISO-HDLC
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn npy_data_start_at_a_multiple_of_64() {
        let names = vec!["theta1".to_string(), "ender_dx".to_string()];
        for a in [
            Array::Matrix {
                rows: 2,
                cols: 3,
                data: &[1.0; 6],
            },
            Array::Strings(&names),
        ] {
            let (b, _) = a.npy();
            let len = u16::from_le_bytes([b[8], b[9]]) as usize;
            assert_eq!(b.len(), 10 + len);
            assert_eq!((10 + len) % 64, 0);
            assert_eq!(b[9 + len], b'\n');
        }
    }
}
