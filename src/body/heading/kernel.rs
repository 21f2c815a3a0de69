//! The smoothing that turns a stream of orientations and specific forces
//! into each sensor's `U` of (H.1): a Gaussian kernel for the specific
//! force in the world, and its second derivative for the orientation
//! (`d²/dt² glob_from_sensor`), both centred on the same past sample, so
//! that (H.1), linear in both, holds for the smoothed signals as it does
//! for the raw ones, with the noise of a second difference filtered away.

use alloc::vec;
use alloc::vec::Vec;

use glam::{DMat3, DVec3, Quat, Vec3};

use super::joint::U;
use crate::math::{ceil_f64, exp_f64, sin_cos_f64};

/// The kernel's two weight sets over `2h + 1` samples.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Kernel {
    /// Half-width `h`, samples.
    pub(super) half: usize,
    /// The smoothing weights (sum 1).
    smooth: Vec<f64>,
    /// The second-derivative weights, per sample squared: the second
    /// difference of `smooth` (sum 0, exact on quadratics).
    second: Vec<f64>,
    /// The first-derivative weights, per sample: the central difference
    /// of `smooth` (sum 0, exact on lines), for a signal whose own
    /// derivative is not sampled (`glob_from_sensor * [w]x`, from a
    /// gyroscope, whose derivative is the orientation's second).
    first: Vec<f64>,
}

impl Kernel {
    /// A Gaussian of `sigma` samples (at least 1), cut at three sigmas;
    /// the second-derivative weights are its second difference, so that
    /// smoothing a second difference and taking the second difference of
    /// the smoothed signal are the same filter (a Gaussian's analytic
    /// second derivative, cut and sampled, is off by several per cent at
    /// a walk's frequencies, and that error would turn into heading).
    pub(super) fn new(sigma: f64) -> Self {
        let sigma = sigma.max(1.0);
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let half = ceil_f64(3.0 * sigma).min(64.0) as usize + 1;
        #[allow(clippy::cast_precision_loss)]
        let j = |i: usize| i as f64 - half as f64;
        // zero at both ends, so that the second difference fits inside
        let g: Vec<f64> = (0..=2 * half)
            .map(|i| {
                if i == 0 || i == 2 * half {
                    0.0
                } else {
                    exp_f64(-j(i) * j(i) / (2.0 * sigma * sigma))
                }
            })
            .collect();
        let total: f64 = g.iter().sum();
        let smooth: Vec<f64> = g.iter().map(|w| w / total).collect();
        let at = |i: isize| {
            usize::try_from(i)
                .ok()
                .and_then(|i| smooth.get(i))
                .copied()
                .unwrap_or(0.0)
        };
        let second = (0..smooth.len())
            .map(|i| {
                #[allow(clippy::cast_possible_wrap)]
                let i = i as isize;
                at(i - 1) - 2.0 * at(i) + at(i + 1)
            })
            .collect();
        let first = (0..smooth.len())
            .map(|i| {
                #[allow(clippy::cast_possible_wrap)]
                let i = i as isize;
                0.5 * (at(i - 1) - at(i + 1))
            })
            .collect();
        Self {
            half,
            smooth,
            second,
            first,
        }
    }

    /// The number of samples it spans.
    pub(super) fn len(&self) -> usize {
        self.smooth.len()
    }

    /// How many samples in a row are about as correlated as one, after
    /// smoothing: the variance of a window's mean grows by this much.
    pub(super) fn correlated_samples(&self) -> f64 {
        let s2: f64 = self.smooth.iter().map(|w| w * w).sum();
        1.0 / s2
    }
}

/// Every sensor's last samples, in rings, and the `U` of the middle one.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Smoother {
    kernel: Kernel,
    n_sensors: usize,
    /// Samples held (up to the kernel's length).
    count: usize,
    /// Where the next sample goes.
    head: usize,
    times: Vec<f64>,
    /// Per sensor and slot: `glob_from_sensor` as a matrix.
    rot: Vec<DMat3>,
    /// Per sensor and slot: the specific force in the sensor's world.
    force: Vec<DVec3>,
    /// Per sensor and slot: `glob_from_sensor * [w]x`, the orientation's
    /// derivative from the gyroscope's rate `w`, where there is one.
    rate: Vec<Option<DMat3>>,
    /// The mean sample interval so far, seconds (0 before two samples).
    dt_s: f64,
    /// The fastest turn between two samples that is motion, rad/s.
    max_rate_rad_s: f64,
    /// Per sensor: how many more samples the rings hold a jump of its
    /// orientation (a turn faster than `max_rate_rad_s`).
    jump_left: Vec<usize>,
}

impl Smoother {
    /// Rings for `n_sensors` sensors; allocates, [`Smoother::push`] does not.
    pub(super) fn new(kernel: Kernel, n_sensors: usize, max_rate_rad_s: f64) -> Self {
        let len = kernel.len();
        Self {
            kernel,
            n_sensors,
            count: 0,
            head: 0,
            times: vec![0.0; len],
            rot: vec![DMat3::IDENTITY; len * n_sensors],
            force: vec![DVec3::ZERO; len * n_sensors],
            rate: vec![None; len * n_sensors],
            dt_s: 0.0,
            max_rate_rad_s,
            jump_left: vec![0; n_sensors],
        }
    }

    /// The kernel.
    pub(super) fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    /// Takes one frame (unit quaternions, specific forces, and where
    /// there are some the gyroscopes' rates, rad/s, in sensor order). A
    /// time that does not move forward, or a gap of more than five sample
    /// intervals, starts the rings again: the kernel spans evenly spaced
    /// samples only.
    pub(super) fn push(&mut self, t_s: f64, frame: &[Quat], acc: &[Vec3], gyr: Option<&[Vec3]>) {
        let len = self.kernel.len();
        let mut step = 0.0;
        if self.count > 0 {
            let last = self.times[(self.head + len - 1) % len];
            step = t_s - last;
            if !(step > 0.0) || (self.dt_s > 0.0 && step > 5.0 * self.dt_s) {
                self.count = 0;
                step = 0.0;
            } else if self.dt_s > 0.0 {
                self.dt_s += (step - self.dt_s) * 0.02;
            } else {
                self.dt_s = step;
            }
        }
        let slot = self.head;
        let previous = (slot + len - 1) % len;
        // the cosine of the largest turn that is motion over this step
        let cos_max = sin_cos_f64((self.max_rate_rad_s * step).min(core::f64::consts::PI)).1;
        self.times[slot] = t_s;
        for (i, (q, f)) in frame.iter().zip(acc).enumerate() {
            let m = DMat3::from_quat(q.normalize().as_dquat());
            self.jump_left[i] = if step > 0.0 {
                // the turn from the previous sample: cos = (tr(P^T M) - 1) / 2
                let p = &self.rot[i * len + previous];
                let trace =
                    p.x_axis.dot(m.x_axis) + p.y_axis.dot(m.y_axis) + p.z_axis.dot(m.z_axis);
                if 0.5 * (trace - 1.0) < cos_max {
                    len
                } else {
                    self.jump_left[i].saturating_sub(1)
                }
            } else {
                0
            };
            self.rot[i * len + slot] = m;
            self.force[i * len + slot] = m * f.as_dvec3();
            // d/dt glob_from_sensor = glob_from_sensor [w]x
            self.rate[i * len + slot] = gyr.and_then(|g| g.get(i)).map(|w| {
                let w = w.as_dvec3();
                m * DMat3::from_cols(
                    DVec3::new(0.0, w.z, -w.y),
                    DVec3::new(-w.z, 0.0, w.x),
                    DVec3::new(w.y, -w.x, 0.0),
                )
            });
        }
        self.head = (slot + 1) % len;
        self.count = (self.count + 1).min(len);
    }

    /// Whether sensor `i`'s orientation jumped (turned faster than any
    /// motion) within the samples the middle one's `U` is made of.
    pub(super) fn jumped(&self, i: usize) -> bool {
        self.jump_left.get(i).is_some_and(|n| *n > 0)
    }

    /// The middle sample's time and every sensor's `U` there, once the
    /// rings are full; `None` before. The orientation's second derivative
    /// is the first derivative of the gyroscope's `glob_from_sensor [w]x`
    /// where every sample in the rings has a rate (one difference, not
    /// two: a sensor's fusion corrects its orientation in steps, which a
    /// second difference turns into spikes), else the orientation's
    /// second difference.
    pub(super) fn centre(&self, out: &mut [U]) -> Option<f64> {
        let len = self.kernel.len();
        if self.count < len || out.len() != self.n_sensors {
            return None;
        }
        let oldest = self.head; // full ring: the next slot is the oldest
        let first = self.times[oldest];
        let last = self.times[(oldest + len - 1) % len];
        #[allow(clippy::cast_precision_loss)]
        let dt = (last - first) / (len - 1) as f64;
        if !(dt > 0.0) {
            return None;
        }
        let mid = self.times[(oldest + self.kernel.half) % len];
        for (i, u) in out.iter_mut().enumerate() {
            let mut force = DVec3::ZERO;
            let mut second = DMat3::ZERO;
            let mut from_rate = DMat3::ZERO;
            let mut rated = true;
            for j in 0..len {
                let slot = i * len + (oldest + j) % len;
                force += self.kernel.smooth[j] * self.force[slot];
                second += self.rot[slot] * self.kernel.second[j];
                match self.rate[slot] {
                    Some(r) => from_rate += r * self.kernel.first[j],
                    None => rated = false,
                }
            }
            let second = if rated {
                from_rate * (1.0 / dt)
            } else {
                second * (1.0 / (dt * dt))
            };
            *u = [force, second.x_axis, second.y_axis, second.z_axis];
        }
        Some(mid)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_derivative_weights_are_exact_on_a_parabola() {
        let k = Kernel::new(3.0);
        #[allow(clippy::cast_precision_loss)]
        let d2: f64 = k
            .second
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let x = i as f64 - k.half as f64 + 0.3;
                w * (1.5 * x * x - 2.0 * x + 7.0)
            })
            .sum();
        assert!((d2 - 3.0).abs() < 1e-9, "{d2}");
        let s: f64 = k.smooth.iter().sum();
        assert!((s - 1.0).abs() < 1e-12);
    }

    #[test]
    fn first_derivative_weights_are_exact_on_a_line() {
        let k = Kernel::new(3.0);
        #[allow(clippy::cast_precision_loss)]
        let x = |i: usize| i as f64 - k.half as f64 + 0.3;
        let d: f64 = (0..k.len()).map(|i| k.first[i] * (2.5 * x(i) - 4.0)).sum();
        assert!((d - 2.5).abs() < 1e-9, "{d}");
        let s: f64 = k.first.iter().sum();
        assert!(s.abs() < 1e-12);
    }

    /// A sensor turning ever faster about a tilted axis (`theta = 2 t^2`):
    /// the orientation's second derivative from its gyroscope's rate is the
    /// one from its second difference, within the difference's own error.
    #[test]
    fn the_second_derivative_from_the_rate_is_the_orientations_own() {
        let axis = Vec3::new(0.3, -0.5, 0.8).normalize();
        let rate_hz = 100.0;
        let run = |with_rate: bool| {
            let mut s = Smoother::new(Kernel::new(4.0), 1, 100.0);
            let mut u = [[DVec3::ZERO; 4]];
            let mut last = None;
            for k in 0..200 {
                let t = f64::from(k) / rate_hz;
                #[allow(clippy::cast_possible_truncation)]
                let q = Quat::from_axis_angle(axis, (2.0 * t * t) as f32);
                #[allow(clippy::cast_possible_truncation)]
                let w = [axis * (4.0 * t) as f32];
                s.push(t, &[q], &[Vec3::Z], with_rate.then_some(&w[..]));
                if let Some(tc) = s.centre(&mut u) {
                    last = Some((tc, u[0]));
                }
            }
            last.expect("full rings")
        };
        let (t1, a) = run(true);
        let (t2, b) = run(false);
        assert!((t1 - t2).abs() < 1e-12);
        for c in 1..4 {
            let d = (a[c] - b[c]).length();
            assert!(
                d < 0.02 * b[c].length().max(1.0),
                "column {c}: {:?} vs {:?}",
                a[c],
                b[c]
            );
        }
    }
}
