//! A minimal writer (and header reader, for tests and checks) of NumPy's
//! `.npy` format, version 1.0.
//!
//! Layout: the magic `\x93NUMPY`, version bytes `1 0`, a little-endian `u16`
//! header length, then an ASCII Python dict literal
//! `{'descr': '<f4', 'fortran_order': False, 'shape': (N, D), }` padded with
//! spaces and ending in `\n` so that the data starts at a multiple of 64
//! bytes, then the raw C-order (row-major, last index fastest) data.
//!
//! [`NpyWriter`] streams the data and reserves a fixed-size header
//! ([`HEADER_BYTES`]) that [`NpyWriter::finish`] rewrites with the final
//! shape, so arrays whose length is only known at the end (skipped scenes)
//! never have to be held in memory. `numpy.load(path, mmap_mode="r")` maps
//! the files without reading them.

use std::fs::File;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::Path;

/// Total bytes of magic + version + length + dict (+ padding): data starts
/// at this offset, a multiple of 64.
pub const HEADER_BYTES: usize = 128;

const MAGIC: &[u8; 6] = b"\x93NUMPY";

/// An element type this writer supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dtype {
    /// `|u1`
    U8,
    /// `<f4`
    F32,
    /// `<i4`
    I32,
    /// `<i8`
    I64,
    /// `<u8` (unsigned 64-bit)
    U64,
}

impl Dtype {
    /// The NumPy `descr` string.
    pub fn descr(self) -> &'static str {
        match self {
            Dtype::U8 => "|u1",
            Dtype::F32 => "<f4",
            Dtype::I32 => "<i4",
            Dtype::I64 => "<i8",
            Dtype::U64 => "<u8",
        }
    }

    /// Bytes per element.
    pub fn size(self) -> usize {
        match self {
            Dtype::U8 => 1,
            Dtype::F32 | Dtype::I32 => 4,
            Dtype::I64 | Dtype::U64 => 8,
        }
    }
}

/// The full header (magic … newline) for `dtype` and `shape`, padded to
/// `total` bytes; `None` when the dict does not fit or `total` is not a
/// multiple of 64.
pub fn header(dtype: Dtype, shape: &[usize], total: usize) -> Option<Vec<u8>> {
    if !total.is_multiple_of(64) || total < 16 || total - 10 > u16::MAX as usize {
        return None;
    }
    let dims = match shape.len() {
        0 => "()".to_string(),
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let dict = format!(
        "{{'descr': '{}', 'fortran_order': False, 'shape': {}, }}",
        dtype.descr(),
        dims
    );
    // 10 bytes of preamble, the dict, padding, one '\n'.
    if 10 + dict.len() + 1 > total {
        return None;
    }
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&((total - 10) as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out.resize(total - 1, b' ');
    out.push(b'\n');
    Some(out)
}

/// The smallest multiple of 64 that holds the header of `dtype`/`shape`.
fn compact_header(dtype: Dtype, shape: &[usize]) -> Vec<u8> {
    let mut total = 64;
    loop {
        if let Some(h) = header(dtype, shape, total) {
            return h;
        }
        total += 64;
    }
}

/// Writes a whole in-memory array (`data.len()` must be the product of
/// `shape` times the element size; checked).
pub fn write_array(path: &Path, dtype: Dtype, shape: &[usize], data: &[u8]) -> io::Result<()> {
    let elems: usize = shape.iter().product();
    if elems * dtype.size() != data.len() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{}: {} bytes do not match shape {shape:?} of {}",
                path.display(),
                data.len(),
                dtype.descr()
            ),
        ));
    }
    let mut f = BufWriter::new(File::create(path)?);
    f.write_all(&compact_header(dtype, shape))?;
    f.write_all(data)?;
    f.flush()
}

/// Little-endian bytes of `f32` values.
pub fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Little-endian bytes of `i64` values.
pub fn i64_bytes(v: &[i64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Little-endian bytes of `i32` values.
pub fn i32_bytes(v: &[i32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// Little-endian bytes of `u64` values.
pub fn u64_bytes(v: &[u64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// A streaming `.npy` writer whose leading dimension is fixed at the end.
pub struct NpyWriter {
    file: BufWriter<File>,
    dtype: Dtype,
    /// Shape of one row (everything after the leading dimension).
    row_shape: Vec<usize>,
    bytes: usize,
}

impl NpyWriter {
    /// Creates `path` with a placeholder header.
    pub fn create(path: &Path, dtype: Dtype, row_shape: &[usize]) -> io::Result<Self> {
        let mut file = BufWriter::new(File::create(path)?);
        file.write_all(&[b' '; HEADER_BYTES])?;
        Ok(Self {
            file,
            dtype,
            row_shape: row_shape.to_vec(),
            bytes: 0,
        })
    }

    /// Appends raw element bytes (little-endian).
    pub fn write(&mut self, data: &[u8]) -> io::Result<()> {
        self.bytes += data.len();
        self.file.write_all(data)
    }

    /// Writes the final header; the leading dimension is derived from the
    /// bytes written, which must be whole rows.
    pub fn finish(mut self) -> io::Result<usize> {
        let row: usize = self.row_shape.iter().product::<usize>() * self.dtype.size();
        if row == 0 || !self.bytes.is_multiple_of(row) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                "npy: bytes written are not whole rows",
            ));
        }
        let n = self.bytes / row;
        let mut shape = vec![n];
        shape.extend_from_slice(&self.row_shape);
        let h = header(self.dtype, &shape, HEADER_BYTES).ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidData, "npy: header does not fit")
        })?;
        self.file.flush()?;
        let mut f = self.file.into_inner().map_err(|e| e.into_error())?;
        f.seek(SeekFrom::Start(0))?;
        f.write_all(&h)?;
        f.flush()?;
        Ok(n)
    }
}

/// A parsed `.npy` v1.0 header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Header {
    /// The `descr` value, e.g. `<f4`.
    pub descr: String,
    /// The `fortran_order` value.
    pub fortran_order: bool,
    /// The shape.
    pub shape: Vec<usize>,
    /// Offset of the data (magic … newline), a multiple of 64.
    pub data_offset: usize,
}

/// Parses (strictly) a v1.0 header as this module writes it; `None` when
/// anything is off (magic, version, length, alignment, dict keys).
pub fn parse_header(bytes: &[u8]) -> Option<Header> {
    if bytes.len() < 10 || &bytes[..6] != MAGIC || bytes[6] != 1 || bytes[7] != 0 {
        return None;
    }
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let end = 10 + len;
    if bytes.len() < end || !end.is_multiple_of(64) || bytes[end - 1] != b'\n' {
        return None;
    }
    let dict = std::str::from_utf8(&bytes[10..end]).ok()?.trim_end();
    let dict = dict.strip_prefix('{')?.strip_suffix('}')?;
    let descr = dict
        .split("'descr': '")
        .nth(1)?
        .split('\'')
        .next()?
        .to_string();
    let fortran = dict.split("'fortran_order': ").nth(1)?;
    let fortran_order = if fortran.starts_with("False") {
        false
    } else if fortran.starts_with("True") {
        true
    } else {
        return None;
    };
    let shape_str = dict.split("'shape': (").nth(1)?.split(')').next()?;
    let shape = shape_str
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().ok())
        .collect::<Option<Vec<usize>>>()?;
    Some(Header {
        descr,
        fortran_order,
        shape,
        data_offset: end,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_layout_and_alignment() {
        // The dict needs 61 bytes here, so 64 in total is too small.
        assert!(header(Dtype::F32, &[3, 2], 64).is_none());
        let h = header(Dtype::F32, &[3, 2], 128).unwrap();
        assert_eq!(h.len(), 128);
        assert_eq!(&h[..8], b"\x93NUMPY\x01\x00");
        assert_eq!(u16::from_le_bytes([h[8], h[9]]), 118);
        let p = parse_header(&h).unwrap();
        assert_eq!(p.descr, "<f4");
        assert!(!p.fortran_order);
        assert_eq!(p.shape, vec![3, 2]);
        assert_eq!(p.data_offset, 128);
        let one = compact_header(Dtype::I64, &[9]);
        let text = std::str::from_utf8(&one[10..]).unwrap();
        assert!(text.contains("'shape': (9,)"), "{text}");
        assert_eq!(parse_header(&one).unwrap().shape, vec![9]);
        assert!(header(Dtype::U8, &[1], 63).is_none());
        assert!(header(Dtype::U8, &[usize::MAX; 8], 64).is_none());
        assert!(parse_header(b"\x93NUMPY\x02\x00").is_none());
    }

    #[test]
    fn streaming_writer_round_trip() {
        let dir = std::env::temp_dir().join(format!("rrtformer-npy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.npy");
        let mut w = NpyWriter::create(&path, Dtype::U8, &[2, 3]).unwrap();
        w.write(&[1, 2, 3, 4, 5, 6]).unwrap();
        w.write(&[7, 8, 9, 10, 11, 12]).unwrap();
        assert_eq!(w.finish().unwrap(), 2);
        let bytes = std::fs::read(&path).unwrap();
        let h = parse_header(&bytes).unwrap();
        assert_eq!(h.shape, vec![2, 2, 3]);
        assert_eq!(h.descr, "|u1");
        assert_eq!(h.data_offset, HEADER_BYTES);
        assert_eq!(
            &bytes[HEADER_BYTES..],
            &[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
        );
        let mut bad = NpyWriter::create(&path, Dtype::F32, &[2]).unwrap();
        bad.write(&[0; 4]).unwrap();
        assert!(bad.finish().is_err());
        assert!(write_array(&path, Dtype::F32, &[2], &[0; 7]).is_err());
        write_array(&path, Dtype::F32, &[2], &f32_bytes(&[1.0, 2.0])).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let h = parse_header(&bytes).unwrap();
        assert_eq!(h.shape, vec![2]);
        assert_eq!(bytes.len(), h.data_offset + 8);
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Cross-check with numpy itself when it is installed (skipped otherwise).
    #[test]
    fn numpy_reads_it_when_available() {
        let has_numpy = std::process::Command::new("python3")
            .args(["-c", "import numpy"])
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
        if !has_numpy {
            return;
        }
        let dir = std::env::temp_dir().join(format!("rrtformer-npy-np-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("b.npy");
        let mut w = NpyWriter::create(&path, Dtype::F32, &[2]).unwrap();
        w.write(&f32_bytes(&[0.5, 1.5, 2.5, 3.5])).unwrap();
        w.finish().unwrap();
        let script = format!(
            "import numpy as np; a = np.load({:?}, mmap_mode='r'); \
             assert a.shape == (2, 2) and a.dtype == np.float32 and float(a[1, 1]) == 3.5",
            path.display().to_string()
        );
        let ok = std::process::Command::new("python3")
            .args(["-c", &script])
            .status()
            .unwrap()
            .success();
        std::fs::remove_dir_all(&dir).ok();
        assert!(ok, "numpy rejected the file");
    }
}
