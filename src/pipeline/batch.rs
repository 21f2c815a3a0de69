//! Many frames at once ([`Pipeline::push_batch`](super::Pipeline::push_batch)):
//! the hot loop over a block of frames, then each joint's angles over the
//! block, in loops the compiler vectorises. The skeleton's positions are
//! not needed for the angles and are solved for the last frame only.

use alloc::vec::Vec;

use glam::Quat;

use crate::apply::error::ApplyError;
use crate::apply::simd::SimdPath;
use crate::body::skeleton::Rig;
use crate::calib::calibration::Calibration;

use super::angles::{AngleSet, Soa};

/// Frames per block: the block's orientations (10 sensors: 10 KiB) stay
/// in the first-level cache.
pub(super) const BLOCK: usize = 256;

/// Where a segment's orientation in the body frame comes from, each
/// frame: `body_from_seg[sensor] * offset`, or `offset` alone for a
/// segment with no sensed segment above it. A segment without a sensor is
/// rigid to its parent as in the N-pose, as [`Rig::solve`] has it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Source {
    Sensor(usize),
    Rigid(usize, Quat),
    Fixed(Quat),
}

/// One block's angles to compute: the set, the block's `len` frames (put
/// through [`Batch::apply`]), and where they go: `columns`, every column
/// one after another, `n_frames` long, from frame `start`.
pub(super) struct Block<'a> {
    pub(super) set: &'a AngleSet,
    pub(super) len: usize,
    pub(super) columns: &'a mut [f32],
    pub(super) n_frames: usize,
    pub(super) start: usize,
}

/// What a batch keeps between calls: the segments' sources and the
/// block's buffers (allocated once).
#[derive(Debug, Clone, Default)]
pub(super) struct Batch {
    sources: Vec<Source>,
    /// Every sensor's `body_from_seg` over the block, one component after
    /// another, as the hot loop leaves them:
    /// `sensors[((s * 4) + k) * BLOCK + f]`, k = x, y, z, w.
    sensors: Vec<f32>,
    /// The same for the segments without a sensor of their own, by
    /// segment index (the others' parts unused).
    seg: Vec<f32>,
}

impl Batch {
    /// For `rig`, with `n_sensors` sensors per frame.
    pub(super) fn new(rig: &Rig, n_sensors: usize) -> Self {
        let segments = rig.skeleton().segments();
        let mut sources: Vec<Source> = Vec::with_capacity(segments.len());
        for (i, seg) in segments.iter().enumerate() {
            let sensor = rig.sensor_on(i).map(|s| s.0).filter(|&s| s < n_sensors);
            let source = match (sensor, seg.parent) {
                (Some(s), _) => Source::Sensor(s),
                (None, Some(p)) => {
                    // rigid to the parent, as in N-pose: seg_p_from_seg_c(N)
                    let to_child = segments[p].seg_from_body_n * seg.seg_from_body_n.conjugate();
                    match sources[p] {
                        Source::Sensor(s) => Source::Rigid(s, to_child),
                        Source::Rigid(s, offset) => Source::Rigid(s, offset * to_child),
                        Source::Fixed(offset) => Source::Fixed(offset * to_child),
                    }
                }
                // the body frame itself, turned to the segment
                (None, None) => Source::Fixed(seg.seg_from_body_n.conjugate()),
            };
            sources.push(source);
        }
        Self {
            sensors: alloc::vec![0.0; n_sensors * 4 * BLOCK],
            seg: alloc::vec![0.0; segments.len() * 4 * BLOCK],
            sources,
        }
    }

    /// The hot loop over `frames` (at most [`BLOCK`] whole frames), its
    /// results left component by component for the angles.
    pub(super) fn apply(
        &mut self,
        calibration: &Calibration,
        frames: &[Quat],
    ) -> Result<(), ApplyError> {
        calibration.apply_batch_by_sample(SimdPath::detected(), frames, &mut self.sensors, BLOCK)
    }

    /// Every joint's angles of `block` (its frames filled through
    /// [`block`](Self::block)).
    pub(super) fn angles(&mut self, block: Block<'_>) {
        // Eight lanes where the CPU has AVX2 (found at run time, through
        // pulp, as the hot loop's own path): the same code, compiled for it.
        #[cfg(target_arch = "x86_64")]
        if let Some(token) = pulp::x86::V3::try_new() {
            return token.vectorize(Wide { batch: self, block });
        }
        self.angles_here(block);
    }

    /// [`angles`](Self::angles) for whatever instructions the caller was
    /// compiled with.
    #[inline(always)]
    fn angles_here(&mut self, block: Block<'_>) {
        let Block {
            set,
            len,
            columns,
            n_frames,
            start,
        } = block;
        let sensors = &self.sensors;
        // the segments without a sensor, components apart, so that each
        // joint's loop reads them in lanes as it reads the sensors'
        for (i, source) in self.sources.iter().enumerate() {
            let mine = &mut self.seg[i * 4 * BLOCK..(i + 1) * 4 * BLOCK];
            let (x, rest) = mine.split_at_mut(BLOCK);
            let (y, rest) = rest.split_at_mut(BLOCK);
            let (z, w) = rest.split_at_mut(BLOCK);
            match *source {
                Source::Sensor(_) => {}
                Source::Rigid(s, o) => {
                    let [sx, sy, sz, sw] = [0, 1, 2, 3].map(|k| part(sensors, s, k, len));
                    for f in 0..len {
                        // the Hamilton product (sx, sy, sz, sw) * o
                        let (a, b, c, d) = (sx[f], sy[f], sz[f], sw[f]);
                        w[f] = d * o.w - a * o.x - b * o.y - c * o.z;
                        x[f] = d * o.x + a * o.w + b * o.z - c * o.y;
                        y[f] = d * o.y - a * o.z + b * o.w + c * o.x;
                        z[f] = d * o.z + a * o.y - b * o.x + c * o.w;
                    }
                }
                Source::Fixed(o) => {
                    x[..len].fill(o.x);
                    y[..len].fill(o.y);
                    z[..len].fill(o.z);
                    w[..len].fill(o.w);
                }
            }
        }
        let (sources, seg) = (&self.sources, &self.seg);
        let component = |i: usize, k: usize| match sources[i] {
            Source::Sensor(s) => part(sensors, s, k, len),
            _ => part(seg, i, k, len),
        };
        for joint in &set.joints {
            let (p, c) = (joint.parent, joint.child);
            let rel = Soa {
                parent: [
                    component(p, 0),
                    component(p, 1),
                    component(p, 2),
                    component(p, 3),
                ],
                child: [
                    component(c, 0),
                    component(c, 1),
                    component(c, 2),
                    component(c, 3),
                ],
            };
            joint.columns_batch(&rel, columns, n_frames, start);
        }
    }
}

/// Component `k` of segment or sensor `i` over a block's `len` frames.
#[inline(always)]
fn part(components: &[f32], i: usize, k: usize, len: usize) -> &[f32] {
    &components[(i * 4 + k) * BLOCK..][..len]
}

/// [`Batch::angles`] under AVX2's target features.
#[cfg(target_arch = "x86_64")]
struct Wide<'a> {
    batch: &'a mut Batch,
    block: Block<'a>,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for Wide<'_> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        self.batch.angles_here(self.block);
    }
}
