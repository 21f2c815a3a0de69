//! The hot loop's kernels, one generic implementation over the lane types
//! of every path, and the choice of path at run time.
//!
//! | path | lanes | where |
//! |---|---|---|
//! | [`SimdPath::Portable`] | 1, plain `f32` | everywhere: the reference the others are tested against |
//! | [`SimdPath::Sse2`] | 4, glam's `Vec4` | x86 and x86-64 (SSE2 is part of x86-64) |
//! | [`SimdPath::Neon`] | 4, glam's `Vec4` | aarch64 (NEON is part of it) |
//! | [`SimdPath::Avx2`] | 8, AVX2 + FMA through [pulp](https://docs.rs/pulp)'s safe intrinsics | x86-64 CPUs that have them, found at run time |
//! | [`SimdPath::Avx512`] | 16, AVX-512F through pulp | x86-64 CPUs that have it, found at run time |
//!
//! Every path runs the same generic code, over a lane type per path:
//! samples are loaded and transposed to one vector per quaternion
//! component, multiplied out ((3.12), (3.13)), checked, normalised and made
//! canonical in lanes, and transposed back. The wide paths transpose within
//! 128-bit lanes, so their lanes hold samples in a fixed permuted order
//! (sample `2p + l` in lane `4l + p` for AVX2, `4p + l` for AVX-512), the
//! same for samples, offsets and frame constants.

#![allow(clippy::inline_always)] // the kernels must inline into the dispatched target-feature code

use glam::Quat;

use crate::math::rotation::NORM_TOLERANCE;

mod portable;
mod vec4;
#[cfg(target_arch = "x86_64")]
mod x86;

pub(crate) use portable::F1;
pub(crate) use vec4::F4;
#[cfg(target_arch = "x86_64")]
pub(crate) use x86::{F8, F16};

/// Accepted range of a sample's squared norm: `|q|` within
/// [`NORM_TOLERANCE`] of 1, the crate's input rule.
pub(crate) const NORM2_MIN: f32 = (1.0 - NORM_TOLERANCE) * (1.0 - NORM_TOLERANCE);
pub(crate) const NORM2_MAX: f32 = (1.0 + NORM_TOLERANCE) * (1.0 + NORM_TOLERANCE);

/// A code path of the hot loop ([`Calibration::apply`](crate::Calibration::apply),
/// [`Calibration::apply_batch`](crate::Calibration::apply_batch)). Every path gives the
/// same results to within rounding (1e-6) and the same errors; they differ
/// in speed only. [`SimdPath::detected`] is what the hot loop takes;
/// [`Calibration::apply_on`](crate::Calibration::apply_on) and
/// [`Calibration::apply_batch_on`](crate::Calibration::apply_batch_on) force
/// one.
///
/// # Example
///
/// ```
/// use mimu_calib::SimdPath;
///
/// let path = SimdPath::detected();
/// assert!(path.is_available());
/// assert!(SimdPath::Portable.is_available()); // everywhere
/// println!("the hot loop runs on {path}");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum SimdPath {
    /// Plain `f32`, one sample at a time: every target.
    Portable,
    /// Four lanes of SSE2 (glam's `Vec4`): x86 and x86-64.
    Sse2,
    /// Four lanes of NEON (glam's `Vec4`): aarch64.
    Neon,
    /// Eight lanes of AVX2 with FMA: x86-64 CPUs that have them.
    Avx2,
    /// Sixteen lanes of AVX-512F: x86-64 CPUs that have it.
    Avx512,
}

impl core::fmt::Display for SimdPath {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Portable => "portable",
            Self::Sse2 => "SSE2",
            Self::Neon => "NEON",
            Self::Avx2 => "AVX2",
            Self::Avx512 => "AVX-512",
        })
    }
}

/// The path chosen, once: 0 unknown, then 1 + the index in `SimdPath::ALL`.
static DETECTED: core::sync::atomic::AtomicU8 = core::sync::atomic::AtomicU8::new(0);

impl SimdPath {
    /// Every path, fastest last.
    pub const ALL: [SimdPath; 5] = [
        SimdPath::Portable,
        SimdPath::Sse2,
        SimdPath::Neon,
        SimdPath::Avx2,
        SimdPath::Avx512,
    ];

    /// Whether this build, on this CPU, has the path.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::SimdPath;
    ///
    /// let here: Vec<SimdPath> = SimdPath::ALL.into_iter().filter(|p| p.is_available()).collect();
    /// assert!(here.contains(&SimdPath::Portable));
    /// ```
    #[must_use]
    pub fn is_available(self) -> bool {
        match self {
            Self::Portable => true,
            Self::Sse2 => cfg!(all(
                any(target_arch = "x86", target_arch = "x86_64"),
                target_feature = "sse2"
            )),
            Self::Neon => cfg!(all(target_arch = "aarch64", target_feature = "neon")),
            #[cfg(target_arch = "x86_64")]
            Self::Avx2 => pulp::x86::V3::try_new().is_some(),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512 => pulp::x86::V4::try_new().is_some(),
            #[cfg(not(target_arch = "x86_64"))]
            Self::Avx2 | Self::Avx512 => false,
        }
    }

    /// The path the hot loop takes on this CPU, found once and then
    /// remembered: AVX2 where the CPU has AVX2 and FMA, else SSE2 or NEON
    /// where the target has them, else portable.
    ///
    /// AVX-512 is not chosen by itself: on the machine it was measured on
    /// (an Intel Xeon with AVX-512), it did not beat AVX2 on batches from
    /// memory; force it with [`Calibration::apply_batch_on`](crate::Calibration::apply_batch_on)
    /// where it wins.
    ///
    /// # Example
    ///
    /// See [`SimdPath`].
    #[must_use]
    pub fn detected() -> SimdPath {
        use core::sync::atomic::Ordering;
        let known = DETECTED.load(Ordering::Relaxed);
        if known != 0 {
            return Self::ALL[usize::from(known - 1)];
        }
        let path = [Self::Avx2, Self::Sse2, Self::Neon]
            .into_iter()
            .find(|p| p.is_available())
            .unwrap_or(Self::Portable);
        let index = Self::ALL.iter().position(|p| *p == path).unwrap_or(0);
        #[allow(clippy::cast_possible_truncation)]
        DETECTED.store(index as u8 + 1, Ordering::Relaxed);
        path
    }
}

/// A vector of lanes of `f32`, with what the kernels need of it.
pub(crate) trait Wide: Copy {
    /// What makes the instructions available (pulp's proof of the CPU's
    /// features), or `()`.
    type Token: Copy;
    /// A lane mask.
    type Mask: Copy;
    /// The number of lanes.
    const LANES: usize;

    fn splat(t: Self::Token, v: f32) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    /// `self * b + c`.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `c - self * b`.
    fn neg_mul_add(self, b: Self, c: Self) -> Self;
    /// `self` (not negative) with the sign of `sign`.
    fn with_sign_of(self, sign: Self) -> Self;
    fn ne_zero(self) -> Self::Mask;
    fn lt_zero(self) -> Self::Mask;
    fn any_zero(self) -> bool;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// The lanes outside `[lo, hi]` (NaN included), one bit each.
    fn outside(self, lo: f32, hi: f32) -> u32;
    /// Which of the `LANES` samples loaded together lane `lane` holds.
    fn sample_of_lane(lane: usize) -> usize;
    /// Samples `get(0..LANES)`, transposed to lanes `[w, x, y, z]`.
    fn load(t: Self::Token, get: impl Fn(usize) -> Quat) -> [Self; 4];
    /// Lanes `[w, x, y, z]` transposed back: `put(j, sample j)` for every
    /// `j` in `0..LANES`.
    fn store(l: [Self; 4], put: impl FnMut(usize, Quat));
    /// Scalars `get(0..LANES)` in the lanes of the samples of the same
    /// indices.
    fn load_scalars(t: Self::Token, get: impl Fn(usize) -> f32) -> Self;
    /// The lanes in the order of their samples, into `out[..LANES]`.
    fn store_by_sample(self, out: &mut [f32]);
}

/// A rotation in every lane.
#[inline(always)]
fn splat4<W: Wide>(t: W::Token, q: Quat) -> [W; 4] {
    [
        W::splat(t, q.w),
        W::splat(t, q.x),
        W::splat(t, q.y),
        W::splat(t, q.z),
    ]
}

/// `a * b`, Hamilton, lane by lane.
#[inline(always)]
fn mul<W: Wide>(a: [W; 4], b: [W; 4]) -> [W; 4] {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [
        az.neg_mul_add(bz, ay.neg_mul_add(by, ax.neg_mul_add(bx, aw.mul(bw)))),
        az.neg_mul_add(by, ay.mul_add(bz, ax.mul_add(bw, aw.mul(bx)))),
        az.mul_add(bx, ay.mul_add(bw, ax.neg_mul_add(bz, aw.mul(by)))),
        az.mul_add(bw, ay.neg_mul_add(bx, ax.mul_add(by, aw.mul(bz)))),
    ]
}

/// The squared norm, lane by lane.
#[inline(always)]
fn norm2<W: Wide>(q: [W; 4]) -> W {
    q[3].mul_add(q[3], q[2].mul_add(q[2], q[1].mul_add(q[1], q[0].mul(q[0]))))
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
fn inv_sqrt_near_one<W: Wide>(t: W::Token, x: W) -> W {
    let one = W::splat(t, 1.0);
    let d = x.sub(one);
    let p = d.mul_add(W::splat(t, 0.273_437_5), W::splat(t, -0.3125));
    let p = d.mul_add(p, W::splat(t, 0.375));
    let p = d.mul_add(p, W::splat(t, -0.5));
    d.mul_add(p, one)
}

/// `q` scaled by `scale` (positive) and made canonical, lane by lane: the
/// sign of `w` decides, or that of the first non-zero of `x`, `y`, `z`
/// where `w == 0`, as [`canonical`](crate::rotation::canonical) does. The
/// full rule runs only where a lane has `w == 0` (a half turn, seen only in
/// constructed data).
#[inline(always)]
fn normalised_canonical<W: Wide>(q: [W; 4], scale: W) -> [W; 4] {
    let [w, x, y, z] = q;
    let s = if w.any_zero() {
        let lead = W::select(
            w.ne_zero(),
            w,
            W::select(x.ne_zero(), x, W::select(y.ne_zero(), y, z)),
        );
        // -scale, exactly, for the finite scale of an accepted sample
        let minus = scale.sub(scale).sub(scale);
        W::select(lead.lt_zero(), minus, scale)
    } else {
        scale.with_sign_of(w)
    };
    [w.mul(s), x.mul(s), y.mul(s), z.mul(s)]
}

/// The first of `mask`'s lanes in sample order.
#[inline(always)]
fn first_sample<W: Wide>(mask: u32) -> usize {
    let mut best = usize::MAX;
    let mut m = mask;
    while m != 0 {
        let lane = m.trailing_zeros() as usize;
        best = best.min(W::sample_of_lane(lane));
        m &= m - 1;
    }
    best
}

/// One block of `LANES` samples in lanes, with their offsets `o` and frame
/// constants `g` (`body_from_glob`, unnormalised) and `g_norm2` (`|q_ref|^2`):
/// `body_from_seg`, `glob_from_seg`, and the lanes that fail the input rule.
#[inline(always)]
fn block<W: Wide>(
    t: W::Token,
    q: [W; 4],
    o: [W; 4],
    g: [W; 4],
    g_norm2: W,
) -> ([W; 4], [W; 4], u32) {
    let n2 = norm2(q);
    let bad = n2.outside(NORM2_MIN, NORM2_MAX);
    let p = mul(q, o); // (3.12)
    let r = mul(g, p); // (3.13)
    let body = normalised_canonical(r, inv_sqrt_near_one(t, n2.mul(g_norm2)));
    let glob = normalised_canonical(p, inv_sqrt_near_one(t, n2));
    (body, glob, bad)
}

/// The kernel of [`Calibration::apply`](crate::Calibration::apply), lanes
/// across the sensors of one frame: for each sample `q` with its offset
/// `o` (`offsets` reach past `samples` to a multiple of 16), (3.12)
/// `p = q * o` and (3.13) `r = g * p`, normalised and canonical, into
/// `body_from_seg` and `glob_from_seg`. Writes every result and returns
/// the first sample that fails the input rule.
#[inline(always)]
pub(crate) fn frame_kernel<W: Wide>(
    t: W::Token,
    samples: &[Quat],
    offsets: &[Quat],
    g: Quat,
    g_norm2: f32,
    body_from_seg: &mut [Quat],
    glob_from_seg: &mut [Quat],
) -> Option<usize> {
    let lanes = W::LANES;
    let n = samples.len();
    let (g, g_norm2) = (splat4::<W>(t, g), W::splat(t, g_norm2));
    let mut bad_at = None;
    let full = n / lanes * lanes;
    for b in (0..full).step_by(lanes) {
        let (q, o) = (&samples[b..b + lanes], &offsets[b..b + lanes]);
        let (body, glob, bad) = block(t, W::load(t, |j| q[j]), W::load(t, |j| o[j]), g, g_norm2);
        let (body_out, glob_out) = (
            &mut body_from_seg[b..b + lanes],
            &mut glob_from_seg[b..b + lanes],
        );
        W::store(body, |j, r| body_out[j] = r);
        W::store(glob, |j, r| glob_out[j] = r);
        if bad != 0 && bad_at.is_none() {
            bad_at = Some(b + first_sample::<W>(bad));
        }
    }
    if full < n {
        let (q, o) = (&samples[full..], &offsets[full..full + lanes]);
        // identity past the end: it passes the check
        let q = W::load(t, |j| q.get(j).copied().unwrap_or(Quat::IDENTITY));
        let (body, glob, bad) = block(t, q, W::load(t, |j| o[j]), g, g_norm2);
        let (body_out, glob_out) = (&mut body_from_seg[full..], &mut glob_from_seg[full..]);
        W::store(body, |j, r| {
            if let Some(out) = body_out.get_mut(j) {
                *out = r;
            }
        });
        W::store(glob, |j, r| {
            if let Some(out) = glob_out.get_mut(j) {
                *out = r;
            }
        });
        if bad != 0 && bad_at.is_none() {
            bad_at = Some(full + first_sample::<W>(bad));
        }
    }
    bad_at
}

/// The first sample of `samples` that fails the input rule, in order.
#[inline(always)]
fn first_bad<W: Wide>(t: W::Token, samples: &[Quat]) -> Option<usize> {
    let lanes = W::LANES;
    let full = samples.len() / lanes * lanes;
    for b in (0..full).step_by(lanes) {
        let q = &samples[b..b + lanes];
        let bad = norm2(W::load(t, |j| q[j])).outside(NORM2_MIN, NORM2_MAX);
        if bad != 0 {
            return Some(b + first_sample::<W>(bad));
        }
    }
    if full < samples.len() {
        let q = &samples[full..];
        let l = W::load(t, |j| q.get(j).copied().unwrap_or(Quat::IDENTITY));
        let bad = norm2(l).outside(NORM2_MIN, NORM2_MAX);
        if bad != 0 {
            return Some(full + first_sample::<W>(bad));
        }
    }
    None
}

/// What [`batch_kernel`] needs of the calibration.
#[derive(Clone, Copy)]
pub(crate) struct BatchArgs<'a> {
    /// Every sensor's `sensor_from_seg`, in frame order.
    pub sensor_from_seg: &'a [Quat],
    /// The reference sensor.
    pub reference: usize,
    /// Its `body_from_sensor`.
    pub body_from_ref: Quat,
}

/// Where [`batch_kernel`] puts each sensor's `body_from_seg` over a group
/// of frames: frame by frame ([`Quat`]s, as the frames come) or component
/// by component ([`BySample`]).
pub(crate) trait BatchOut {
    /// Sensor `sensor`'s results `body` (lanes `[w, x, y, z]`) for frames
    /// `f0..f0 + nf` of the batch (`nf <= LANES`), of `n` sensors each.
    fn put<W: Wide>(&mut self, f0: usize, nf: usize, sensor: usize, n: usize, body: [W; 4]);
}

impl BatchOut for &mut [Quat] {
    #[inline(always)]
    fn put<W: Wide>(&mut self, f0: usize, nf: usize, sensor: usize, n: usize, body: [W; 4]) {
        let out = &mut self[f0 * n..(f0 + nf) * n];
        W::store(body, |j, r| {
            if j < nf {
                out[j * n + sensor] = r;
            }
        });
    }
}

/// Results component by component: sensor `i`'s component `k` (x, y, z,
/// w) of frame `f` at `out[(i * 4 + k) * stride + f]`.
pub(crate) struct BySample<'a> {
    /// The components.
    pub out: &'a mut [f32],
    /// The frames each component has room for.
    pub stride: usize,
}

impl BatchOut for BySample<'_> {
    #[inline(always)]
    fn put<W: Wide>(&mut self, f0: usize, nf: usize, sensor: usize, _n: usize, body: [W; 4]) {
        let [w, x, y, z] = body;
        for (k, v) in [x, y, z, w].into_iter().enumerate() {
            let at = (sensor * 4 + k) * self.stride + f0;
            if nf == W::LANES {
                v.store_by_sample(&mut self.out[at..at + nf]);
            } else {
                let mut lanes = [0.0f32; 16];
                v.store_by_sample(&mut lanes);
                self.out[at..at + nf].copy_from_slice(&lanes[..nf]);
            }
        }
    }
}

/// The kernel of [`Calibration::apply_batch`](crate::Calibration::apply_batch),
/// lanes across `LANES` frames, sensor by sensor: the offset is one
/// constant per sensor, the frame constants one load per group. Each group
/// of frames is checked first, so that a bad sample stops the batch with
/// every frame before its own written and nothing of its own or later.
/// Returns the index of the first bad sample.
#[inline(always)]
pub(crate) fn batch_kernel<W: Wide>(
    t: W::Token,
    args: BatchArgs<'_>,
    frames: &[Quat],
    mut out: impl BatchOut,
) -> Result<(), usize> {
    let lanes = W::LANES;
    let n = args.sensor_from_seg.len();
    let n_frames = frames.len() / n;
    for f0 in (0..n_frames).step_by(lanes) {
        let nf = (n_frames - f0).min(lanes);
        let group = &frames[f0 * n..(f0 + nf) * n];
        let bad = first_bad::<W>(t, group);
        let good = bad.map_or(nf, |s| s / n);
        if good == lanes {
            batch_group::<W, true>(t, args, group, &mut out, f0, lanes);
        } else if good > 0 {
            batch_group::<W, false>(t, args, group, &mut out, f0, good);
        }
        if let Some(s) = bad {
            return Err(f0 * n + s);
        }
    }
    Ok(())
}

/// Frames `0..nf` of `group` (`FULL`: `nf == LANES`), frames `f0..` of the
/// batch, every sample known to pass the input rule, into `out`.
#[inline(always)]
fn batch_group<W: Wide, const FULL: bool>(
    t: W::Token,
    args: BatchArgs<'_>,
    group: &[Quat],
    out: &mut impl BatchOut,
    f0: usize,
    nf: usize,
) {
    let n = args.sensor_from_seg.len();
    let frame_ref = |j: usize| {
        if FULL || j < nf {
            group[j * n + args.reference]
        } else {
            Quat::IDENTITY
        }
    };
    // (3.11) inverted, unnormalised: body_from_glob = body_from_p * q_p^-1.
    let g = W::load(t, |j| args.body_from_ref * frame_ref(j).conjugate());
    let g_norm2 = W::load_scalars(t, |j| frame_ref(j).length_squared());
    for (i, &o) in args.sensor_from_seg.iter().enumerate() {
        let o = splat4::<W>(t, o);
        let q = if FULL {
            W::load(t, |j| group[j * n + i])
        } else {
            W::load(t, |j| {
                if j < nf {
                    group[j * n + i]
                } else {
                    Quat::IDENTITY
                }
            })
        };
        let n2 = norm2(q);
        let r = mul(g, mul(q, o)); // (3.12), (3.13)
        let body = normalised_canonical(r, inv_sqrt_near_one(t, n2.mul(g_norm2)));
        out.put::<W>(f0, if FULL { W::LANES } else { nf }, i, n, body);
    }
}
