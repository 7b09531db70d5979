//! Dense LU with partial pivoting for the solver's N×N blocks (row-major).

/// An LU factorisation P A = L U of a square matrix.
pub struct Lu {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
}

impl Lu {
    /// Factorises the row-major `a` (n×n). A zero pivot (a singular block) is
    /// replaced by a tiny one: the blocks of the transfer problem are
    /// diagonally dominant, so this only guards against NaN.
    pub fn new(mut a: Vec<f64>, n: usize) -> Self {
        let mut perm: Vec<usize> = (0..n).collect();
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in k + 1..n {
                let v = a[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
                perm.swap(k, p);
            }
            let mut piv = a[k * n + k];
            if piv.abs() < 1e-300 {
                piv = 1e-300;
                a[k * n + k] = piv;
            }
            for i in k + 1..n {
                let f = a[i * n + k] / piv;
                a[i * n + k] = f;
                if f != 0.0 {
                    let (top, bottom) = a.split_at_mut(i * n);
                    let rk = &top[k * n + k + 1..k * n + n];
                    let ri = &mut bottom[k + 1..n];
                    for (x, y) in ri.iter_mut().zip(rk) {
                        *x -= f * y;
                    }
                }
            }
        }
        Self { n, lu: a, perm }
    }

    /// Solves A x = b in place.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        let mut x: Vec<f64> = self.perm.iter().map(|&p| b[p]).collect();
        for i in 0..n {
            let mut s = x[i];
            for j in 0..i {
                s -= self.lu[i * n + j] * x[j];
            }
            x[i] = s;
        }
        for i in (0..n).rev() {
            let mut s = x[i];
            for j in i + 1..n {
                s -= self.lu[i * n + j] * x[j];
            }
            x[i] = s / self.lu[i * n + i];
        }
        b.copy_from_slice(&x);
    }

    /// Solves A X = B for the row-major n×m `b` in place (row operations on
    /// whole rows of B: the inner loops run over its contiguous columns).
    pub fn solve_matrix(&self, b: &mut [f64], m: usize) {
        let n = self.n;
        let mut x = vec![0.0; n * m];
        for (i, &p) in self.perm.iter().enumerate() {
            x[i * m..(i + 1) * m].copy_from_slice(&b[p * m..(p + 1) * m]);
        }
        for i in 1..n {
            let (done, rest) = x.split_at_mut(i * m);
            let row = &mut rest[..m];
            for j in 0..i {
                let l = self.lu[i * n + j];
                if l != 0.0 {
                    for (r, d) in row.iter_mut().zip(&done[j * m..(j + 1) * m]) {
                        *r -= l * d;
                    }
                }
            }
        }
        for i in (0..n).rev() {
            let (head, tail) = x.split_at_mut((i + 1) * m);
            let row = &mut head[i * m..];
            for j in i + 1..n {
                let u = self.lu[i * n + j];
                if u != 0.0 {
                    for (r, d) in row.iter_mut().zip(&tail[(j - i - 1) * m..(j - i) * m]) {
                        *r -= u * d;
                    }
                }
            }
            let inv = 1.0 / self.lu[i * n + i];
            for r in row.iter_mut() {
                *r *= inv;
            }
        }
        b.copy_from_slice(&x);
    }

    /// Y with Y A = B for the row-major `rows`×n `b`: B A⁻¹, without forming A⁻¹.
    /// With P A = L U, Y Pᵀ L U = B: U and L are solved from the right (as
    /// column operations, done here on the transposes so that the inner loops
    /// run over the contiguous `rows`), then the columns are permuted back.
    pub fn solve_left(&self, b: &[f64], rows: usize) -> Vec<f64> {
        let n = self.n;
        // t[j * rows + r] = B[r][j]: row j of Bᵀ.
        let mut t = vec![0.0; n * rows];
        for r in 0..rows {
            for j in 0..n {
                t[j * rows + r] = b[r * n + j];
            }
        }
        // Uᵀ W = Bᵀ (forward: Uᵀ is lower triangular).
        for j in 0..n {
            let (done, rest) = t.split_at_mut(j * rows);
            let row = &mut rest[..rows];
            for i in 0..j {
                let u = self.lu[i * n + j];
                if u != 0.0 {
                    for (x, d) in row.iter_mut().zip(&done[i * rows..(i + 1) * rows]) {
                        *x -= u * d;
                    }
                }
            }
            let inv = 1.0 / self.lu[j * n + j];
            for x in row.iter_mut() {
                *x *= inv;
            }
        }
        // Lᵀ Z = W (backward: Lᵀ is unit upper triangular).
        for j in (0..n).rev() {
            let (head, tail) = t.split_at_mut((j + 1) * rows);
            let row = &mut head[j * rows..];
            for i in j + 1..n {
                let l = self.lu[i * n + j];
                if l != 0.0 {
                    for (x, d) in row.iter_mut().zip(&tail[(i - j - 1) * rows..(i - j) * rows]) {
                        *x -= l * d;
                    }
                }
            }
        }
        // Y = Z P: column perm[i] of Y is column i of Z.
        let mut y = vec![0.0; rows * n];
        for (i, &p) in self.perm.iter().enumerate() {
            for r in 0..rows {
                y[r * n + p] = t[i * rows + r];
            }
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system() {
        let a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3).map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum()).collect();
        Lu::new(a, 3).solve(&mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
    }

    #[test]
    fn solves_a_matrix_right_hand_side_as_its_columns_one_by_one() {
        let n = 7;
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let a: Vec<f64> = (0..n * n).map(|_| next()).collect();
        let m = 5;
        let b: Vec<f64> = (0..n * m).map(|_| next()).collect();
        let lu = Lu::new(a.clone(), n);
        let mut x = b.clone();
        lu.solve_matrix(&mut x, m);
        for c in 0..m {
            let mut col: Vec<f64> = (0..n).map(|i| b[i * m + c]).collect();
            lu.solve(&mut col);
            for i in 0..n {
                assert!((x[i * m + c] - col[i]).abs() < 1e-12, "column {c} row {i}");
                // And A x = b itself.
                let r: f64 = (0..n).map(|j| a[i * n + j] * x[j * m + c]).sum();
                assert!((r - b[i * m + c]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn solves_from_the_left_with_pivoting() {
        let n = 9;
        let mut seed = 987654321u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        // Small diagonal: partial pivoting has to reorder the rows.
        let a: Vec<f64> = (0..n * n).map(|i| if i % (n + 1) == 0 { 0.01 * next() } else { next() }).collect();
        let rows = 4;
        let b: Vec<f64> = (0..rows * n).map(|_| next()).collect();
        let lu = Lu::new(a.clone(), n);
        assert!(lu.perm.iter().enumerate().any(|(i, &p)| i != p), "the test matrix must pivot");
        let y = lu.solve_left(&b, rows);
        for r in 0..rows {
            for j in 0..n {
                let ya: f64 = (0..n).map(|i| y[r * n + i] * a[i * n + j]).sum();
                assert!((ya - b[r * n + j]).abs() < 1e-11, "row {r} column {j}: {ya} vs {}", b[r * n + j]);
            }
        }
    }
}
