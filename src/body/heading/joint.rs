//! One joint's evidence about the relative heading of its two sensors: the
//! joint centre's acceleration, seen from either side (Seel et al. 2012),
//! reduced per window to moments from which the heading and the centre's
//! place in both sensors' frames are solved without the samples.
//!
//! For sensor `i` at one instant (after the smoothing of [`super::kernel`]):
//!
//! ```text
//! U_i = [ glob_from_sensor_i * f_i | d²/dt² glob_from_sensor_i ]      (3 x 4)
//! a_i = U_i * x_i,   x_i = [1, r_i]
//! ```
//!
//! is the acceleration of the point `r_i` (in the sensor's frame) minus
//! gravity, in the sensor's world: `f_i` is the specific force. At the
//! joint centre both sides' `a` are the same vector, each in its own
//! sensor's world, so that the child's is the parent's turned about up by
//! the relative heading `delta = delta_c - delta_p`:
//!
//! ```text
//! U_c x_c = R(up, delta) U_p x_p                                   (H.1)
//! ```
//!
//! Over a window (delta constant), least squares gives `delta` in closed
//! form from the moments `N_P = sum U_c^T P U_p` (horizontal),
//! `N_J = sum U_c^T [up]x U_p`, and, for a fixed `delta`, `r_p` and `r_c`
//! linearly from `G_i = sum U_i^T U_i` and `N_V = sum U_c^T V U_p`
//! (vertical):
//!
//! ```text
//! delta = atan2(x_c^T N_J x_p, x_c^T N_P x_p)                       (H.2)
//! E     = x_c^T G_c x_c + x_p^T G_p x_p - 2 x_c^T N(delta) x_p       (H.3)
//! N(delta) = N_V + cos(delta) N_P + sin(delta) N_J
//! ```

use glam::DVec3;

use crate::math::{atan2_f64, sin_cos_f64, sqrt_f64};

/// A 4 x 4 matrix, row-major.
pub(super) type M4 = [[f64; 4]; 4];

/// One side's `U` at one instant: its four columns.
pub(super) type U = [DVec3; 4];

/// `a^T m b`.
fn quad(m: &M4, a: &[f64; 4], b: &[f64; 4]) -> f64 {
    let mut s = 0.0;
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            s += a[i] * v * b[j];
        }
    }
    s
}

/// One window's moments of one joint, (H.2) and (H.3).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct WindowStats {
    /// The sum of the samples' times, seconds.
    t_sum: f64,
    /// The number of samples.
    pub(super) n: u32,
    g_p: M4,
    g_c: M4,
    /// The vertical parts of `g_p` and `g_c`: `sum U^T V U`.
    gv_p: M4,
    gv_c: M4,
    n_v: M4,
    n_p: M4,
    n_j: M4,
    /// Whether a sensor's orientation jumped in the window
    /// (faster than [`HeadingOptions::max_angular_rate_deg_s`](super::HeadingOptions::max_angular_rate_deg_s)).
    pub(super) jumped: bool,
}

/// What one window says of one joint's relative heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct WindowEstimate {
    /// The window's middle, seconds.
    pub(super) t_s: f64,
    /// `delta_c - delta_p`, radians, in `(-pi, pi]`.
    pub(super) delta_rad: f64,
    /// Its variance, radians squared.
    pub(super) var_rad2: f64,
    /// The RMS horizontal acceleration of the joint centre, m/s².
    pub(super) excitation_m_s2: f64,
}

impl WindowStats {
    /// Adds one instant: both sides' `U` and the world's unit `up`.
    pub(super) fn add(&mut self, t_s: f64, u_p: &U, u_c: &U, up: DVec3) {
        self.t_sum += t_s;
        self.n += 1;
        for i in 0..4 {
            for j in 0..4 {
                self.g_p[i][j] += u_p[i].dot(u_p[j]);
                self.g_c[i][j] += u_c[i].dot(u_c[j]);
                self.gv_p[i][j] += u_p[i].dot(up) * u_p[j].dot(up);
                self.gv_c[i][j] += u_c[i].dot(up) * u_c[j].dot(up);
                let v = u_c[i].dot(up) * u_p[j].dot(up);
                self.n_v[i][j] += v;
                self.n_p[i][j] += u_c[i].dot(u_p[j]) - v;
                self.n_j[i][j] += u_c[i].dot(up.cross(u_p[j]));
            }
        }
    }

    /// The window's middle time, seconds.
    pub(super) fn t_mid(&self) -> f64 {
        self.t_sum / f64::from(self.n.max(1))
    }

    /// (H.2) for the centres `x_p`, `x_c`: the heading, its variance (the
    /// residual of (H.3) per component over the horizontal signal, times
    /// `correlated` samples per independent one) and the excitation.
    /// `None` for an empty window.
    pub(super) fn estimate(
        &self,
        x_p: &[f64; 4],
        x_c: &[f64; 4],
        correlated: f64,
    ) -> Option<WindowEstimate> {
        if self.n < 2 {
            return None;
        }
        let (dot, cross, rho, e) = self.fit(x_p, x_c);
        let n = f64::from(self.n);
        let sigma2 = e / (3.0 * n - 1.0);
        Some(WindowEstimate {
            t_s: self.t_mid(),
            delta_rad: atan2_f64(cross, dot),
            var_rad2: if rho > 0.0 {
                sigma2 * correlated / rho
            } else {
                f64::INFINITY
            },
            excitation_m_s2: sqrt_f64(rho / n),
        })
    }

    /// (H.3) at the centres and at the best heading: the window's residual.
    pub(super) fn residual(&self, x_p: &[f64; 4], x_c: &[f64; 4]) -> f64 {
        self.fit(x_p, x_c).3
    }

    /// The sum of the free diagonal of this window's form (what
    /// [`solve_centres`]'s ridge is scaled by): no heading changes it.
    pub(super) fn free_diagonal(&self) -> f64 {
        (1..4).map(|i| self.g_p[i][i] + self.g_c[i][i]).sum()
    }

    /// (H.2) and (H.3) at the centres: `x_c^T N_P x_p`, `x_c^T N_J x_p`,
    /// their length `rho`, and the residual at the best heading.
    fn fit(&self, x_p: &[f64; 4], x_c: &[f64; 4]) -> (f64, f64, f64, f64) {
        let dot = quad(&self.n_p, x_c, x_p);
        let cross = quad(&self.n_j, x_c, x_p);
        let rho = sqrt_f64(dot * dot + cross * cross);
        let e = (quad(&self.g_c, x_c, x_c) + quad(&self.g_p, x_p, x_p)
            - 2.0 * (quad(&self.n_v, x_c, x_p) + rho))
            .max(0.0);
        (dot, cross, rho, e)
    }

    /// Adds this window's vertical part of (H.3), which no heading
    /// changes, to the 8 x 8 form `h` over `[x_p, x_c]`.
    fn add_vertical_form(&self, h: &mut [[f64; 8]; 8]) {
        for i in 0..4 {
            for j in 0..4 {
                h[i][j] += self.gv_p[i][j];
                h[4 + i][4 + j] += self.gv_c[i][j];
                h[4 + i][j] -= self.n_v[i][j];
                h[j][4 + i] -= self.n_v[i][j];
            }
        }
    }

    /// Adds this window's (H.3) at `delta` to the 8 x 8 form `h` over
    /// `[x_p, x_c]`.
    fn add_form(&self, delta_rad: f64, h: &mut [[f64; 8]; 8]) {
        let (s, c) = sin_cos_f64(delta_rad);
        for i in 0..4 {
            for j in 0..4 {
                let nij = self.n_v[i][j] + c * self.n_p[i][j] + s * self.n_j[i][j];
                h[i][j] += self.g_p[i][j];
                h[4 + i][4 + j] += self.g_c[i][j];
                h[4 + i][j] -= nij;
                h[j][4 + i] -= nij;
            }
        }
    }
}

/// The joint centre in both sensors' frames, metres, that minimises the
/// sum of (H.3) over `windows` at their headings, pulled towards `prior`
/// (parent's, child's) with the weights `ridge` (parent's, child's) times
/// the form's mean diagonal: where the motion leaves a direction unseen
/// (along a hinge's axis), the prior holds. `None` if the system is
/// singular.
pub(super) fn solve_centres<'a>(
    windows: impl Iterator<Item = (&'a WindowStats, f64)>,
    prior: (DVec3, DVec3),
    ridge: (f64, f64),
) -> Option<(DVec3, DVec3)> {
    let mut h = [[0.0; 8]; 8];
    for (w, delta) in windows {
        w.add_form(delta, &mut h);
    }
    solve_form(&h, prior, ridge)
}

/// The joint centres from the vertical part of (H.3) alone: no heading
/// needed, so a start for [`solve_centres`] that no wrong heading has
/// pulled. As [`solve_centres`] otherwise.
pub(super) fn solve_centres_vertical<'a>(
    windows: impl Iterator<Item = &'a WindowStats>,
    prior: (DVec3, DVec3),
    ridge: (f64, f64),
) -> Option<(DVec3, DVec3)> {
    let mut h = [[0.0; 8]; 8];
    for w in windows {
        w.add_vertical_form(&mut h);
    }
    solve_form(&h, prior, ridge)
}

/// The free part of `y^T h y` (with `y = [1, r_p, 1, r_c]`) minimised,
/// with the ridge towards `prior`.
fn solve_form(
    h: &[[f64; 8]; 8],
    prior: (DVec3, DVec3),
    ridge: (f64, f64),
) -> Option<(DVec3, DVec3)> {
    const FREE: [usize; 6] = [1, 2, 3, 5, 6, 7];
    let z0 = [
        prior.0.x, prior.0.y, prior.0.z, prior.1.x, prior.1.y, prior.1.z,
    ];
    let scale = ridge_scale(FREE.iter().map(|&i| h[i][i]).sum::<f64>());
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    let lambda = |r: usize| {
        if r < 3 {
            ridge.0 * scale
        } else {
            ridge.1 * scale
        }
    };
    let mut a = [[0.0; 6]; 6];
    let mut b = [0.0; 6];
    for (r, &i) in FREE.iter().enumerate() {
        for (c, &j) in FREE.iter().enumerate() {
            a[r][c] = h[i][j];
        }
        a[r][r] += lambda(r);
        b[r] = -(h[i][0] + h[i][4]) + lambda(r) * z0[r];
    }
    let z = solve6(a, b)?;
    Some((DVec3::new(z[0], z[1], z[2]), DVec3::new(z[3], z[4], z[5])))
}

/// What a ridge of 1 weighs, from the sum of the form's free diagonal:
/// its mean.
pub(super) fn ridge_scale(free_diagonal: f64) -> f64 {
    free_diagonal / 6.0
}

/// `a z = b` by Gaussian elimination with partial pivoting; `None` if `a`
/// is singular.
fn solve6(mut a: [[f64; 6]; 6], mut b: [f64; 6]) -> Option<[f64; 6]> {
    for col in 0..6 {
        let pivot = (col..6).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let pivot_row = a[col];
        for row in col + 1..6 {
            let f = a[row][col] / pivot_row[col];
            for (x, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut z = [0.0; 6];
    for row in (0..6).rev() {
        let mut s = b[row];
        for k in row + 1..6 {
            s -= a[row][k] * z[k];
        }
        z[row] = s / a[row][row];
    }
    z.iter().all(|v| v.is_finite()).then_some(z)
}

/// `[1, r]`.
pub(super) fn homogeneous(r: DVec3) -> [f64; 4] {
    [1.0, r.x, r.y, r.z]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve6_inverts_a_known_system() {
        let mut a = [[0.0; 6]; 6];
        for (i, row) in a.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                #[allow(clippy::cast_precision_loss)]
                let x = 1.0 / (1.0 + i as f64 + j as f64);
                *v = if i == j { 2.0 + x } else { x };
            }
        }
        let z_true = [1.0, -2.0, 0.5, 3.0, 0.0, -1.0];
        let mut b = [0.0; 6];
        for i in 0..6 {
            b[i] = (0..6).map(|j| a[i][j] * z_true[j]).sum();
        }
        let z = solve6(a, b).unwrap_or([f64::NAN; 6]);
        for (x, y) in z.iter().zip(z_true) {
            assert!((x - y).abs() < 1e-12, "{z:?}");
        }
    }
}
