//! Dense matrix–vector kernel for the FMUs' steps: `y = M w` over plain slices, with `M`
//! column-major in groups of four columns (one pass over `y` per group), each group touching
//! only a prefix of the rows (a dense matrix: all rows; a quasi-upper-triangular block:
//! `j + 2`). On x86-64 CPUs with AVX2 and FMA (detected at run time) the same loop is compiled
//! with those features enabled; otherwise the baseline (SSE2) build of it runs.
//!
//! Used by `vehicle-model` (the plant's fused exact step) and, as `vehicle_model::kernel`, by
//! `fmu-controller` (the controller in real Schur coordinates).

/// A matrix prepared for [`Fused::apply`]: column-major, `rows` × `cols` with `cols` padded to
/// a multiple of four by zero columns, and for each group of four columns the number of leading
/// rows it touches (entries below a column's own prefix inside that length are stored zeros).
#[derive(Debug, Clone, PartialEq)]
pub struct Fused {
    m: Vec<f64>,
    rows: usize,
    cols: usize,
    lens: Vec<usize>,
    simd: bool,
}

impl Fused {
    /// Builds `M` (`rows` × `cols`, `cols` padded up to a multiple of 4) from `entry(i, j)`,
    /// keeping in column `j` only its first `col_len(j)` rows (the rest are taken as zero).
    pub fn new(
        rows: usize,
        cols: usize,
        entry: impl Fn(usize, usize) -> f64,
        col_len: impl Fn(usize) -> usize,
    ) -> Self {
        let padded = cols.div_ceil(4) * 4;
        let mut m = vec![0.0; rows * padded];
        let mut lens = vec![0; padded / 4];
        for j in 0..cols {
            let len = col_len(j).min(rows);
            for (i, v) in m[j * rows..j * rows + len].iter_mut().enumerate() {
                *v = entry(i, j);
            }
            lens[j / 4] = lens[j / 4].max(len);
        }
        Fused {
            m,
            rows,
            cols: padded,
            lens,
            simd: simd_available(),
        }
    }

    /// Number of rows (the length of `y`).
    #[inline]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of columns including the zero padding (the length of `w`).
    #[inline]
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// `y = M w`; `w.len()` must be [`Fused::cols`] and `y.len()` [`Fused::rows`] (returns
    /// `false`, leaving `y` untouched, otherwise). No allocation. `#[inline]`: the check and the
    /// dispatch are inlined into the caller's loop also across crates.
    #[inline]
    pub fn apply(&self, w: &[f64], y: &mut [f64]) -> bool {
        if w.len() != self.cols || y.len() != self.rows {
            return false;
        }
        #[cfg(target_arch = "x86_64")]
        if self.simd {
            // SAFETY: `mv_avx2_fma` only requires the CPU to support AVX2 and FMA, which
            // `simd_available` checked at run time (`is_x86_feature_detected!`) when `self`
            // was built; the function itself is safe code (slices, no raw pointers).
            unsafe { mv_avx2_fma(&self.m, self.rows, &self.lens, w, y) };
            return true;
        }
        mv::<false>(&self.m, self.rows, &self.lens, w, y);
        true
    }
}

fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The baseline kernel compiled with AVX2 + FMA (fused multiply–adds).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn mv_avx2_fma(m: &[f64], rows: usize, lens: &[usize], w: &[f64], y: &mut [f64]) {
    mv::<true>(m, rows, lens, w, y)
}

/// `y = M w`, four columns per pass over `y`; `FMA` uses `mul_add` (only with hardware FMA).
#[inline(always)]
fn mv<const FMA: bool>(m: &[f64], rows: usize, lens: &[usize], w: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    if rows == 0 {
        return;
    }
    for ((blk, wj), &len) in m.chunks_exact(4 * rows).zip(w.chunks_exact(4)).zip(lens) {
        let &[w0, w1, w2, w3] = wj else {
            continue;
        };
        let len = len.min(rows).min(y.len());
        let (c0, r) = blk.split_at(rows);
        let (c1, r) = r.split_at(rows);
        let (c2, c3) = r.split_at(rows);
        let (c0, c1, c2, c3) = (&c0[..len], &c1[..len], &c2[..len], &c3[..len]);
        let y = &mut y[..len];
        for i in 0..len {
            y[i] = if FMA {
                c3[i].mul_add(
                    w3,
                    c2[i].mul_add(w2, c1[i].mul_add(w1, c0[i].mul_add(w0, y[i]))),
                )
            } else {
                y[i] + (w0 * c0[i] + w1 * c1[i]) + (w2 * c2[i] + w3 * c3[i])
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fused_matches_naive_product_with_prefixes() {
        let (rows, cols) = (9, 7);
        let entry = |i: usize, j: usize| ((i * 7 + j * 3) % 11) as f64 - 5.0;
        let col_len = |j: usize| (j + 2).min(rows);
        let f = Fused::new(rows, cols, entry, col_len);
        assert_eq!(f.cols(), 8);
        let mut w: Vec<f64> = (0..8).map(|j| 0.5 + j as f64).collect();
        w[7] = 0.0;
        let mut y = vec![0.0; rows];
        assert!(f.apply(&w, &mut y));
        for (i, yi) in y.iter().enumerate() {
            let e: f64 = (0..cols)
                .filter(|&j| i < col_len(j))
                .map(|j| entry(i, j) * w[j])
                .sum();
            assert!((yi - e).abs() < 1e-12, "{i}: {yi} {e}");
        }
        assert!(!f.apply(&w[..7], &mut y));
    }
}
