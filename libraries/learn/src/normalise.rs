//! Min-max normalisation of every input and output to [0, 1]; the statistics travel with the model.

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MinMax {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

impl MinMax {
    /// The per-column range of `rows` (each of the same length).
    pub fn fit<R: AsRef<[f64]>>(rows: impl IntoIterator<Item = R>) -> Self {
        let mut min: Vec<f64> = Vec::new();
        let mut max: Vec<f64> = Vec::new();
        for row in rows {
            let row = row.as_ref();
            if min.is_empty() {
                min = row.to_vec();
                max = row.to_vec();
            }
            for (i, value) in row.iter().enumerate() {
                min[i] = min[i].min(*value);
                max[i] = max[i].max(*value);
            }
        }
        Self { min, max }
    }

    /// A column that never varies maps to 0 and back to its value.
    fn span(&self, i: usize) -> f64 {
        let span = self.max[i] - self.min[i];
        if span > 0.0 {
            span
        } else {
            1.0
        }
    }

    pub fn apply(&self, i: usize, value: f64) -> f64 {
        (value - self.min[i]) / self.span(i)
    }

    pub fn invert(&self, i: usize, value: f64) -> f64 {
        value * self.span(i) + self.min[i]
    }

    /// [`Self::invert`], bounded to the fitted range of column `i` (exactly its min and max).
    pub fn invert_within(&self, i: usize, value: f64) -> f64 {
        self.invert(i, value).clamp(self.min[i], self.max[i].max(self.min[i]))
    }

    pub fn len(&self) -> usize {
        self.min.len()
    }

    pub fn is_empty(&self) -> bool {
        self.min.is_empty()
    }
}
