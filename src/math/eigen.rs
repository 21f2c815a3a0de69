//! The symmetric eigenproblem for the small matrices of the averaging and
//! the axis fit (3x3 and 4x4), by cyclic Jacobi rotations in `f64`.

#![allow(clippy::needless_range_loop)] // matrix code reads best with indices

use crate::math;

/// The eigenvector of the largest eigenvalue of the symmetric matrix `a`
/// (only its upper triangle is read), with that eigenvalue and the sum of
/// all eigenvalues (the trace). Unit length; its sign is arbitrary.
///
/// Cyclic Jacobi converges quadratically; for these sizes it is done in a
/// handful of sweeps to full `f64` precision. Non-finite input gives a
/// non-finite result, never a panic or an endless loop.
pub(crate) fn principal_eigenvector<const N: usize>(a: [[f64; N]; N]) -> ([f64; N], f64, f64) {
    let mut a = a;
    for p in 0..N {
        for q in 0..p {
            a[p][q] = a[q][p];
        }
    }
    let mut v = [[0.0; N]; N];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..64 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for p in 0..N {
            diag += a[p][p] * a[p][p];
            for q in p + 1..N {
                off += a[p][q] * a[p][q];
            }
        }
        // `!(off > ..)` also ends the loop on NaN.
        if !(off > diag * 1e-32) {
            break;
        }
        for p in 0..N {
            for q in p + 1..N {
                let apq = a[p][q];
                if apq == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + math::sqrt_f64(theta * theta + 1.0));
                let c = 1.0 / math::sqrt_f64(t * t + 1.0);
                let s = t * c;
                for k in 0..N {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..N {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in &mut v {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let mut best = 0;
    let mut trace = 0.0;
    for i in 0..N {
        trace += a[i][i];
        if a[i][i] > a[best][best] {
            best = i;
        }
    }
    let mut out = [0.0; N];
    for (o, row) in out.iter_mut().zip(&v) {
        *o = row[best];
    }
    (out, a[best][best], trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mul<const N: usize>(a: &[[f64; N]; N], x: &[f64; N]) -> [f64; N] {
        let mut y = [0.0; N];
        for i in 0..N {
            for j in 0..N {
                y[i] += a[i][j] * x[j];
            }
        }
        y
    }

    #[test]
    fn principal_eigenvector_satisfies_a_v_equals_lambda_v() {
        let a = [
            [4.0, 1.0, -2.0, 0.5],
            [1.0, 3.0, 0.0, 1.5],
            [-2.0, 0.0, 5.0, -1.0],
            [0.5, 1.5, -1.0, 2.0],
        ];
        let (v, lambda, trace) = principal_eigenvector(a);
        let av = mul(&a, &v);
        for i in 0..4 {
            assert!(
                (av[i] - lambda * v[i]).abs() < 1e-12,
                "{av:?} vs {lambda} {v:?}"
            );
        }
        assert!((trace - 14.0).abs() < 1e-12);
        let norm: f64 = v.iter().map(|x| x * x).sum();
        assert!((norm - 1.0).abs() < 1e-12);
        // the largest: no other eigenvalue exceeds it (Rayleigh quotient of e_i)
        for (i, row) in a.iter().enumerate() {
            assert!(row[i] <= lambda + 1e-12);
        }
    }

    #[test]
    fn principal_eigenvector_of_a_diagonal_matrix_is_the_axis_of_its_largest_entry() {
        let (v, lambda, _) =
            principal_eigenvector([[1.0, 0.0, 0.0], [0.0, 7.0, 0.0], [0.0, 0.0, 3.0]]);
        assert!((lambda - 7.0).abs() < 1e-15);
        assert!((v[1].abs() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn principal_eigenvector_of_nan_does_not_hang_or_panic() {
        let (v, _, _) = principal_eigenvector([[f64::NAN, 1.0], [1.0, 0.0]]);
        assert_eq!(v.len(), 2);
    }
}
