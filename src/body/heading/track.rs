//! A relative heading through time: a Kalman filter on heading and drift
//! rate (constant rate, each a random walk), fed by the windows' estimates;
//! forward only live, and with the Rauch-Tung-Striebel smoother offline.

use alloc::vec::Vec;

use super::joint::WindowEstimate;

/// The process noise: how fast heading and rate may wander.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Noise {
    /// The heading's random walk, radians squared per second.
    pub(super) heading: f64,
    /// The rate's random walk, radians squared per second cubed.
    pub(super) rate: f64,
    /// The rate's spread before any estimate, radians per second.
    pub(super) rate_prior: f64,
}

pub(super) use crate::math::wrap_f64 as wrap;

/// The state at one time: heading `d` (unwrapped), rate `v`, covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Track {
    /// Its time, seconds.
    pub(super) t_s: f64,
    /// The heading, radians.
    pub(super) d: f64,
    /// The rate, radians per second.
    pub(super) v: f64,
    /// The covariance of `(d, v)`.
    pub(super) p: [[f64; 2]; 2],
    /// How many estimates it has taken.
    pub(super) updates: u32,
}

impl Track {
    /// Before any estimate: nothing known.
    pub(super) const UNKNOWN: Self = Self {
        t_s: 0.0,
        d: 0.0,
        v: 0.0,
        p: [[f64::INFINITY, 0.0], [0.0, f64::INFINITY]],
        updates: 0,
    };

    /// The heading at `t_s`, extrapolated at the rate.
    pub(super) fn at(&self, t_s: f64) -> f64 {
        self.d + self.v * (t_s - self.t_s)
    }

    /// The heading's variance at `t_s`, with the process noise since.
    pub(super) fn var_at(&self, t_s: f64, noise: &Noise) -> f64 {
        self.predicted(t_s, noise).p[0][0]
    }

    /// The state carried to `t_s` (either way in time).
    pub(super) fn predicted(&self, t_s: f64, noise: &Noise) -> Self {
        if self.updates == 0 {
            return Self { t_s, ..*self };
        }
        let dt = t_s - self.t_s;
        let a = dt.abs();
        let p = self.p;
        // F P F^T + Q with F = [[1, dt], [0, 1]]
        let p00 = p[0][0] + dt * (p[1][0] + p[0][1]) + dt * dt * p[1][1];
        let p01 = p[0][1] + dt * p[1][1];
        let q00 = noise.heading * a + noise.rate * a * a * a / 3.0;
        let q01 = noise.rate * dt * a / 2.0;
        let q11 = noise.rate * a;
        Self {
            t_s,
            d: self.d + self.v * dt,
            v: self.v,
            p: [[p00 + q00, p01 + q01], [p01 + q01, p[1][1] + q11]],
            updates: self.updates,
        }
    }

    /// Takes one window's estimate (its time at or after this state's). An
    /// estimate far from the prediction (more than three of its sigmas)
    /// counts for less, as a Huber loss would have it, once a few are in.
    pub(super) fn update(&mut self, e: &WindowEstimate, noise: &Noise) {
        if !(e.var_rad2.is_finite() && e.var_rad2 > 0.0) {
            return;
        }
        if self.updates == 0 {
            *self = Self {
                t_s: e.t_s,
                d: e.delta_rad,
                v: 0.0,
                p: [
                    [e.var_rad2, 0.0],
                    [0.0, noise.rate_prior * noise.rate_prior],
                ],
                updates: 1,
            };
            return;
        }
        let mut x = self.predicted(e.t_s, noise);
        let innovation = wrap(e.delta_rad - x.d);
        let mut r = e.var_rad2;
        let s = x.p[0][0] + r;
        if self.updates >= 3 && innovation * innovation > 9.0 * s {
            r *= innovation * innovation / (9.0 * s);
        }
        let s = x.p[0][0] + r;
        let k0 = x.p[0][0] / s;
        let k1 = x.p[1][0] / s;
        x.d += k0 * innovation;
        x.v += k1 * innovation;
        let p = x.p;
        x.p = [
            [(1.0 - k0) * p[0][0], (1.0 - k0) * p[0][1]],
            [p[1][0] - k1 * p[0][0], p[1][1] - k1 * p[0][1]],
        ];
        x.p[0][1] = 0.5 * (x.p[0][1] + x.p[1][0]);
        x.p[1][0] = x.p[0][1];
        x.updates = self.updates + 1;
        *self = x;
    }
}

/// Every estimate's state, smoothed both ways in time (forward filter,
/// then Rauch-Tung-Striebel), in the estimates' order.
pub(super) fn smooth(estimates: &[WindowEstimate], noise: &Noise) -> Vec<Track> {
    let mut scratch = Smoothing::with_capacity(estimates.len());
    scratch.smooth(estimates, noise);
    scratch.out
}

/// The buffers of [`smooth`], kept so that smoothing again allocates
/// nothing while the estimates fit their capacity.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Smoothing {
    filtered: Vec<Track>,
    predicted: Vec<Track>,
    /// The smoothed states, after [`Smoothing::smooth`].
    pub(super) out: Vec<Track>,
}

impl Smoothing {
    /// Buffers for `n` estimates.
    pub(super) fn with_capacity(n: usize) -> Self {
        Self {
            filtered: Vec::with_capacity(n),
            predicted: Vec::with_capacity(n),
            out: Vec::with_capacity(n),
        }
    }

    /// [`smooth`] into `self.out`.
    pub(super) fn smooth(&mut self, estimates: &[WindowEstimate], noise: &Noise) {
        let (filtered, predicted, out) = (&mut self.filtered, &mut self.predicted, &mut self.out);
        filtered.clear();
        predicted.clear();
        out.clear();
        let mut x = Track::UNKNOWN;
        for e in estimates {
            predicted.push(x.predicted(e.t_s, noise));
            x.update(e, noise);
            filtered.push(x);
        }
        out.extend_from_slice(filtered);
        for k in (0..out.len().saturating_sub(1)).rev() {
            let (f, p_next, s_next) = (filtered[k], predicted[k + 1], out[k + 1]);
            if f.updates == 0 || p_next.updates == 0 {
                continue;
            }
            let dt = p_next.t_s - f.t_s;
            // C = P_f F^T P_p^-1
            let pf = f.p;
            let pf_ft = [
                [pf[0][0] + dt * pf[0][1], pf[0][1]],
                [pf[1][0] + dt * pf[1][1], pf[1][1]],
            ];
            let pp = p_next.p;
            let det = pp[0][0] * pp[1][1] - pp[0][1] * pp[1][0];
            if !(det.is_finite() && det > 0.0) {
                continue;
            }
            let inv = [
                [pp[1][1] / det, -pp[0][1] / det],
                [-pp[1][0] / det, pp[0][0] / det],
            ];
            let c = [
                [
                    pf_ft[0][0] * inv[0][0] + pf_ft[0][1] * inv[1][0],
                    pf_ft[0][0] * inv[0][1] + pf_ft[0][1] * inv[1][1],
                ],
                [
                    pf_ft[1][0] * inv[0][0] + pf_ft[1][1] * inv[1][0],
                    pf_ft[1][0] * inv[0][1] + pf_ft[1][1] * inv[1][1],
                ],
            ];
            let dd = s_next.d - p_next.d;
            let dv = s_next.v - p_next.v;
            let mut s = f;
            s.d += c[0][0] * dd + c[0][1] * dv;
            s.v += c[1][0] * dd + c[1][1] * dv;
            // P_s = P_f + C (P_s' - P_p') C^T
            let m = [
                [s_next.p[0][0] - pp[0][0], s_next.p[0][1] - pp[0][1]],
                [s_next.p[1][0] - pp[1][0], s_next.p[1][1] - pp[1][1]],
            ];
            let cm = [
                [
                    c[0][0] * m[0][0] + c[0][1] * m[1][0],
                    c[0][0] * m[0][1] + c[0][1] * m[1][1],
                ],
                [
                    c[1][0] * m[0][0] + c[1][1] * m[1][0],
                    c[1][0] * m[0][1] + c[1][1] * m[1][1],
                ],
            ];
            s.p[0][0] += cm[0][0] * c[0][0] + cm[0][1] * c[0][1];
            s.p[0][1] += cm[0][0] * c[1][0] + cm[0][1] * c[1][1];
            s.p[1][0] = s.p[0][1];
            s.p[1][1] += cm[1][0] * c[1][0] + cm[1][1] * c[1][1];
            out[k] = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::TAU;

    #[test]
    fn wrap_keeps_angles_in_one_turn() {
        for (x, y) in [
            (0.0, 0.0),
            (3.5, 3.5 - TAU),
            (-3.5, TAU - 3.5),
            (7.0, 7.0 - TAU),
        ] {
            assert!((wrap(x) - y).abs() < 1e-12, "{x}");
        }
    }
}
