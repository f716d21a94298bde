//! Matrix products for the training loop through the `gemm` crate (candle's own kernels), called
//! once per product on whole batches: one safe function over row-major slices.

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

/// `out = a b`, or `out += a b` with `accumulate`; `out` is row-major, a's rows by b's columns.
///
/// # Panics
/// If the shapes do not agree: a bug in the caller, not an input error.
pub fn matmul(out: &mut [f32], a: Matrix, b: Matrix, accumulate: bool) {
    let ((m, k), (k_b, n)) = (a.shape(), b.shape());
    assert_eq!(k, k_b, "({m}x{k}) times ({k_b}x{n})");
    assert!(out.len() >= m * n, "a {m}x{n} product into {} values", out.len());
    let ((a_rs, a_cs), (b_rs, b_cs)) = (a.strides(), b.strides());
    #[allow(unsafe_code)]
    // SAFETY: the asserts above keep every index gemm forms (row * row stride + column * column
    // stride, within the shapes) inside the three slices; `out` is borrowed mutably, so it
    // aliases neither input.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            out.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.values.as_ptr(),
            a_cs,
            a_rs,
            b.values.as_ptr(),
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
