//! Many frames at once ([`Pipeline::push_batch`](super::Pipeline::push_batch)):
//! the hot loop over a block of frames, then each joint's angles over the
//! block, in loops the compiler vectorises. The skeleton's positions are
//! not needed for the angles and are solved for the last frame only.

use alloc::vec::Vec;

use glam::Quat;

use crate::body::skeleton::Rig;

use super::angles::{AngleSet, Soa};

/// Frames per block: the block's orientations (10 sensors: 10 KiB) and
/// one joint's relative rotations stay in the first-level cache.
pub(super) const BLOCK: usize = 64;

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

/// One block's angles to compute: the set, the block's `len` frames of
/// `n_sensors` (in [`Batch::block`]), and where they go: `columns`, every
/// column one after another, `n_frames` long, from frame `start`.
pub(super) struct Block<'a> {
    pub(super) set: &'a AngleSet,
    pub(super) len: usize,
    pub(super) n_sensors: usize,
    pub(super) columns: &'a mut [f32],
    pub(super) n_frames: usize,
    pub(super) start: usize,
}

/// What a batch keeps between calls: the segments' sources and the
/// block's buffers (allocated once).
#[derive(Debug, Clone, Default)]
pub(super) struct Batch {
    sources: Vec<Source>,
    body_from_seg: Vec<Quat>,
    /// Every segment's `body_from_seg` over the block, one component after
    /// another: `seg[((i * 4) + k) * BLOCK + f]`, k = x, y, z, w.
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
            body_from_seg: alloc::vec![Quat::IDENTITY; BLOCK * n_sensors],
            seg: alloc::vec![0.0; segments.len() * 4 * BLOCK],
            sources,
        }
    }

    /// The block's `body_from_seg`, for the hot loop to fill.
    pub(super) fn block(&mut self, len: usize, n_sensors: usize) -> &mut [Quat] {
        &mut self.body_from_seg[..len * n_sensors]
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
            n_sensors,
            columns,
            n_frames,
            start,
        } = block;
        let frames = &self.body_from_seg[..len * n_sensors];
        // each segment's orientations, components apart (the frames' AoS
        // turned SoA once per block), so that each joint's loop reads them
        // in lanes
        for (i, source) in self.sources.iter().enumerate() {
            let mine = &mut self.seg[i * 4 * BLOCK..(i + 1) * 4 * BLOCK];
            let (x, rest) = mine.split_at_mut(BLOCK);
            let (y, rest) = rest.split_at_mut(BLOCK);
            let (z, w) = rest.split_at_mut(BLOCK);
            let mut put = |f: usize, q: Quat| (x[f], y[f], z[f], w[f]) = (q.x, q.y, q.z, q.w);
            // one loop per kind of source, none testing it per frame
            match *source {
                Source::Sensor(s) => {
                    for (f, frame) in frames.chunks_exact(n_sensors).enumerate() {
                        put(f, frame[s]);
                    }
                }
                Source::Rigid(s, offset) => {
                    for (f, frame) in frames.chunks_exact(n_sensors).enumerate() {
                        put(f, frame[s] * offset);
                    }
                }
                Source::Fixed(offset) => (0..len).for_each(|f| put(f, offset)),
            }
        }
        let component = |i: usize, k: usize| &self.seg[(i * 4 + k) * BLOCK..][..len];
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
