//! A hinge's axis in both of its sensors' frames, from their motion: where
//! the two sensors share a heading, and where each has its own.
//!
//! A hinge turns its child about one axis, fixed in both segments: `j_p`
//! in the parent's sensor frame, `j_c` in the child's. With each sensor's
//! world its own heading, the child's world is turned from the parent's by
//! `delta` about the worlds' common up (constant from power-on, drifting
//! slowly after), and the hinge carries one axis into the other:
//!
//! ```text
//! R_k(delta) = sensor_p_from_glob_k  R(up, delta)  glob_from_sensor_c_k
//! R_k(delta_k) j_c = j_p                      for every sample k       (J.1)
//! shared heading (delta = 0): (j_p, j_c) = the first singular pair
//!   of sum_k R_k(0), maximising sum j_p . R_k j_c                      (J.2)
//! own headings: delta an unknown per window of a few seconds, a
//!   straight line through its neighbours (a drift is slow and smooth);
//!   for fixed axes each window's delta is in closed form,
//!   delta = atan2(sum up . (b_h x a_h), sum a_h . b_h),
//!   a = glob_from_p j_p, b = glob_from_c j_c, _h horizontal;
//!   alternated with (J.2) on R_k(delta_k), from many starts           (J.3)
//! theta = phi_c(j_c) - phi_p(j_p)                                      (J.4)
//! chosen: the least residual^2 + (RMS of theta's negative part)^2      (J.5)
//! two axes (an elbow: flexion j1 in the parent, pronation j2 along
//!   the child): j1 . R_k(delta_k) j2 = c, delta as in (J.3)           (J.6)
//! ```
//!
//! (J.4) is the flexion, heading-free: `phi_i` is the turn of segment `i`
//! about `j_i` since the N-pose, from the world's up in its frame. A knee
//! or an elbow flexes one way from the straight N-pose, so (J.4) signs the
//! axes (the sign that makes `theta` mostly positive) and tells a right fit
//! from a wrong one: with the child's world half a turn off, the two axes'
//! relative sign flips, and only the parent's tilting off the hinge's
//! plane (hip ab/adduction and rotation, the pelvis's tilt) separates the
//! two in (J.3)'s fit; a knee's laxity can even make a wrong axis fit
//! better. A wrong axis flexes both ways; (J.5) weighs that with the fit
//! (the hinge's range of motion as a constraint), and says by how much the
//! choice beat the best other axis (`relative_sign_margin`).
//!
//! (J.6) is for a forearm, whose sensor turns with pronation: a hinge fit
//! there finds the pronation axis. The angle between a two-axis joint's
//! axes is its own (Laidig et al. 2017), whatever the two angles; without
//! pronation `j2` is not determined, so an elbow is a hinge where (J.3)
//! fits it within 3 deg, and two axes only beyond. Its candidates must
//! point horizontal in the N-pose and flex less than 150 deg; on the
//! simulated walks with 40 deg of pronation it recovers both axes within
//! 0.5 deg where the sensors share a heading in the sessions whose elbows
//! flex 30 deg or more, and rarely with own headings (the caller leaves
//! such an elbow out, named).
//!
//! Why (J.3) and not the angular-velocity constraint of Seel et al. 2012,
//! `|w_p x j_p| = |w_c x j_c|`, which needs no heading either: it uses only
//! the gyro's magnitude off the axis, not the inclination that each
//! sensor's orientation holds, and it knows no sign. On simulated walks with
//! 0.3 deg of noise it reached 3 to 8 deg on perfect hinges, and with the
//! inclination added as a constraint (`u_p . j_p = u_c . j_c`, Laidig et al.
//! 2017) 0.3 to 0.5 deg there, but 5 to 37 deg once the knees had a few
//! degrees of laxity; (J.3) uses each sensor's whole orientation in its own
//! world (gyro and inclination both; Laidig et al. 2017's heading offset
//! per window) and stays near 1 deg. Olsson et al. 2020 need the
//! accelerations and the joint's position, which not every recording has.

use alloc::vec::Vec;

use glam::{DMat3, DVec3, Quat, Vec3};

use crate::math::eigen::principal_eigenvector;
use crate::math::{atan2_f64, sqrt_f64, wrap_f64 as wrap};

/// What a hinge fit found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct HingeAxes {
    /// The axis in the parent's sensor frame: flexion turns the child
    /// about it, right-handed.
    pub(crate) in_parent: Vec3,
    /// The same axis in the child's sensor frame.
    pub(crate) in_child: Vec3,
    /// How far the motion is from a hinge: the RMS angle between `R_k j_c`
    /// and `j_p` (J.1), degrees.
    pub(crate) residual_deg: f32,
    /// How many samples were fitted.
    pub(crate) samples: usize,
    /// How clearly the fit was chosen over the best other axis (J.5), 0
    /// (not at all) to 1; 1 where the heading is shared (no choice made).
    pub(crate) relative_sign_margin: f32,
    /// How clearly (J.4) told the flexion's sign, 0 to 1.
    pub(crate) flexion_sign_margin: f32,
    /// The largest flexion (J.4) reached, degrees.
    pub(crate) flexion_max_deg: f32,
    /// The share of samples whose flexion (J.4) is below -10 deg: how much
    /// of the motion ran the wrong way for a hinge that flexes one way.
    pub(crate) backwards_fraction: f32,
    /// The RMS of the flexion's negative part, degrees (0 for a hinge that
    /// never bends the wrong way from the N-pose).
    pub(crate) backwards_rms_deg: f32,
}

/// The samples of one pair's motion: the world's up in both sensors'
/// frames, which no heading changes.
#[derive(Debug, Clone, Default)]
pub(crate) struct PairMotion {
    u_p: Vec<DVec3>,
    u_c: Vec<DVec3>,
    /// Each sensor's up at the N-pose, in its frame.
    u_p_n: DVec3,
    u_c_n: DVec3,
}

impl PairMotion {
    /// The pair's samples from `parent` and `child` (each sensor's
    /// `glob_from_sensor` over the motion, in its own world), `up_glob` the
    /// worlds' up, and each sensor's N-pose `glob_from_sensor`.
    pub(crate) fn new(
        parent: &[Quat],
        child: &[Quat],
        up_glob: Vec3,
        parent_n: Quat,
        child_n: Quat,
    ) -> Self {
        let up = up_glob.as_dvec3().normalize();
        let (u_p, u_c) = parent
            .iter()
            .zip(child)
            .map(|(p, c)| (p.as_dquat().inverse() * up, c.as_dquat().inverse() * up))
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .unzip();
        Self {
            u_p,
            u_c,
            u_p_n: parent_n.as_dquat().inverse() * up,
            u_c_n: child_n.as_dquat().inverse() * up,
        }
    }

    /// How many samples it holds.
    pub(crate) fn len(&self) -> usize {
        self.u_p.len()
    }

    /// (J.4) at every sample for the axes as signed.
    fn flexion(&self, j_p: DVec3, j_c: DVec3) -> impl Iterator<Item = f64> + '_ {
        let turn = |j: DVec3, from: DVec3, to: DVec3| {
            let a = from - j * from.dot(j);
            let b = to - j * to.dot(j);
            -atan2_f64(j.dot(a.cross(b)), a.dot(b))
        };
        (0..self.len()).map(move |k| {
            wrap(turn(j_c, self.u_c_n, self.u_c[k]) - turn(j_p, self.u_p_n, self.u_p[k]))
        })
    }

    /// The sign (+1 or -1) that makes the flexion (J.4) mostly positive,
    /// with its margin (0 to 1).
    fn flexion_sign(&self, j_p: DVec3, j_c: DVec3) -> (f64, f64) {
        let (mut pos, mut neg) = (0.0, 0.0);
        for t in self.flexion(j_p, j_c) {
            if t > 0.0 {
                pos += t * t;
            } else {
                neg += t * t;
            }
        }
        let margin = if pos + neg > 0.0 {
            (pos - neg).abs() / (pos + neg)
        } else {
            0.0
        };
        (if neg > pos { -1.0 } else { 1.0 }, margin)
    }

    /// (J.2): with a shared heading, the pair of axes that the relative
    /// orientations carry into each other, signed by (J.4). `None` without
    /// motion. `relative` are the relative orientations
    /// `sensor_p_from_glob * glob_from_sensor_c` over the same motion.
    pub(crate) fn fit_shared(&self, relative: &[Quat]) -> Option<HingeAxes> {
        if self.len() < 10 || relative.is_empty() {
            return None;
        }
        let mut m = DMat3::ZERO;
        for r in relative {
            m += DMat3::from_quat(r.as_dquat());
        }
        let mtm = m.transpose() * m;
        let a = mtm.to_cols_array_2d();
        let (v, _, trace) = principal_eigenvector(a);
        if !(trace > 0.0) {
            return None;
        }
        let j_c = DVec3::from_array(v).normalize();
        let j_p = (m * j_c).normalize();
        if !(j_p.is_finite() && j_c.is_finite()) {
            return None;
        }
        let mut out = self.finish(j_p, j_c, 1.0);
        // the residual: the RMS angle between R_k j_c and j_p
        let sum: f64 = relative
            .iter()
            .map(|r| {
                let d = (r.as_dquat() * out.in_child.as_dvec3()).cross(out.in_parent.as_dvec3());
                d.length_squared()
            })
            .sum();
        #[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
        {
            out.residual_deg = libm_asin(sqrt_f64(sum / relative.len() as f64)).to_degrees() as f32;
        }
        Some(out)
    }

    /// Signs both axes by (J.4) and measures the flexion.
    fn finish(&self, j_p: DVec3, j_c: DVec3, relative_sign_margin: f64) -> HingeAxes {
        let (sign, flexion_sign_margin) = self.flexion_sign(j_p, j_c);
        let (j_p, j_c) = (sign * j_p, sign * j_c);
        let (mut max, mut backwards, mut negative) = (0.0f64, 0usize, 0.0f64);
        let limit = -10f64.to_radians();
        for t in self.flexion(j_p, j_c) {
            max = max.max(t);
            if t < limit {
                backwards += 1;
            }
            if t < 0.0 {
                negative += t * t;
            }
        }
        #[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
        HingeAxes {
            in_parent: j_p.as_vec3().normalize(),
            in_child: j_c.as_vec3().normalize(),
            residual_deg: 0.0,
            samples: self.len(),
            relative_sign_margin: relative_sign_margin as f32,
            flexion_sign_margin: flexion_sign_margin as f32,
            flexion_max_deg: max.to_degrees() as f32,
            backwards_fraction: backwards as f32 / self.len().max(1) as f32,
            backwards_rms_deg: sqrt_f64(negative / self.len().max(1) as f64).to_degrees() as f32,
        }
    }
}

/// How hinge-like the relative orientations `sensor_p_from_glob *
/// R(up, delta) * glob_from_sensor_c` of samples `range` are: the first
/// singular value of their sum over the count (1 for a perfect hinge).
fn hinge_likeness(
    parent: &[Quat],
    child: &[Quat],
    up: DVec3,
    delta: f64,
    range: core::ops::Range<usize>,
) -> f64 {
    let turn = glam::DQuat::from_axis_angle(up, delta);
    let mut m = DMat3::ZERO;
    let count = range.len().max(1);
    for k in range {
        let r = parent[k].as_dquat().inverse() * turn * child[k].as_dquat();
        m += DMat3::from_quat(r);
    }
    let (_, lambda, _) = principal_eigenvector((m.transpose() * m).to_cols_array_2d());
    #[allow(clippy::cast_precision_loss)]
    let s = sqrt_f64(lambda.max(0.0)) / count as f64;
    s
}

/// The relative heading of two sensors' worlds over time, by making their
/// relative orientation most hinge-like, one of (J.3)'s starts: per window
/// of `window` samples, the `delta` that maximises [`hinge_likeness`] (a
/// 5 deg grid, then golden-section search), unwrapped window to window and
/// linear in between; every sample's `delta`, radians.
pub(crate) fn relative_heading_track(
    parent: &[Quat],
    child: &[Quat],
    up_glob: Vec3,
    window: usize,
) -> Option<Vec<f64>> {
    use core::f64::consts::PI;
    let len = parent.len().min(child.len());
    let window = window.max(10);
    if len < window / 2 {
        return None;
    }
    let up = up_glob.as_dvec3().normalize();
    let n_windows = (len / window).max(1);
    let mut centres = Vec::with_capacity(n_windows);
    for w in 0..n_windows {
        let range = w * window..if w + 1 == n_windows {
            len
        } else {
            (w + 1) * window
        };
        let f = |d: f64| hinge_likeness(parent, child, up, d, range.clone());
        let steps = 72;
        let (mut best_d, mut best) = (0.0, f64::NEG_INFINITY);
        let mut grid = [0.0f64; 72];
        for (i, g) in grid.iter_mut().enumerate() {
            #[allow(clippy::cast_precision_loss)]
            let d = -PI + 2.0 * PI * i as f64 / f64::from(steps);
            *g = f(d);
            if *g > best {
                (best_d, best) = (d, *g);
            }
        }
        // golden-section search within one grid step either side
        let step = 2.0 * PI / f64::from(steps);
        let (mut a, mut b) = (best_d - step, best_d + step);
        let g = 0.5 * (sqrt_f64(5.0) - 1.0);
        let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..30 {
            if f1 > f2 {
                b = x2;
                (x2, f2) = (x1, f1);
                x1 = b - g * (b - a);
                f1 = f(x1);
            } else {
                a = x1;
                (x1, f1) = (x2, f2);
                x2 = a + g * (b - a);
                f2 = f(x2);
            }
        }
        let (d, fd) = if f1 > f2 { (x1, f1) } else { (x2, f2) };
        let d = if fd > best { d } else { best_d };
        #[allow(clippy::cast_precision_loss)]
        centres.push(((range.start + range.end) as f64 * 0.5, d));
    }
    // unwrapped from window to window
    for i in 1..centres.len() {
        let prev = centres[i - 1].1;
        centres[i].1 = prev + wrap(centres[i].1 - prev);
    }
    Some(interpolate(&centres, len))
}

/// A track at every sample `0..len` from `(sample, value)` points in
/// order: linear between them, constant beyond the first and the last.
fn interpolate(points: &[(f64, f64)], len: usize) -> Vec<f64> {
    (0..len)
        .map(|k| {
            #[allow(clippy::cast_precision_loss)]
            let t = k as f64;
            let j = points.partition_point(|c| c.0 <= t);
            if j == 0 {
                points.first().map_or(0.0, |p| p.1)
            } else if j == points.len() {
                points[j - 1].1
            } else {
                let ((t0, d0), (t1, d1)) = (points[j - 1], points[j]);
                d0 + (d1 - d0) * (t - t0) / (t1 - t0)
            }
        })
        .collect()
}

/// `asin` of a value clamped to 0..1, `f64`.
fn libm_asin(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    atan2_f64(x, sqrt_f64(1.0 - x * x))
}

/// (J.2) with the child's world turned by `track[k]` about `up`: the top
/// singular pair of `sum sensor_p_from_glob R(up, delta_k)
/// glob_from_sensor_c` and its mean fit.
fn turned_axes(
    parent: &[glam::DQuat],
    child: &[glam::DQuat],
    up: DVec3,
    track: &[f64],
) -> Option<(DVec3, DVec3, f64)> {
    let mut m = DMat3::ZERO;
    for ((p, c), d) in parent.iter().zip(child).zip(track) {
        m += DMat3::from_quat(p.inverse() * glam::DQuat::from_axis_angle(up, *d) * *c);
    }
    let (v, _, trace) = principal_eigenvector((m.transpose() * m).to_cols_array_2d());
    if !(trace > 0.0) {
        return None;
    }
    let j_c = DVec3::from_array(v).normalize();
    let j_p = (m * j_c).normalize();
    #[allow(clippy::cast_precision_loss)]
    let fit = j_p.dot(m * j_c) / track.len().max(1) as f64;
    (j_p.is_finite() && j_c.is_finite() && fit.is_finite()).then_some((j_p, j_c, fit))
}

/// The relative heading of each window that best carries `j_c` into
/// `j_p`, in closed form: `a_k = glob_from_p j_p`, `b_k = glob_from_c j_c`,
/// and `delta = atan2(sum up . (b x a), sum a_h . b_h)` with `_h` the
/// horizontal parts. Unwrapped window to window, linear between the
/// windows' middles.
fn window_track(
    parent: &[glam::DQuat],
    child: &[glam::DQuat],
    up: DVec3,
    (j_p, j_c): (DVec3, DVec3),
    window: usize,
) -> Vec<f64> {
    let len = parent.len().min(child.len());
    let n_windows = (len / window).max(1);
    let mut centres: Vec<(f64, f64, f64)> = Vec::with_capacity(n_windows);
    for w in 0..n_windows {
        let end = if w + 1 == n_windows {
            len
        } else {
            (w + 1) * window
        };
        let (mut s, mut c) = (0.0, 0.0);
        for k in w * window..end {
            let a = parent[k] * j_p;
            let b = child[k] * j_c;
            let (a_h, b_h) = (a - up * a.dot(up), b - up * b.dot(up));
            s += up.dot(b_h.cross(a_h));
            c += a_h.dot(b_h);
        }
        let mut d = atan2_f64(s, c);
        if let Some(&(_, prev, _)) = centres.last() {
            d = prev + wrap(d - prev);
        }
        #[allow(clippy::cast_precision_loss)]
        centres.push(((w * window + end) as f64 * 0.5, d, sqrt_f64(s * s + c * c)));
    }
    interpolate(&smooth_windows(&centres), len)
}

/// A heading drifts slowly and smoothly: each window's heading `(middle,
/// heading, weight)` replaced by the weighted straight line through it and
/// its neighbours within [`SPAN`] windows (the whole motion when shorter),
/// so that the windows cannot absorb a joint's imperfection between them.
fn smooth_windows(centres: &[(f64, f64, f64)]) -> Vec<(f64, f64)> {
    (0..centres.len())
        .map(|i| {
            let lo = i.saturating_sub(SPAN);
            let hi = (i + SPAN + 1).min(centres.len());
            let (mut sw, mut st, mut sd, mut stt, mut std) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for &(t, d, w) in &centres[lo..hi] {
                sw += w;
                st += w * t;
                sd += w * d;
                stt += w * t * t;
                std += w * t * d;
            }
            let t = centres[i].0;
            if !(sw > 0.0) {
                return (t, centres[i].1);
            }
            let (mt, md) = (st / sw, sd / sw);
            let var = stt / sw - mt * mt;
            let slope = if var > 1e-9 {
                (std / sw - mt * md) / var
            } else {
                0.0
            };
            (t, md + slope * (t - mt))
        })
        .collect()
}

/// How many windows either side [`window_track`]'s straight lines span.
const SPAN: usize = 4;

/// Alternates (J.2) on the turned relative orientations and the windows'
/// closed-form headings from `track`, until the fit stops improving.
fn alternate(
    parent: &[glam::DQuat],
    child: &[glam::DQuat],
    up: DVec3,
    mut track: Vec<f64>,
    window: usize,
) -> Option<(DVec3, DVec3, Vec<f64>, f64)> {
    let (mut j_p, mut j_c, mut fit) = turned_axes(parent, child, up, &track)?;
    // over-relaxed: each step's change of the track tried again `boost`
    // times as far, the boost growing while it pays and reset when not
    // (the plain alternation zig-zags along a valley)
    let mut boost = 2.0;
    for _ in 0..MAX_ITERATIONS {
        let next = window_track(parent, child, up, (j_p, j_c), window);
        let Some((p, c, f)) = turned_axes(parent, child, up, &next) else {
            break;
        };
        let gain = f - fit;
        if !(gain >= 0.0) {
            break;
        }
        let far: Vec<f64> = track
            .iter()
            .zip(&next)
            .map(|(a, b)| a + boost * (b - a))
            .collect();
        match turned_axes(parent, child, up, &far) {
            Some((p2, c2, f2)) if f2 > f => {
                (j_p, j_c, fit, track) = (p2, c2, f2, far);
                boost *= 1.5;
            }
            _ => {
                (j_p, j_c, fit, track) = (p, c, f, next);
                boost = 2.0;
            }
        }
        if gain < 1e-12 {
            break;
        }
    }
    Some((j_p, j_c, track, fit))
}

/// The most steps [`alternate`] takes.
const MAX_ITERATIONS: usize = 150;

/// The most samples (J.3) fits: longer motions are taken at every
/// `len / MAX_SAMPLES`-th sample (a gait's motion is slow against 100 Hz).
const MAX_SAMPLES: usize = 1000;

/// (J.3): a hinge from two sensors each in a world of its own heading.
/// The relative heading `delta` of the child's world to the parent's is an
/// unknown per window of `window` samples (it drifts slowly; Laidig et al.
/// 2017's heading offset), the axes `j_p`, `j_c` are fixed; the fit
/// maximises `sum j_p . sensor_p_from_glob R(up, delta_k) glob_from_sensor_c
/// j_c` by alternating (J.2) and each window's closed-form `delta`, from
/// several starts: the most hinge-like heading per window
/// ([`relative_heading_track`]) and constant headings every 30 deg.
/// Returns the track (the child's world's heading relative to the
/// parent's, radians, at every sample) of every start's optimum, and of
/// each one's relative sign the other way (its track half a turn away):
/// the fit alone can
/// prefer a wrong one (only the parent's tilting off the hinge's plane
/// tells the signs apart, and a knee's laxity can fit a wrong axis
/// better), so the caller chooses with the flexion's range (J.4).
pub(crate) fn fit_own_heading(
    parent: &[Quat],
    child: &[Quat],
    up_glob: Vec3,
    window: usize,
) -> Option<Vec<Vec<f64>>> {
    use core::f64::consts::PI;
    let len = parent.len().min(child.len());
    let window = window.max(10);
    if len < 10 {
        return None;
    }
    let up = up_glob.as_dvec3().normalize();
    let stride = len.div_ceil(MAX_SAMPLES).max(1);
    let parent_d: Vec<Quat> = parent[..len].iter().step_by(stride).copied().collect();
    let child_d: Vec<Quat> = child[..len].iter().step_by(stride).copied().collect();
    let window = (window / stride).max(10);
    let p: Vec<glam::DQuat> = parent_d.iter().map(|q| q.as_dquat().normalize()).collect();
    let c: Vec<glam::DQuat> = child_d.iter().map(|q| q.as_dquat().normalize()).collect();
    let n = p.len();
    let mut starts: Vec<Vec<f64>> = Vec::new();
    if let Some(track) = relative_heading_track(&parent_d, &child_d, up_glob, window) {
        starts.push(track);
    }
    for i in 0..12 {
        let d = -PI + PI * f64::from(i) / 6.0;
        starts.push(alloc::vec![d; n]);
    }
    let mut out = Vec::with_capacity(2 * starts.len());
    for start in starts {
        let Some((_, _, track, _)) = alternate(&p, &c, up, start, window) else {
            continue;
        };
        // its relative sign the other way: half a turn away, held there
        let turned: Vec<f64> = track.iter().map(|d| d + PI).collect();
        out.push(turned);
        out.push(track);
    }
    // each track at every sample of the motion, linear between the fitted
    for track in &mut out {
        #[allow(clippy::cast_precision_loss)]
        let points: Vec<(f64, f64)> = track
            .iter()
            .enumerate()
            .map(|(i, d)| ((i * stride) as f64, *d))
            .collect();
        *track = interpolate(&points, len);
    }
    (!out.is_empty()).then_some(out)
}

/// The unit eigenvector of a symmetric 3x3 matrix's least eigenvalue.
fn least_eigenvector3(m: [[f64; 3]; 3]) -> DVec3 {
    let trace = m[0][0] + m[1][1] + m[2][2];
    let mut f = [[0.0f64; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            f[i][j] = if i == j { trace - m[i][j] } else { -m[i][j] };
        }
    }
    let (v, _, _) = principal_eigenvector(f);
    DVec3::from_array(v).normalize_or_zero()
}

/// The axis `j` that keeps `j . v_k` most constant: the least eigenvector
/// of the `v_k`'s spread.
fn constant_projection(v: &[DVec3]) -> DVec3 {
    #[allow(clippy::cast_precision_loss)]
    let n = v.len().max(1) as f64;
    let mean = v.iter().copied().sum::<DVec3>() / n;
    let mut m = [[0.0f64; 3]; 3];
    for x in v {
        let d = (*x - mean).to_array();
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += d[i] * d[j];
            }
        }
    }
    least_eigenvector3(m)
}

/// A two-axis joint's samples (J.6), decimated as (J.3)'s.
struct TwoAxis {
    p: Vec<glam::DQuat>,
    c: Vec<glam::DQuat>,
    up: DVec3,
    window: usize,
    /// The child's up in its frame at the N-pose: its long axis, hanging.
    long_axis: DVec3,
    p_n: glam::DQuat,
    c_n: glam::DQuat,
}

impl TwoAxis {
    fn relative(&self, track: &[f64]) -> Vec<glam::DQuat> {
        self.p
            .iter()
            .zip(&self.c)
            .zip(track)
            .map(|((a, b), d)| a.inverse() * glam::DQuat::from_axis_angle(self.up, *d) * *b)
            .collect()
    }

    /// The axes for fixed relative orientations, alternating from `j2`;
    /// with the constant `c` and the mean square of `j1 . R_k j2 - c`.
    fn axes(&self, rel: &[glam::DQuat], mut j2: DVec3) -> (DVec3, DVec3, f64, f64) {
        let mut j1 = DVec3::X;
        for _ in 0..30 {
            let v: Vec<DVec3> = rel.iter().map(|r| *r * j2).collect();
            j1 = constant_projection(&v);
            let w: Vec<DVec3> = rel.iter().map(|r| r.inverse() * j1).collect();
            let next = constant_projection(&w);
            let next = if next.dot(self.long_axis) < 0.0 {
                -next
            } else {
                next
            };
            let still = next.dot(j2) > 1.0 - 1e-12;
            j2 = next;
            if still {
                break;
            }
        }
        #[allow(clippy::cast_precision_loss)]
        let n = rel.len().max(1) as f64;
        let k = rel.iter().map(|r| j1.dot(*r * j2)).sum::<f64>() / n;
        let e = rel
            .iter()
            .map(|r| {
                let e = j1.dot(*r * j2) - k;
                e * e
            })
            .sum::<f64>()
            / n;
        (j1, j2, k, e)
    }

    /// Each window's heading for fixed axes: the least of `sum (A cos d +
    /// B sin d + C - k)^2`, smoothed as (J.3)'s.
    fn track(&self, j1: DVec3, j2: DVec3, k: f64) -> Vec<f64> {
        use core::f64::consts::PI;
        let (n, window, up) = (self.p.len(), self.window, self.up);
        let n_windows = (n / window).max(1);
        let mut centres: Vec<(f64, f64, f64)> = Vec::with_capacity(n_windows);
        for w in 0..n_windows {
            let end = if w + 1 == n_windows {
                n
            } else {
                (w + 1) * window
            };
            let (mut aa, mut bb, mut ab, mut ac, mut bc) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in w * window..end {
                let a = self.p[i] * j1;
                let b = self.c[i] * j2;
                let b_h = b - up * b.dot(up);
                let a_h = a - up * a.dot(up);
                let (ca, cb, cc) = (
                    a_h.dot(b_h),
                    a.dot(up.cross(b_h)),
                    a.dot(up) * b.dot(up) - k,
                );
                aa += ca * ca;
                bb += cb * cb;
                ab += ca * cb;
                ac += ca * cc;
                bc += cb * cc;
            }
            let f = |d: f64| {
                let (s, co) = crate::math::sin_cos_f64(d);
                co * co * aa + s * s * bb + 2.0 * s * co * ab + 2.0 * co * ac + 2.0 * s * bc
            };
            let (mut best_d, mut best) = (0.0, f64::INFINITY);
            for i in 0..72 {
                let d = -PI + PI * f64::from(i) / 36.0;
                let v = f(d);
                if v < best {
                    (best_d, best) = (d, v);
                }
            }
            let (mut lo, mut hi) = (best_d - PI / 36.0, best_d + PI / 36.0);
            for _ in 0..30 {
                let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
                if f(m1) < f(m2) {
                    hi = m2;
                } else {
                    lo = m1;
                }
            }
            let mut d = 0.5 * (lo + hi);
            if let Some(&(_, prev, _)) = centres.last() {
                d = prev + wrap(d - prev);
            }
            #[allow(clippy::cast_precision_loss)]
            centres.push(((w * window + end) as f64 * 0.5, d, sqrt_f64(aa + bb)));
        }
        interpolate(&smooth_windows(&centres), n)
    }

    /// The fit as a hinge's report: the flexion (`R_k j2`'s turn about
    /// `j1` from the N-pose) signs `j1`; `in_child` is `j1` at the N-pose
    /// in the child's frame.
    fn axes_report(
        &self,
        rel: &[glam::DQuat],
        track_n: f64,
        j1: DVec3,
        j2: DVec3,
        e: f64,
    ) -> HingeAxes {
        let rel_n = self.p_n.inverse() * glam::DQuat::from_axis_angle(self.up, track_n) * self.c_n;
        let from = rel_n * j2;
        let from = from - j1 * from.dot(j1);
        let thetas: Vec<f64> = rel
            .iter()
            .map(|r| {
                let to = *r * j2;
                let to = to - j1 * to.dot(j1);
                atan2_f64(j1.dot(from.cross(to)), from.dot(to))
            })
            .collect();
        let (mut pos, mut neg) = (0.0, 0.0);
        for t in &thetas {
            if *t > 0.0 {
                pos += t * t;
            } else {
                neg += t * t;
            }
        }
        let sign = if neg > pos { -1.0 } else { 1.0 };
        let margin = if pos + neg > 0.0 {
            (pos - neg).abs() / (pos + neg)
        } else {
            0.0
        };
        let (mut back, mut beyond, mut max) = (0.0, 0usize, 0.0f64);
        for t in &thetas {
            let t = sign * t;
            max = max.max(t);
            if t < 0.0 {
                back += t * t;
            }
            if t < -10f64.to_radians() {
                beyond += 1;
            }
        }
        let j1 = sign * j1;
        #[allow(clippy::cast_precision_loss)]
        let count = thetas.len().max(1) as f64;
        #[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
        HingeAxes {
            in_parent: j1.as_vec3().normalize(),
            in_child: (rel_n.inverse() * j1).as_vec3().normalize(),
            residual_deg: libm_asin(sqrt_f64(e)).to_degrees() as f32,
            samples: thetas.len(),
            relative_sign_margin: 1.0,
            flexion_sign_margin: margin as f32,
            flexion_max_deg: max.to_degrees() as f32,
            backwards_fraction: (beyond as f64 / count) as f32,
            backwards_rms_deg: sqrt_f64(back / count).to_degrees() as f32,
        }
    }
}

/// (J.6): a two-axis joint (an elbow: flexion about `j1`, fixed in the
/// parent's sensor frame, then pronation about `j2`, the child's long
/// axis, fixed in its frame) from two sensors each in a world of its own
/// heading. The angle between the two axes is the joint's own, so
/// `j1 . R_k(delta_k) j2 = c` for every sample (Laidig et al. 2017's
/// constraint); `delta` an unknown per window as in (J.3). For fixed
/// headings the axes alternate as the least eigenvectors of `R_k j2`'s
/// and `R_k^T j1`'s spreads (`j2` first the child's up in the N-pose: its
/// long axis, hanging); for fixed axes each window's heading minimises
/// `sum (A cos d + B sin d + C - c)^2`. Constant headings every 5 deg are
/// tried, the best local minima refined with per-window headings, and
/// every one returned as a hinge's report (flexion positive; `in_child`
/// the flexion axis at the N-pose in the child's frame) for the caller's
/// choice (J.5). Without pronation `j2` is not determined: a hinge then.
pub(crate) fn fit_two_axis(
    parent: &[Quat],
    child: &[Quat],
    up_glob: Vec3,
    window: usize,
    (parent_n, child_n): (Quat, Quat),
) -> Option<Vec<HingeAxes>> {
    use core::f64::consts::PI;
    let len = parent.len().min(child.len());
    if len < 10 {
        return None;
    }
    let stride = len.div_ceil(MAX_SAMPLES).max(1);
    let up = up_glob.as_dvec3().normalize();
    let c_n = child_n.as_dquat().normalize();
    let t = TwoAxis {
        p: parent[..len]
            .iter()
            .step_by(stride)
            .map(|q| q.as_dquat().normalize())
            .collect(),
        c: child[..len]
            .iter()
            .step_by(stride)
            .map(|q| q.as_dquat().normalize())
            .collect(),
        up,
        window: (window / stride).max(10),
        long_axis: c_n.inverse() * up,
        p_n: parent_n.as_dquat().normalize(),
        c_n,
    };
    let n = t.p.len();
    // constant headings every 5 deg, and their local minima
    let grid: Vec<(f64, f64)> = (0..72)
        .map(|i| {
            let d = -PI + PI * f64::from(i) / 36.0;
            (d, t.axes(&t.relative(&alloc::vec![d; n]), t.long_axis).3)
        })
        .collect();
    let mut minima: Vec<(f64, f64)> = (0..72)
        .filter(|&i| grid[i].1 <= grid[(i + 71) % 72].1 && grid[i].1 <= grid[(i + 1) % 72].1)
        .map(|i| grid[i])
        .collect();
    minima.sort_by(|a, b| a.1.total_cmp(&b.1));
    minima.truncate(6);
    let mut out = Vec::with_capacity(minima.len());
    for (d, _) in minima {
        let mut track = alloc::vec![d; n];
        let mut rel = t.relative(&track);
        let (mut j1, mut j2, mut k, mut e) = t.axes(&rel, t.long_axis);
        for _ in 0..MAX_ITERATIONS {
            let next = t.track(j1, j2, k);
            let next_rel = t.relative(&next);
            let (a, b, kk, ne) = t.axes(&next_rel, j2);
            if !(ne < e) {
                break;
            }
            let gain = e - ne;
            (track, rel, j1, j2, k, e) = (next, next_rel, a, b, kk, ne);
            if gain < 1e-12 {
                break;
            }
        }
        out.push(t.axes_report(&rel, track[0], j1, j2, e));
    }
    (!out.is_empty()).then_some(out)
}
