//! Small dense linear algebra shared by both scalars: LU with partial pivoting on fixed-size
//! matrices (spec/04-numerics.md §4.3). nalgebra's decompositions would need the full
//! `ComplexField` trait for the MPFR type; a 9×9 LU here is a few dozen lines, allocates
//! nothing for f64, and was measured faster at 256 bits (issue 3).

use crate::scalar::Real;
use nalgebra::{Const, Matrix, SMatrix, Storage};
use std::fmt;

/// A matrix that cannot be factored: a pivot was exactly zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular {
    /// Column at which elimination found no non-zero pivot.
    pub column: usize,
}

impl fmt::Display for Singular {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "matrix is singular (no pivot in column {})", self.column)
    }
}

impl std::error::Error for Singular {}

/// PA = LU of an N×N matrix, L unit lower and U upper stored in one matrix.
#[derive(Clone, Debug)]
pub struct Lu<S: Real, const N: usize> {
    lu: SMatrix<S, N, N>,
    perm: [usize; N],
}

impl<S: Real, const N: usize> Lu<S, N> {
    /// Factors `a` with partial (row) pivoting, in the form the scalar computes fastest
    /// ([`Real::IN_PLACE`]): both forms perform the same operations in the same order.
    pub fn new(a: SMatrix<S, N, N>) -> Result<Self, Singular> {
        if S::IN_PLACE {
            Self::new_in_place(a)
        } else {
            Self::new_by_value(a)
        }
    }

    /// Solves A X = B for X (in the scalar's fastest form, as [`Lu::new`]).
    pub fn solve<const K: usize>(&self, b: &SMatrix<S, N, K>) -> SMatrix<S, N, K> {
        if S::IN_PLACE {
            self.solve_in_place(b)
        } else {
            self.solve_by_value(b)
        }
    }

    /// [`Lu::new`] with in-place arithmetic (the form for MPFR: no operand copies).
    pub fn new_in_place(mut a: SMatrix<S, N, N>) -> Result<Self, Singular> {
        let mut scratch = S::zero();
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..N {
            let mut pivot = k;
            for i in k + 1..N {
                if a[(i, k)].abs_gt(&a[(pivot, k)]) {
                    pivot = i;
                }
            }
            if a[(pivot, k)].is_zero() {
                return Err(Singular { column: k });
            }
            if pivot != k {
                a.swap_rows(k, pivot);
                perm.swap(k, pivot);
            }
            let inv = S::one() / a[(k, k)].clone();
            let m = a.as_mut_slice();
            // The multipliers l_ik = a_ik · (1/a_kk) of column k, stored in place; a zero
            // multiplier leaves a_ik as it was (its sign included: the goldens print signed
            // zeros) and its row is not updated.
            let mut active = [false; N];
            for i in k + 1..N {
                let f = m[k * N + i].mul_ref(&inv);
                if !f.is_zero() {
                    m[k * N + i] = f;
                    active[i] = true;
                }
            }
            // a_ij −= l_ik a_kj with the roundings of `a_ij -= f * a_kj`, column by column
            // (each entry is updated once per k, so the order of the entries does not matter).
            let (left, right) = m.split_at_mut((k + 1) * N);
            let multipliers = &left[k * N..];
            for col in right.chunks_exact_mut(N) {
                let (upper, lower) = col.split_at_mut(k + 1);
                let akj = &upper[k];
                for i in k + 1..N {
                    if active[i] {
                        lower[i - k - 1].sub_mul_with(&multipliers[i], akj, &mut scratch);
                    }
                }
            }
        }
        Ok(Lu { lu: a, perm })
    }

    /// Solves A X = B for the B whose entry (i, j) is `b(i, j)`, without forming B (the
    /// permuted right-hand side is built from it directly): [`Lu::solve`] of that B, to the
    /// bit, in the scalar's fastest form.
    pub fn solve_from<const K: usize>(&self, b: impl Fn(usize, usize) -> S) -> SMatrix<S, N, K> {
        let x = SMatrix::<S, N, K>::from_fn(|i, j| b(self.perm[i], j));
        if S::IN_PLACE {
            self.substitute_in_place(x)
        } else {
            self.substitute_by_value(x)
        }
    }

    /// [`Lu::solve`] with in-place arithmetic.
    pub fn solve_in_place<const K: usize>(&self, b: &SMatrix<S, N, K>) -> SMatrix<S, N, K> {
        self.substitute_in_place(SMatrix::<S, N, K>::from_fn(|i, j| {
            b[(self.perm[i], j)].clone()
        }))
    }

    /// The forward and back substitutions of [`Lu::solve_in_place`] on the permuted
    /// right-hand side `x`.
    fn substitute_in_place<const K: usize>(&self, mut x: SMatrix<S, N, K>) -> SMatrix<S, N, K> {
        let lu = &self.lu;
        let mut scratch = S::zero();
        let v = x.as_mut_slice();
        for c in 0..K {
            let col = &mut v[c * N..(c + 1) * N];
            for i in 0..N {
                let (done, rest) = col.split_at_mut(i);
                for (k, xk) in done.iter().enumerate() {
                    rest[0].sub_mul_with(&lu[(i, k)], xk, &mut scratch);
                }
            }
            for i in (0..N).rev() {
                let (head, tail) = col.split_at_mut(i + 1);
                for (k, xk) in tail.iter().enumerate() {
                    head[i].sub_mul_with(&lu[(i, i + 1 + k)], xk, &mut scratch);
                }
                head[i].div_assign_ref(&lu[(i, i)]);
            }
        }
        x
    }

    /// [`Lu::new`] with by-value arithmetic (the form for f64).
    pub fn new_by_value(mut a: SMatrix<S, N, N>) -> Result<Self, Singular> {
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        for k in 0..N {
            let mut pivot = k;
            let mut best = a[(k, k)].abs();
            for i in k + 1..N {
                let v = a[(i, k)].abs();
                if v > best {
                    best = v;
                    pivot = i;
                }
            }
            if best.is_zero() {
                return Err(Singular { column: k });
            }
            if pivot != k {
                a.swap_rows(k, pivot);
                perm.swap(k, pivot);
            }
            let inv = S::one() / a[(k, k)].clone();
            for i in k + 1..N {
                let f = a[(i, k)].clone() * inv.clone();
                if f.is_zero() {
                    continue;
                }
                for j in k + 1..N {
                    let d = f.clone() * a[(k, j)].clone();
                    a[(i, j)] -= d;
                }
                a[(i, k)] = f;
            }
        }
        Ok(Lu { lu: a, perm })
    }

    /// [`Lu::solve`] with by-value arithmetic (the form for f64).
    pub fn solve_by_value<const K: usize>(&self, b: &SMatrix<S, N, K>) -> SMatrix<S, N, K> {
        self.substitute_by_value(SMatrix::<S, N, K>::from_fn(|i, j| {
            b[(self.perm[i], j)].clone()
        }))
    }

    /// The substitutions of [`Lu::solve_by_value`] on the permuted right-hand side `x`.
    fn substitute_by_value<const K: usize>(&self, mut x: SMatrix<S, N, K>) -> SMatrix<S, N, K> {
        for c in 0..K {
            for i in 0..N {
                for k in 0..i {
                    let d = self.lu[(i, k)].clone() * x[(k, c)].clone();
                    x[(i, c)] -= d;
                }
            }
            for i in (0..N).rev() {
                for k in i + 1..N {
                    let d = self.lu[(i, k)].clone() * x[(k, c)].clone();
                    x[(i, c)] -= d;
                }
                x[(i, c)] = x[(i, c)].clone() / self.lu[(i, i)].clone();
            }
        }
        x
    }

    /// A⁻¹.
    pub fn inverse(&self) -> SMatrix<S, N, N> {
        self.solve(&SMatrix::<S, N, N>::identity())
    }

    /// The unit lower triangular factor L of PA = LU (for checks of the factorization).
    pub fn lower(&self) -> SMatrix<S, N, N> {
        SMatrix::<S, N, N>::from_fn(|i, j| match i.cmp(&j) {
            std::cmp::Ordering::Greater => self.lu[(i, j)].clone(),
            std::cmp::Ordering::Equal => S::one(),
            std::cmp::Ordering::Less => S::zero(),
        })
    }

    /// The upper triangular factor U of PA = LU.
    pub fn upper(&self) -> SMatrix<S, N, N> {
        SMatrix::<S, N, N>::from_fn(|i, j| {
            if i <= j {
                self.lu[(i, j)].clone()
            } else {
                S::zero()
            }
        })
    }

    /// The row permutation P of PA = LU: row i of PA is row `permutation()[i]` of A.
    pub fn permutation(&self) -> [usize; N] {
        self.perm
    }
}

/// A · B, bitwise as nalgebra's `a * b`: for an [`Real::IN_PLACE`] scalar by
/// [`mul_in_place`] (no operand copies), otherwise by `*` itself.
pub fn mul<S, const R: usize, const K: usize, const C: usize, SA, SB>(
    a: &Matrix<S, Const<R>, Const<K>, SA>,
    b: &Matrix<S, Const<K>, Const<C>, SB>,
) -> SMatrix<S, R, C>
where
    S: Real,
    SA: Storage<S, Const<R>, Const<K>>,
    SB: Storage<S, Const<K>, Const<C>>,
{
    if S::IN_PLACE {
        mul_in_place(a, b)
    } else {
        a * b
    }
}

/// Aᵀ · B, bitwise as `a.transpose() * b` (see [`mul`]).
pub fn tr_mul<S, const K: usize, const R: usize, const C: usize, SA, SB>(
    a: &Matrix<S, Const<K>, Const<R>, SA>,
    b: &Matrix<S, Const<K>, Const<C>, SB>,
) -> SMatrix<S, R, C>
where
    S: Real,
    SA: Storage<S, Const<K>, Const<R>>,
    SB: Storage<S, Const<K>, Const<C>>,
{
    if S::IN_PLACE {
        tr_mul_in_place(a, b)
    } else {
        a.transpose() * b
    }
}

/// A · B with nalgebra's roundings (its `*` of fixed-size matrices: c_ij = a_i0 b_0j, then
/// c_ij += a_ik b_kj for k = 1, 2, …, each product rounded before the sum), so bitwise equal
/// to `a * b`, without the operand copies that `*` makes for a non-`Copy` scalar
/// (spec/04-numerics.md §4.6). Works on views (`fixed_columns`, `column`) as on matrices.
pub fn mul_in_place<S, const R: usize, const K: usize, const C: usize, SA, SB>(
    a: &Matrix<S, Const<R>, Const<K>, SA>,
    b: &Matrix<S, Const<K>, Const<C>, SB>,
) -> SMatrix<S, R, C>
where
    S: Real,
    SA: Storage<S, Const<R>, Const<K>>,
    SB: Storage<S, Const<K>, Const<C>>,
{
    product::<S, R, K, C>(|i, k| &a[(i, k)], |k, j| &b[(k, j)])
}

/// Aᵀ · B as [`mul_in_place`] computes `a.transpose() * b`, without forming Aᵀ.
pub fn tr_mul_in_place<S, const K: usize, const R: usize, const C: usize, SA, SB>(
    a: &Matrix<S, Const<K>, Const<R>, SA>,
    b: &Matrix<S, Const<K>, Const<C>, SB>,
) -> SMatrix<S, R, C>
where
    S: Real,
    SA: Storage<S, Const<K>, Const<R>>,
    SB: Storage<S, Const<K>, Const<C>>,
{
    product::<S, R, K, C>(|i, k| &a[(k, i)], |k, j| &b[(k, j)])
}

/// The R×C product of the R×K `a` and the K×C `b`, given by their entries, in nalgebra's
/// order of roundings (see [`mul_in_place`]): a matrix need not exist to be multiplied.
pub fn product<'m, S: Real + 'm, const R: usize, const K: usize, const C: usize>(
    a: impl Fn(usize, usize) -> &'m S,
    b: impl Fn(usize, usize) -> &'m S,
) -> SMatrix<S, R, C> {
    let mut scratch = S::zero();
    SMatrix::from_fn(|i, j| {
        if K == 0 {
            return S::zero();
        }
        let mut acc = a(i, 0).mul_ref(b(0, j));
        for k in 1..K {
            acc.add_mul_with(a(i, k), b(k, j), &mut scratch);
        }
        acc
    })
}

/// Solves A X = B (LU with partial pivoting).
pub fn solve<S: Real, const N: usize, const K: usize>(
    a: SMatrix<S, N, N>,
    b: &SMatrix<S, N, K>,
) -> Result<SMatrix<S, N, K>, Singular> {
    Ok(Lu::new(a)?.solve(b))
}

/// Induced 1-norm (max column sum of |a_ij|).
pub fn norm1<S: Real, const R: usize, const C: usize>(a: &SMatrix<S, R, C>) -> S {
    let mut best = S::zero();
    for j in 0..C {
        let mut sum = S::zero();
        for i in 0..R {
            sum += a[(i, j)].abs();
        }
        if sum > best {
            best = sum;
        }
    }
    best
}

/// Condition number κ₁(A) = ‖A‖₁ ‖A⁻¹‖₁; `None` when A is singular.
pub fn condition1<S: Real, const N: usize>(a: &SMatrix<S, N, N>) -> Option<S> {
    let lu = Lu::new(a.clone()).ok()?;
    Some(norm1(a) * norm1(&lu.inverse()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    #[test]
    fn solves_a_system_needing_a_pivot() {
        // a[0][0] = 0 forces a row swap; exact solution x = (1, 2, 3).
        let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 0.0, 3.0);
        let x = Vector3::new(1.0, 2.0, 3.0);
        let b = a * x;
        let got = solve(a, &b).unwrap();
        // Entries are small integers; any error beyond a few ulps would be a wrong algorithm.
        assert!((got - x).amax() < 1e-14);
    }

    #[test]
    fn condition_number_of_a_known_matrix() {
        // A = [[1, 2], [3, 4]]: ‖A‖₁ = max(4, 6) = 6; A⁻¹ = [[−2, 1], [1.5, −0.5]], ‖A⁻¹‖₁ =
        // max(3.5, 1.5) = 3.5; κ₁ = 21. All steps are exact or within an ulp in f64.
        let a = nalgebra::Matrix2::new(1.0, 2.0, 3.0, 4.0);
        assert_eq!(norm1(&a), 6.0);
        assert!((condition1(&a).unwrap() - 21.0).abs() < 1e-13);
        // A column of negatives counts by magnitude.
        let b = nalgebra::Matrix2::new(-5.0, 1.0, -2.0, 1.0);
        assert_eq!(norm1(&b), 7.0);
        assert!(condition1(&nalgebra::Matrix2::new(1.0, 2.0, 2.0, 4.0)).is_none());
    }

    #[test]
    fn singular_matrix_is_an_error() {
        let a = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        let e = Lu::new(a).unwrap_err();
        // Row 2 = 2·row 1: after eliminating column 0 and 1 nothing is left for column 2.
        assert_eq!(e.to_string(), "matrix is singular (no pivot in column 2)");
    }
}
