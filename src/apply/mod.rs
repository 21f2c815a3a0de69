//! The run-time path (3.11)–(3.13) for live frames and whole recordings:
//! validated, allocation-free, structure-of-arrays.
//!
//! See the crate docs' [hot-loop contract](crate#the-hot-loop) for what is
//! checked, what is allocated and the layouts, and [`crate::simd`] for the
//! kernels and the paths they run on.
//!
//! `simd` (public as [`crate::simd`]) holds the kernels, their `Kernel`
//! and `dispatch`, the `Wide` lanes and the per-ISA backends. It uses the
//! math and the calibration; nothing of the body, the formats or the
//! live system.

pub(crate) mod error;
pub mod simd;

pub use error::ApplyError;

use alloc::vec;
use alloc::vec::Vec;

use glam::Quat;

use crate::apply::simd::{
    BatchArgs, BatchOut, BySample, F1, F4, SimdPath, Wide, batch_kernel, frame_kernel,
};
use crate::calib::{Calibration, SensorId};
use crate::math::rotation::{Fault, check_quat};

/// The error for the bad sample `s` of a frame-major run of `n` sensors.
#[cold]
fn bad_sample(samples: &[Quat], s: usize, n: usize) -> ApplyError {
    let fault = match check_quat(samples[s]) {
        Err(fault) => fault,
        // At the boundary the kernel's f32 rule and the f64 one can differ
        // by a rounding: report the norm the kernel saw.
        Ok(_) => Fault::NotUnit {
            norm: samples[s].length(),
        },
    };
    ApplyError::BadSample {
        frame: s / n,
        sensor: s % n,
        name: None,
        fault,
    }
}

/// What [`frame_kernel`] takes, for [`dispatch`].
struct FrameArgs<'a> {
    samples: &'a [Quat],
    offsets: &'a [Quat],
    g: Quat,
    g_norm2: f32,
    body_from_seg: &'a mut [Quat],
    glob_from_seg: &'a mut [Quat],
}

/// A kernel, run on any lane type: what [`dispatch`] runs on a path.
trait Kernel {
    type Output;
    fn run<W: Wide>(self, t: W::Token) -> Self::Output;
}

impl Kernel for FrameArgs<'_> {
    type Output = Option<usize>;
    #[inline(always)]
    fn run<W: Wide>(self, t: W::Token) -> Option<usize> {
        frame_kernel::<W>(
            t,
            self.samples,
            self.offsets,
            self.g,
            self.g_norm2,
            self.body_from_seg,
            self.glob_from_seg,
        )
    }
}

/// What [`batch_kernel`] takes, for [`dispatch`].
struct BatchRun<'a, O> {
    args: BatchArgs<'a>,
    frames: &'a [Quat],
    out: O,
}

impl<O: BatchOut> Kernel for BatchRun<'_, O> {
    type Output = Result<(), usize>;
    #[inline(always)]
    fn run<W: Wide>(self, t: W::Token) -> Result<(), usize> {
        batch_kernel::<W>(t, self.args, self.frames, self.out)
    }
}

/// A kernel run under a pulp token: a struct, not a closure, so that
/// everything inlines into pulp's target-feature function (a closure was
/// seen not to be, making every intrinsic a call).
#[cfg(target_arch = "x86_64")]
struct Under<T, K> {
    token: T,
    kernel: K,
}

#[cfg(target_arch = "x86_64")]
impl<K: Kernel> pulp::NullaryFnOnce for Under<pulp::x86::V3, K> {
    type Output = K::Output;
    #[inline(always)]
    fn call(self) -> K::Output {
        self.kernel.run::<simd::F8>(self.token)
    }
}

#[cfg(target_arch = "x86_64")]
impl<K: Kernel> pulp::NullaryFnOnce for Under<pulp::x86::V4, K> {
    type Output = K::Output;
    #[inline(always)]
    fn call(self) -> K::Output {
        self.kernel.run::<simd::F16>(self.token)
    }
}

/// Runs `kernel` on `path`, or says it is not there.
#[inline]
fn dispatch<K: Kernel>(path: SimdPath, kernel: K) -> Result<K::Output, ApplyError> {
    match path {
        SimdPath::Portable => return Ok(kernel.run::<F1>(())),
        SimdPath::Sse2 | SimdPath::Neon if path.is_available() => {
            return Ok(kernel.run::<F4>(()));
        }
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx2 => {
            if let Some(token) = pulp::x86::V3::try_new() {
                return Ok(token.vectorize(Under { token, kernel }));
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => {
            if let Some(token) = pulp::x86::V4::try_new() {
                return Ok(token.vectorize(Under { token, kernel }));
            }
        }
        _ => {}
    }
    Err(ApplyError::PathUnavailable { path })
}

/// Lanes of offsets a pose holds: a multiple of the widest path's.
const OFFSET_LANES: usize = 16;

impl Calibration {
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
        let mut offsets = vec![Quat::IDENTITY; n.next_multiple_of(OFFSET_LANES)];
        offsets[..n].copy_from_slice(&self.sensor_from_seg);
        Pose {
            glob_from_body: Quat::IDENTITY,
            glob_from_seg: vec![Quat::IDENTITY; n],
            body_from_seg: vec![Quat::IDENTITY; n],
            staged_glob: vec![Quat::IDENTITY; n],
            staged_body: vec![Quat::IDENTITY; n],
            offsets,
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
    /// [`ApplyError::WrongLength`] if `frame` has not one quaternion per sensor,
    /// or `pose` was made for a calibration with another number of sensors;
    /// [`ApplyError::BadSample`] (frame 0, naming the sensor) for a non-finite
    /// quaternion or one whose norm is further from 1 than
    /// [`NORM_TOLERANCE`](crate::rotation::NORM_TOLERANCE). On error the pose's results are left as they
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
    pub fn apply(&self, frame: &[Quat], pose: &mut Pose) -> Result<(), ApplyError> {
        self.apply_on(SimdPath::detected(), frame, pose)
    }

    /// As [`apply`](Calibration::apply), on the path `path` of the hot loop
    /// rather than the one [`SimdPath::detected`] chooses: to compare
    /// paths, or to measure them. Every path gives the same results to
    /// within rounding and the same errors.
    ///
    /// # Errors
    ///
    /// [`ApplyError::PathUnavailable`] where this build or CPU lacks `path`;
    /// otherwise as [`apply`](Calibration::apply).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, SimdPath, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let (mut a, mut b) = (calibration.new_pose(), calibration.new_pose());
    /// calibration.apply_on(SimdPath::Portable, session.frame(7), &mut a)?;
    /// calibration.apply(session.frame(7), &mut b)?;
    /// for (p, q) in a.body_from_seg_all().iter().zip(b.body_from_seg_all()) {
    ///     assert!(p.abs_diff_eq(*q, 1e-6));
    /// }
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn apply_on(
        &self,
        path: SimdPath,
        frame: &[Quat],
        pose: &mut Pose,
    ) -> Result<(), ApplyError> {
        let n = self.sensors.len();
        if frame.len() != n {
            return Err(ApplyError::WrongLength {
                expected: n,
                got: frame.len(),
            });
        }
        if pose.body_from_seg.len() != n {
            return Err(ApplyError::WrongLength {
                expected: n,
                got: pose.body_from_seg.len(),
            });
        }
        let body_from_ref = self.sensors[self.reference].body_from_sensor;
        let q_ref = frame[self.reference];
        // Computed into the staging buffers, swapped in only if all is well:
        // an error leaves the results as they were. (3.11) inverted,
        // unnormalised: body_from_glob = body_from_p * q_p^-1.
        let bad = dispatch(
            path,
            FrameArgs {
                samples: frame,
                offsets: &pose.offsets,
                g: body_from_ref * q_ref.conjugate(),
                g_norm2: q_ref.length_squared(),
                body_from_seg: &mut pose.staged_body,
                glob_from_seg: &mut pose.staged_glob,
            },
        )?;
        if let Some(k) = bad {
            return Err(bad_sample(frame, k, n));
        }
        core::mem::swap(&mut pose.body_from_seg, &mut pose.staged_body);
        core::mem::swap(&mut pose.glob_from_seg, &mut pose.staged_glob);
        // (3.11), normalised; the reference sample passed the check.
        let glob_from_body = crate::calib::formulas::body_in_global(q_ref, body_from_ref);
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
    /// allocation. See the
    /// [hot-loop contract](crate#the-hot-loop).
    ///
    /// # Errors
    ///
    /// [`ApplyError::NotWholeFrames`] if `frames.len()` is not a multiple of the
    /// number of sensors; [`ApplyError::WrongLength`] if `body_from_seg` is not as
    /// long as `frames`; [`ApplyError::BadSample`], naming the frame and the
    /// sensor, for the first non-finite or non-unit quaternion. On that
    /// error every frame before the one named has been written; the entries
    /// of that frame and of later frames are left as they were.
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
    pub fn apply_batch(
        &self,
        frames: &[Quat],
        body_from_seg: &mut [Quat],
    ) -> Result<(), ApplyError> {
        self.apply_batch_on(SimdPath::detected(), frames, body_from_seg)
    }

    /// As [`apply_batch`](Calibration::apply_batch), on the path `path` of
    /// the hot loop rather than the one [`SimdPath::detected`] chooses.
    ///
    /// # Errors
    ///
    /// [`ApplyError::PathUnavailable`] where this build or CPU lacks `path`;
    /// otherwise as [`apply_batch`](Calibration::apply_batch).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Quat, SimdPath, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut a = vec![Quat::IDENTITY; session.readings.len()];
    /// let mut b = a.clone();
    /// calibration.apply_batch_on(SimdPath::Portable, &session.readings, &mut a)?;
    /// for path in SimdPath::ALL.into_iter().filter(|p| p.is_available()) {
    ///     calibration.apply_batch_on(path, &session.readings, &mut b)?;
    ///     assert!(a.iter().zip(&b).all(|(p, q)| p.abs_diff_eq(*q, 1e-6)), "{path}");
    /// }
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn apply_batch_on(
        &self,
        path: SimdPath,
        frames: &[Quat],
        body_from_seg: &mut [Quat],
    ) -> Result<(), ApplyError> {
        let n = self.sensors.len();
        if !frames.len().is_multiple_of(n) {
            return Err(ApplyError::NotWholeFrames {
                len: frames.len(),
                n_sensors: n,
            });
        }
        if body_from_seg.len() != frames.len() {
            return Err(ApplyError::WrongLength {
                expected: frames.len(),
                got: body_from_seg.len(),
            });
        }
        let run = BatchRun {
            args: self.batch_args(),
            frames,
            out: body_from_seg,
        };
        dispatch(path, run)?.map_err(|s| bad_sample(frames, s, n))
    }

    /// What the batch kernel needs of this calibration.
    fn batch_args(&self) -> BatchArgs<'_> {
        BatchArgs {
            sensor_from_seg: &self.sensor_from_seg,
            reference: self.reference,
            body_from_ref: self.sensors[self.reference].body_from_sensor,
        }
    }

    /// As [`apply_batch`](Calibration::apply_batch), the results component
    /// by component: sensor `i`'s `body_from_seg` component `k` (x, y, z,
    /// w) of frame `f` at `out[(i * 4 + k) * stride + f]`, for the
    /// pipeline's batch, whose joint angles read them in lanes. `frames`
    /// holds whole frames, at most `stride` of them. On `path`, as
    /// [`apply_batch_on`](Calibration::apply_batch_on).
    pub(crate) fn apply_batch_by_sample(
        &self,
        path: SimdPath,
        frames: &[Quat],
        out: &mut [f32],
        stride: usize,
    ) -> Result<(), ApplyError> {
        let n = self.sensors.len();
        let n_frames = frames.len() / n;
        if !frames.len().is_multiple_of(n) || n_frames > stride {
            return Err(ApplyError::NotWholeFrames {
                len: frames.len(),
                n_sensors: n,
            });
        }
        if out.len() != n * 4 * stride {
            return Err(ApplyError::WrongLength {
                expected: n * 4 * stride,
                got: out.len(),
            });
        }
        let run = BatchRun {
            args: self.batch_args(),
            frames,
            out: BySample { out, stride },
        };
        dispatch(path, run)?.map_err(|s| bad_sample(frames, s, n))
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
    /// Every sensor's `sensor_from_seg`, then identities to a multiple of
    /// [`OFFSET_LANES`].
    offsets: Vec<Quat>,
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

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use crate::calib::Method;
    use crate::calib::options::CalibrationOptions;
    use crate::sim::{Session, SessionConfig};

    #[test]
    fn by_sample_holds_apply_batchs_results_component_by_component_on_every_path() {
        let session = Session::generate(&SessionConfig::default());
        let cal = session
            .calibrator(CalibrationOptions::default())
            .unwrap()
            .finish(Method::Robust)
            .unwrap();
        let n = cal.sensors().len();
        // 37 frames: full groups of every width and a part group
        let frames = &session.readings[..37 * n];
        let mut aos = vec![Quat::IDENTITY; frames.len()];
        cal.apply_batch(frames, &mut aos).unwrap();
        let stride = 40;
        for path in SimdPath::ALL.into_iter().filter(|p| p.is_available()) {
            let mut soa = vec![f32::NAN; n * 4 * stride];
            cal.apply_batch_by_sample(path, frames, &mut soa, stride)
                .unwrap();
            for f in 0..37 {
                for s in 0..n {
                    let q = aos[f * n + s];
                    let got = [0, 1, 2, 3].map(|k| soa[(s * 4 + k) * stride + f]);
                    let got = Quat::from_xyzw(got[0], got[1], got[2], got[3]);
                    assert!(
                        got.abs_diff_eq(q, 1e-6),
                        "{path}: frame {f} sensor {s}: {got} {q}"
                    );
                }
            }
            // nothing past the frames given
            assert!(soa[37..stride].iter().all(|v| v.is_nan()), "{path}");
        }
    }
}
