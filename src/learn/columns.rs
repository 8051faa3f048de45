//! Samples stored by columns, the layout the EM and k-means share.

/// The samples by columns (`v[a·n + s]` = x_s[a]), so that the EM's loops run over samples in
/// memory order and the compiler vectorises them.
pub(crate) struct Columns {
    d: usize,
    n: usize,
    v: Vec<f64>,
}

impl Columns {
    /// `x` (n × d, row-major) by columns.
    pub(crate) fn new(x: &[f64], d: usize) -> Self {
        let n = x.len() / d;
        let mut v = vec![0.0; n * d];
        for (s, row) in x.chunks_exact(d).enumerate() {
            for (a, &val) in row.iter().enumerate() {
                v[a * n + s] = val;
            }
        }
        Self { d, n, v }
    }

    /// Column `a`: x_s[a] for every sample s.
    #[inline]
    pub(crate) fn col(&self, a: usize) -> &[f64] {
        &self.v[a * self.n..(a + 1) * self.n]
    }

    /// Samples n.
    pub(crate) fn n(&self) -> usize {
        self.n
    }

    /// Dimension d.
    pub(crate) fn d(&self) -> usize {
        self.d
    }
}
