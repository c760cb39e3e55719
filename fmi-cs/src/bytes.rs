//! Little-endian byte encoding for FMU states (`fmi2SerializeFMUstate`).

/// A truncated or malformed buffer. This module sits below the model trait, so it has its
/// own error; the layer reports it as `ModelError::InvalidState` (a `From` conversion).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BytesError(pub String);

impl std::fmt::Display for BytesError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BytesError {}

fn invalid(reason: String) -> BytesError {
    BytesError(reason)
}

/// Appends values to a byte buffer.
pub trait ByteWrite {
    fn put_u8(&mut self, v: u8);
    fn put_u32(&mut self, v: u32);
    fn put_u64(&mut self, v: u64);
    fn put_f64(&mut self, v: f64);
    fn put_f64s(&mut self, v: &[f64]);
    fn put_str(&mut self, s: &str);
}

impl ByteWrite for Vec<u8> {
    fn put_u8(&mut self, v: u8) {
        self.push(v);
    }
    fn put_u32(&mut self, v: u32) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn put_u64(&mut self, v: u64) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn put_f64(&mut self, v: f64) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn put_f64s(&mut self, v: &[f64]) {
        self.put_u64(v.len() as u64);
        for x in v {
            self.put_f64(*x);
        }
    }
    fn put_str(&mut self, s: &str) {
        self.put_u64(s.len() as u64);
        self.extend_from_slice(s.as_bytes());
    }
}

/// Reads values written by [`ByteWrite`]; every read checks the remaining length (errors are
/// [`BytesError`]s).
#[derive(Debug)]
pub struct ByteReader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> ByteReader<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        ByteReader { data, pos: 0 }
    }

    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }

    pub fn take(&mut self, n: usize) -> Result<&'a [u8], BytesError> {
        if n > self.remaining() {
            return Err(invalid(format!(
                "state buffer truncated: needed {n} more bytes at offset {}, {} left",
                self.pos,
                self.remaining()
            )));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    pub fn u8(&mut self) -> Result<u8, BytesError> {
        Ok(self.take(1)?[0])
    }

    pub fn u32(&mut self) -> Result<u32, BytesError> {
        let mut b = [0u8; 4];
        b.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(b))
    }

    pub fn u64(&mut self) -> Result<u64, BytesError> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(b))
    }

    pub fn f64(&mut self) -> Result<f64, BytesError> {
        let mut b = [0u8; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(f64::from_le_bytes(b))
    }

    fn len(&mut self, elem: usize) -> Result<usize, BytesError> {
        let n = self.u64()?;
        let n =
            usize::try_from(n).map_err(|_| invalid("state buffer: length out of range".into()))?;
        if n.checked_mul(elem).is_none_or(|b| b > self.remaining()) {
            return Err(invalid(format!(
                "state buffer: a length of {n} exceeds the buffer"
            )));
        }
        Ok(n)
    }

    /// Reads a vector of f64 written by `put_f64s`, checking it has `expected` elements.
    pub fn f64s_into(&mut self, out: &mut [f64]) -> Result<(), BytesError> {
        let n = self.len(8)?;
        if n != out.len() {
            return Err(invalid(format!(
                "state buffer: expected {} values, found {n}",
                out.len()
            )));
        }
        for x in out.iter_mut() {
            *x = self.f64()?;
        }
        Ok(())
    }

    /// Reads a vector of f64 of any length.
    pub fn f64s(&mut self) -> Result<Vec<f64>, BytesError> {
        let n = self.len(8)?;
        (0..n).map(|_| self.f64()).collect()
    }

    pub fn str(&mut self) -> Result<String, BytesError> {
        let n = self.len(1)?;
        let b = self.take(n)?;
        String::from_utf8(b.to_vec()).map_err(|_| invalid("state buffer: invalid UTF-8".into()))
    }
}

/// FNV-1a 64-bit hash (used as a checksum of serialized states).
pub fn fnv1a(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in data {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() {
        let mut v = Vec::new();
        v.put_u32(7);
        v.put_f64s(&[1.5, -2.0]);
        v.put_str("abc");
        let mut r = ByteReader::new(&v);
        assert_eq!(r.u32().unwrap(), 7);
        assert_eq!(r.f64s().unwrap(), vec![1.5, -2.0]);
        assert_eq!(r.str().unwrap(), "abc");
        assert_eq!(r.remaining(), 0);
        let mut r = ByteReader::new(&v[..10]);
        r.u32().unwrap();
        assert!(matches!(
            r.f64s(),
            Err(BytesError(reason)) if reason.contains("truncated")
        ));
        // A huge length must not allocate or overflow.
        let mut w = Vec::new();
        w.put_u64(u64::MAX);
        assert!(matches!(
            ByteReader::new(&w).f64s(),
            Err(BytesError(reason)) if reason.contains("exceeds the buffer")
        ));
    }
}
