//! The run-time path (3.11)–(3.13) for live frames and whole recordings:
//! validated, allocation-free, structure-of-arrays.
//!
//! See the crate docs' [hot-loop contract](crate#the-hot-loop) for what is
//! checked, what is allocated and the layouts.
//!
//! The kernel works on four samples at a time, one glam [`Vec4`] per
//! quaternion component (SSE2 on x86-64, NEON on aarch64, scalar
//! elsewhere): four samples are loaded and transposed to lanes, multiplied
//! out in lanes, checked, normalised and made canonical in lanes, and
//! transposed back. Nothing branches on the data but the rare error.

use alloc::vec;
use alloc::vec::Vec;

use glam::{Mat4, Quat, Vec4};

use crate::calibrate::{Calibration, SensorId};
use crate::error::{Error, Fault};
use crate::rotation::{NORM_TOLERANCE, check_quat};

/// Sensors staged at once by [`Calibration::apply_batch`] (for four frames
/// each): its stack scratch is 2 KiB (for embedded targets).
const STAGED_SENSORS: usize = 32;

/// Accepted range of a sample's squared norm: `|q|` within
/// [`NORM_TOLERANCE`] of 1, the crate's input rule.
const NORM2_MIN: f32 = (1.0 - NORM_TOLERANCE) * (1.0 - NORM_TOLERANCE);
const NORM2_MAX: f32 = (1.0 + NORM_TOLERANCE) * (1.0 + NORM_TOLERANCE);

/// Four quaternions in lanes: one vector per component `[w, x, y, z]`.
type Lanes4 = [Vec4; 4];

/// `a * b`, Hamilton, lane by lane.
#[inline(always)]
fn mul(a: Lanes4, b: Lanes4) -> Lanes4 {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]
}

/// `1 / sqrt(x)` for `x` near 1, by its Taylor series to fourth order:
///
/// ```text
/// 1 / sqrt(1 + d) = 1 - d/2 + 3d^2/8 - 5d^3/16 + 35d^4/128 - ...
/// ```
///
/// Relative error below 3e-8 for `x` in `[0.96, 1.04]` (the product of two
/// accepted squared norms), so that rounding dominates; no square root, no
/// division.
#[inline(always)]
fn inv_sqrt_near_one(x: Vec4) -> Vec4 {
    let d = x - Vec4::ONE;
    let c = |v: f32| Vec4::splat(v);
    Vec4::ONE + d * (c(-0.5) + d * (c(0.375) + d * (c(-0.3125) + d * c(0.273_437_5))))
}

/// `q` scaled by `scale` (positive) and made canonical, lane by lane: the
/// sign of `w` decides, or that of the first non-zero of `x`, `y`, `z`
/// where `w == 0`, as [`canonical`](crate::rotation::canonical) does.
#[inline(always)]
fn scaled_canonical(q: Lanes4, scale: Vec4) -> Lanes4 {
    let [w, x, y, z] = q;
    let zero = Vec4::ZERO;
    let lead = Vec4::select(
        w.cmpne(zero),
        w,
        Vec4::select(x.cmpne(zero), x, Vec4::select(y.cmpne(zero), y, z)),
    );
    let s = Vec4::select(lead.cmplt(zero), -scale, scale);
    [w * s, x * s, y * s, z * s]
}

/// Four samples, transposed to lanes.
#[inline(always)]
fn load(q: [Quat; 4]) -> Lanes4 {
    let m = Mat4::from_cols(q[0].into(), q[1].into(), q[2].into(), q[3].into()).transpose();
    // the rows of the original were x, y, z, w
    [m.w_axis, m.x_axis, m.y_axis, m.z_axis]
}

/// Lanes transposed back to four quaternions.
#[inline(always)]
fn store(l: Lanes4) -> [Quat; 4] {
    let [w, x, y, z] = l;
    let m = Mat4::from_cols(x, y, z, w).transpose();
    [
        Quat::from_vec4(m.x_axis),
        Quat::from_vec4(m.y_axis),
        Quat::from_vec4(m.z_axis),
        Quat::from_vec4(m.w_axis),
    ]
}

/// Per-lane constants in structure-of-arrays form: components `[w, x, y,
/// z]`, then a fifth array (the reference's squared norm, for `g`).
#[derive(Debug, Clone)]
struct Soa<S> {
    c: [S; 5],
}

impl<S: AsRef<[f32]>> Soa<S> {
    #[inline(always)]
    fn lanes(&self, k: usize) -> (Lanes4, Vec4) {
        let v = |i: usize| Vec4::from_slice(&self.c[i].as_ref()[k..k + 4]);
        ([v(0), v(1), v(2), v(3)], v(4))
    }
}

impl<S: AsMut<[f32]>> Soa<S> {
    /// Lanes `lane..lane + len` get the rotation `q`'s components.
    #[inline]
    fn fill(&mut self, q: Quat, extra: f32, lane: usize, len: usize) {
        let v = [q.w, q.x, q.y, q.z, extra];
        for (c, value) in self.c.iter_mut().zip(v) {
            c.as_mut()[lane..lane + len].fill(value);
        }
    }

    /// Lanes `lane..` get the rotations `qs`, one each.
    #[inline]
    fn set(&mut self, qs: &[Quat], lane: usize) {
        for (k, q) in qs.iter().enumerate() {
            let v = [q.w, q.x, q.y, q.z, 1.0];
            for (c, value) in self.c.iter_mut().zip(v) {
                c.as_mut()[lane + k] = value;
            }
        }
    }
}

/// `q` scaled by `scale` (positive) with the sign of `w`, lane by lane:
/// canonical wherever `w != 0`; the caller sends the (measure-zero) lanes
/// with `w == 0` to [`scaled_canonical`].
#[inline(always)]
fn scaled_by_sign_of_w(q: Lanes4, scale: Vec4) -> Lanes4 {
    let s = scale.copysign(q[0]);
    [q[0] * s, q[1] * s, q[2] * s, q[3] * s]
}

/// `q` scaled by `scale` and made canonical: the fast rule, and the full
/// one where a lane has `w == 0` (a half turn, seen only in constructed
/// data).
#[inline(always)]
fn normalised_canonical(q: Lanes4, scale: Vec4) -> Lanes4 {
    if q[0].cmpeq(Vec4::ZERO).any() {
        scaled_canonical(q, scale)
    } else {
        scaled_by_sign_of_w(q, scale)
    }
}

/// One block of four samples in lanes, with their offsets `o` and frame
/// constants `g` (`body_from_glob` and `|q_ref|^2`) in lanes:
/// `body_from_seg`, `glob_from_seg` (if `GLOB`), and the mask of lanes
/// that fail the input rule.
#[inline(always)]
fn block<const GLOB: bool>(
    q: [Quat; 4],
    o: Lanes4,
    g: Lanes4,
    g_norm2: Vec4,
) -> ([Quat; 4], [Quat; 4], u32) {
    let q = load(q);
    let n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    // NaN and infinity fail both comparisons.
    let ok = n2.cmpge(Vec4::splat(NORM2_MIN)) & n2.cmple(Vec4::splat(NORM2_MAX));
    let p = mul(q, o); // (3.12)
    let r = mul(g, p); // (3.13)
    let body = store(normalised_canonical(r, inv_sqrt_near_one(n2 * g_norm2)));
    let glob = if GLOB {
        store(normalised_canonical(p, inv_sqrt_near_one(n2)))
    } else {
        [Quat::IDENTITY; 4]
    };
    (body, glob, !ok.bitmask() & 0xf)
}

/// A rotation in every lane.
#[inline(always)]
fn splat(q: Quat) -> Lanes4 {
    [
        Vec4::splat(q.w),
        Vec4::splat(q.x),
        Vec4::splat(q.y),
        Vec4::splat(q.z),
    ]
}

/// The kernel of [`Calibration::apply`], lanes across the sensors of one
/// frame: for each sample `q` with its lane's offset `o`, (3.12)
/// `p = q * o` and (3.13) `r = g * p` with the frame's `g`, normalised and
/// canonical, into `body_from_seg` and `glob_from_seg`. The lanes of `o`
/// reach past `samples` to a multiple of 4. Writes every result and returns
/// the first sample that fails the input rule.
#[inline(always)]
fn frame_kernel<O: AsRef<[f32]>>(
    samples: &[Quat],
    o: &Soa<O>,
    g: Quat,
    g_norm2: f32,
    body_from_seg: &mut [Quat],
    glob_from_seg: &mut [Quat],
) -> Option<usize> {
    let (g, g_norm2) = (splat(g), Vec4::splat(g_norm2));
    let mut bad_at = None;
    let mut note = |k: usize, bad: u32| {
        if bad != 0 && bad_at.is_none() {
            bad_at = Some(k + bad.trailing_zeros() as usize);
        }
    };
    let full = samples.len() / 4 * 4;
    for (b, ((q, body_out), glob_out)) in samples[..full]
        .chunks_exact(4)
        .zip(body_from_seg[..full].chunks_exact_mut(4))
        .zip(glob_from_seg[..full].chunks_exact_mut(4))
        .enumerate()
    {
        let (&[q0, q1, q2, q3], [b0, b1, b2, b3], [g0, g1, g2, g3]) = (q, body_out, glob_out)
        else {
            continue; // never: chunks of exactly 4
        };
        let (o4, _) = o.lanes(4 * b);
        let (body, glob, bad) = block::<true>([q0, q1, q2, q3], o4, g, g_norm2);
        [*b0, *b1, *b2, *b3] = body;
        [*g0, *g1, *g2, *g3] = glob;
        note(4 * b, bad);
    }
    let tail = samples.len() - full;
    if tail > 0 {
        let mut q = [Quat::IDENTITY; 4];
        for (q, &s) in q.iter_mut().zip(&samples[full..]) {
            *q = s;
        }
        let (o4, _) = o.lanes(full);
        let (body, glob, bad) = block::<true>(q, o4, g, g_norm2);
        for (out, r) in body_from_seg[full..].iter_mut().zip(body) {
            *out = r;
        }
        for (out, r) in glob_from_seg[full..].iter_mut().zip(glob) {
            *out = r;
        }
        note(full, bad & ((1 << tail) - 1));
    }
    bad_at
}

/// The error for the bad sample `s` of a frame-major run of `n` sensors.
#[cold]
fn bad_sample(samples: &[Quat], s: usize, n: usize) -> Error {
    let fault = match check_quat(samples[s]) {
        Err(fault) => fault,
        // At the boundary the kernel's f32 rule and the f64 one can differ
        // by a rounding: report the norm the kernel saw.
        Ok(_) => Fault::NotUnit {
            norm: samples[s].length(),
        },
    };
    Error::BadSample {
        frame: s / n,
        sensor: s % n,
        name: None,
        fault,
    }
}

impl Calibration {
    /// Every sensor's `sensor_from_seg`, lane by lane from lane 0, in a
    /// structure of arrays of `lanes` lanes (a multiple of 4).
    fn offsets_soa(&self, lanes: usize) -> Soa<Vec<f32>> {
        let mut o = Soa {
            c: core::array::from_fn(|_| vec![0.0; lanes]),
        };
        o.fill(Quat::IDENTITY, 1.0, 0, lanes);
        o.set(&self.sensor_from_seg, 0);
        o
    }

    /// A pose to [`apply`](Calibration::apply) frames to: reusable output
    /// buffers, and the kernel's scratch, for this calibration's sensors.
    /// Allocates; [`apply`](Calibration::apply) does not.
    ///
    /// # Example
    ///
    /// See [`Calibration::apply`].
    #[must_use]
    pub fn new_pose(&self) -> Pose {
        let n = self.sensors.len();
        let lanes = n.next_multiple_of(4);
        Pose {
            glob_from_body: Quat::IDENTITY,
            glob_from_seg: vec![Quat::IDENTITY; n],
            body_from_seg: vec![Quat::IDENTITY; n],
            staged_glob: vec![Quat::IDENTITY; n],
            staged_body: vec![Quat::IDENTITY; n],
            offsets: self.offsets_soa(lanes),
        }
    }

    /// Formulas (3.11)–(3.13) for one frame: the body frame, every
    /// segment in the world, and every segment relative to the body.
    ///
    /// ```text
    /// (3.11)  glob_from_body    = q_p * body_from_p^-1
    /// (3.12)  glob_from_seg_i   = q_i * seg_from_i^-1
    /// (3.13)  body_from_seg_i   = glob_from_body^-1 * glob_from_seg_i
    /// ```
    ///
    /// where `q_i` is `frame[i]`, `glob_from_sensor` of sensor `i` in the
    /// order the sensors were added, and `p` is the reference sensor. Every
    /// result is normalised (inputs within the tolerance are accepted, not
    /// assumed unit) and canonical, and equals the composition of
    /// [`formulas::body_in_global`](crate::formulas::body_in_global),
    /// [`segment_in_global`](crate::formulas::segment_in_global) and
    /// [`segment_in_body`](crate::formulas::segment_in_body) on the
    /// normalised inputs to within 1e-6. No allocation. See the
    /// [hot-loop contract](crate#the-hot-loop).
    ///
    /// Frames and signs follow the crate's [conventions](crate#conventions).
    ///
    /// # Errors
    ///
    /// [`Error::WrongLength`] if `frame` has not one quaternion per sensor,
    /// or `pose` was made for a calibration with another number of sensors;
    /// [`Error::BadSample`] (frame 0, naming the sensor) for a non-finite
    /// quaternion or one whose norm is further from 1 than
    /// [`NORM_TOLERANCE`]. On error the pose's results are left as they
    /// were.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig, R_THIGH}};
    /// use mimu_calib::rotation::angle_between_rad;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let thigh = calibration.sensor_id("r_thigh").expect("named so");
    /// let mut pose = calibration.new_pose();
    /// for k in session.phases.movement.clone() {
    ///     calibration.apply(session.frame(k), &mut pose)?;
    ///     let truth = session.truth.glob_from_seg(k)[R_THIGH];
    ///     assert!(angle_between_rad(pose.glob_from_seg(thigh), truth).to_degrees() < 0.01);
    /// }
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn apply(&self, frame: &[Quat], pose: &mut Pose) -> Result<(), Error> {
        let n = self.sensors.len();
        if frame.len() != n {
            return Err(Error::WrongLength {
                expected: n,
                got: frame.len(),
            });
        }
        if pose.body_from_seg.len() != n {
            return Err(Error::WrongLength {
                expected: n,
                got: pose.body_from_seg.len(),
            });
        }
        let body_from_ref = self.sensors[self.reference].body_from_sensor;
        let q_ref = frame[self.reference];
        // Computed into the staging buffers, swapped in only if all is well:
        // an error leaves the results as they were. (3.11) inverted,
        // unnormalised: body_from_glob = body_from_p * q_p^-1.
        if let Some(k) = frame_kernel(
            frame,
            &pose.offsets,
            body_from_ref * q_ref.conjugate(),
            q_ref.length_squared(),
            &mut pose.staged_body,
            &mut pose.staged_glob,
        ) {
            return Err(bad_sample(frame, k, n));
        }
        core::mem::swap(&mut pose.body_from_seg, &mut pose.staged_body);
        core::mem::swap(&mut pose.glob_from_seg, &mut pose.staged_glob);
        // (3.11), normalised; the reference sample passed the check.
        let glob_from_body = crate::formulas::body_in_global(q_ref, body_from_ref);
        pose.glob_from_body = glob_from_body * (1.0 / q_ref.length());
        Ok(())
    }

    /// Formula (3.13) (through (3.11) and (3.12)) for every sample of many
    /// frames: `body_from_seg` of every sensor of every frame.
    ///
    /// `frames` holds whole frames back to back (frame-major:
    /// `frames[f * n + i]` is sensor `i` of frame `f`, `n` sensors in the
    /// order added); `body_from_seg` receives the results in the same
    /// layout. Results are as those of [`apply`](Calibration::apply). No
    /// allocation; about 2 KiB of stack. See the
    /// [hot-loop contract](crate#the-hot-loop).
    ///
    /// # Errors
    ///
    /// [`Error::NotWholeFrames`] if `frames.len()` is not a multiple of the
    /// number of sensors; [`Error::WrongLength`] if `body_from_seg` is not as
    /// long as `frames`; [`Error::BadSample`], naming the frame and the
    /// sensor, for the first non-finite or non-unit quaternion. On that
    /// error every frame before the one named has been written; the entries
    /// of that frame and of later frames are left as they were (with more
    /// than 32 sensors, some of the named frame's may have been written).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Quat, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut body_from_seg = vec![Quat::IDENTITY; session.readings.len()];
    /// calibration.apply_batch(&session.readings, &mut body_from_seg)?;
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn apply_batch(&self, frames: &[Quat], body_from_seg: &mut [Quat]) -> Result<(), Error> {
        let n = self.sensors.len();
        if frames.len() % n != 0 {
            return Err(Error::NotWholeFrames {
                len: frames.len(),
                n_sensors: n,
            });
        }
        if body_from_seg.len() != frames.len() {
            return Err(Error::WrongLength {
                expected: frames.len(),
                got: body_from_seg.len(),
            });
        }
        let reference = self.reference;
        let body_from_ref = self.sensors[reference].body_from_sensor;
        let n_frames = frames.len() / n;
        // Lanes across four frames, sensor by sensor: the offset is one
        // constant per sensor, the frame constants one load per group.
        // Results are staged, sensor-major, and written once the group's
        // sensors have passed the check.
        let mut staged = [Quat::IDENTITY; 4 * STAGED_SENSORS];
        for f0 in (0..n_frames).step_by(4) {
            let nf = (n_frames - f0).min(4);
            let mut g4 = [Quat::IDENTITY; 4];
            let mut g_norm2 = [1.0f32; 4];
            for j in 0..nf {
                let q_ref = frames[(f0 + j) * n + reference];
                // (3.11) inverted, unnormalised: body_from_glob = body_from_p * q_p^-1.
                g4[j] = body_from_ref * q_ref.conjugate();
                g_norm2[j] = q_ref.length_squared();
            }
            let (g, g_norm2) = (load(g4), Vec4::from_array(g_norm2));
            for i0 in (0..n).step_by(STAGED_SENSORS) {
                let i1 = (i0 + STAGED_SENSORS).min(n);
                // The first bad lane (frame) seen, and its sensor.
                let mut bad_at: Option<(u32, usize)> = None;
                for i in i0..i1 {
                    let mut q = [Quat::IDENTITY; 4];
                    for (j, q) in q.iter_mut().enumerate().take(nf) {
                        *q = frames[(f0 + j) * n + i];
                    }
                    let o = splat(self.sensor_from_seg[i]);
                    let (body, _, bad) = block::<false>(q, o, g, g_norm2);
                    staged[4 * (i - i0)..4 * (i - i0) + 4].copy_from_slice(&body);
                    let bad = bad & ((1 << nf) - 1);
                    if bad != 0 {
                        let lane = bad.trailing_zeros();
                        if bad_at.is_none_or(|(l, _)| lane < l) {
                            bad_at = Some((lane, i));
                        }
                    }
                }
                // Whole frames before the bad one, or all of them.
                let good = bad_at.map_or(nf, |(lane, _)| lane as usize);
                for j in 0..good {
                    let row = &mut body_from_seg[(f0 + j) * n + i0..(f0 + j) * n + i1];
                    for (k, out) in row.iter_mut().enumerate() {
                        *out = staged[4 * k + j];
                    }
                }
                if let Some((lane, i)) = bad_at {
                    return Err(bad_sample(frames, (f0 + lane as usize) * n + i, n));
                }
            }
        }
        Ok(())
    }
}

/// The result of [`Calibration::apply`] on one frame, and the buffers it is
/// computed in: make one with [`Calibration::new_pose`] and reuse it.
///
/// Every rotation is normalised and canonical; see the
/// [conventions](crate#conventions).
#[derive(Debug, Clone)]
pub struct Pose {
    glob_from_body: Quat,
    glob_from_seg: Vec<Quat>,
    body_from_seg: Vec<Quat>,
    staged_glob: Vec<Quat>,
    staged_body: Vec<Quat>,
    offsets: Soa<Vec<f32>>,
}

impl Pose {
    /// The body frame in the world, (3.11).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::rotation::angle_between_rad;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pose = calibration.new_pose();
    /// let k = session.n_frames() - 1;
    /// calibration.apply(session.frame(k), &mut pose)?;
    /// assert!(angle_between_rad(pose.glob_from_body(), session.truth.glob_from_body[k]).to_degrees() < 0.01);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn glob_from_body(&self) -> Quat {
        self.glob_from_body
    }

    /// Sensor `id`'s segment in the world, (3.12).
    ///
    /// # Panics
    ///
    /// If `id` is not a sensor of the calibration that made this pose.
    ///
    /// # Example
    ///
    /// See [`Calibration::apply`].
    #[must_use]
    pub fn glob_from_seg(&self, id: SensorId) -> Quat {
        self.glob_from_seg[id.index()]
    }

    /// Sensor `id`'s segment relative to the body, (3.13).
    ///
    /// # Panics
    ///
    /// If `id` is not a sensor of the calibration that made this pose.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Quat, sim::{Session, SessionConfig}};
    /// use mimu_calib::rotation::angle_between_rad;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pose = calibration.new_pose();
    /// calibration.apply(session.frame(0), &mut pose)?; // N-pose
    /// let thigh = calibration.sensor_id("r_thigh").expect("named so");
    /// assert!(angle_between_rad(pose.body_from_seg(thigh), Quat::IDENTITY).to_degrees() < 0.01);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn body_from_seg(&self, id: SensorId) -> Quat {
        self.body_from_seg[id.index()]
    }

    /// Every segment in the world, in sensor order, (3.12).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pose = calibration.new_pose();
    /// calibration.apply(session.frame(0), &mut pose)?;
    /// assert_eq!(pose.glob_from_seg_all().len(), 10);
    /// assert_eq!(pose.body_from_seg_all().len(), 10);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn glob_from_seg_all(&self) -> &[Quat] {
        &self.glob_from_seg
    }

    /// Every segment relative to the body, in sensor order, (3.13).
    ///
    /// # Example
    ///
    /// See [`Pose::glob_from_seg_all`].
    #[must_use]
    pub fn body_from_seg_all(&self) -> &[Quat] {
        &self.body_from_seg
    }
}
