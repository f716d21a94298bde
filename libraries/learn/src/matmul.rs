//! Matrix products for the training loop through the `gemm` crate (candle's own kernels), called
//! on whole batches, once per product or per [`K_BLOCK`] of a long sum: one safe function over
//! row-major slices.

/// A row-major matrix of `rows` x `columns` in `values`, read as it is or transposed.
#[derive(Clone, Copy, Debug)]
pub struct Matrix<'a> {
    values: &'a [f32],
    rows: usize,
    columns: usize,
    transposed: bool,
}

impl<'a> Matrix<'a> {
    /// The first `rows` x `columns` values of `values`.
    ///
    /// # Panics
    /// If `values` holds fewer: a bug in the caller's shapes, not an input error.
    pub fn new(values: &'a [f32], rows: usize, columns: usize) -> Self {
        assert!(values.len() >= rows * columns, "a {rows}x{columns} matrix in {} values", values.len());
        Self { values, rows, columns, transposed: false }
    }

    /// The same values read as the transpose.
    pub fn t(self) -> Self {
        Self { transposed: !self.transposed, ..self }
    }

    /// (rows, columns) as read.
    fn shape(&self) -> (usize, usize) {
        if self.transposed {
            (self.columns, self.rows)
        } else {
            (self.rows, self.columns)
        }
    }

    /// (row stride, column stride) as read.
    fn strides(&self) -> (isize, isize) {
        let columns = self.columns as isize;
        if self.transposed {
            (1, columns)
        } else {
            (columns, 1)
        }
    }
}

/// The longest sum one call into gemm is given. gemm cuts a longer one into blocks sized by the
/// CPU's L1 cache (512 or more), so the weight gradients, sums over thousands of rows, would
/// round differently from one CPU to another. Cut here, as gemm cuts (the fewest blocks of at most
/// this many, of equal size), the blocks are the same on every machine, and so are the bits.
pub const K_BLOCK: usize = 512;

/// `out = a b`, or `out += a b` with `accumulate`; `out` is row-major, a's rows by b's columns.
///
/// # Panics
/// If the shapes do not agree: a bug in the caller, not an input error.
pub fn matmul(out: &mut [f32], a: Matrix, b: Matrix, accumulate: bool) {
    let ((m, k), (k_b, n)) = (a.shape(), b.shape());
    assert_eq!(k, k_b, "({m}x{k}) times ({k_b}x{n})");
    assert!(out.len() >= m * n, "a {m}x{n} product into {} values", out.len());
    let block = k.div_ceil(k.div_ceil(K_BLOCK).max(1)).max(1);
    let mut depth = 0;
    loop {
        let depth_block = block.min(k - depth);
        gemm_block(out, (a, b), (m, n), (depth, depth_block), accumulate || depth > 0);
        depth += depth_block;
        if depth >= k {
            return;
        }
    }
}

/// `out (+)= a[.., depth..] b[depth.., ..]` over `depth_block` of the sum, in one call into gemm.
fn gemm_block(
    out: &mut [f32],
    (a, b): (Matrix, Matrix),
    (m, n): (usize, usize),
    (depth, depth_block): (usize, usize),
    accumulate: bool,
) {
    let ((a_rs, a_cs), (b_rs, b_cs)) = (a.strides(), b.strides());
    let (a_start, b_start) = (depth * a_cs.unsigned_abs(), depth * b_rs.unsigned_abs());
    #[allow(unsafe_code)]
    // SAFETY: `matmul`'s asserts keep every index gemm forms (row * row stride + column * column
    // stride, within the shapes) inside the three slices, and a block starts `depth` columns into
    // a and `depth` rows into b, whose indices past it are those same indices; `out` is borrowed
    // mutably, so it aliases neither input.
    unsafe {
        gemm::gemm(
            m,
            n,
            depth_block,
            out.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.values[a_start..].as_ptr(),
            a_cs,
            a_rs,
            b.values[b_start..].as_ptr(),
            b_cs,
            b_rs,
            1.0,
            1.0,
            false,
            false,
            false,
            gemm::Parallelism::None,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row-major rows x columns matrix of small integers, so that every sum is exact in f32.
    fn integers(rows: usize, columns: usize, seed: usize) -> Vec<f32> {
        (0..rows * columns).map(|i| ((i * 7 + seed * 13) % 11) as f32 - 5.0).collect()
    }

    /// The product of `a` (m x k as read) and `b` (k x n as read) one term at a time.
    fn naive(a: &[f32], a_t: bool, b: &[f32], b_t: bool, (m, k, n): (usize, usize, usize)) -> Vec<f32> {
        let at = |i: usize, l: usize| if a_t { a[l * m + i] } else { a[i * k + l] };
        let bt = |l: usize, j: usize| if b_t { b[j * k + l] } else { b[l * n + j] };
        (0..m * n).map(|ij| (0..k).map(|l| at(ij / n, l) * bt(l, ij % n)).sum()).collect()
    }

    /// Sums longer than one block, each way round, from zero and accumulated onto what is there.
    #[test]
    fn long_sums_cut_into_blocks_equal_the_whole_product() {
        let (m, n) = (9, 7);
        for k in [K_BLOCK - 1, K_BLOCK, K_BLOCK + 1, 3 * K_BLOCK - 5] {
            for (a_t, b_t) in [(false, false), (true, false), (false, true), (true, true)] {
                let (a, b) = (integers(m, k, 1), integers(k, n, 2));
                let a_read = if a_t { Matrix::new(&a, k, m).t() } else { Matrix::new(&a, m, k) };
                let b_read = if b_t { Matrix::new(&b, n, k).t() } else { Matrix::new(&b, k, n) };
                let expected = naive(&a, a_t, &b, b_t, (m, k, n));
                let mut out = vec![f32::NAN; m * n];
                matmul(&mut out, a_read, b_read, false);
                assert_eq!(out, expected, "k {k}, transposed {a_t} {b_t}");
                matmul(&mut out, a_read, b_read, true);
                let doubled: Vec<f32> = expected.iter().map(|v| 2.0 * v).collect();
                assert_eq!(out, doubled, "k {k}, transposed {a_t} {b_t}, accumulated");
            }
        }
    }
}
