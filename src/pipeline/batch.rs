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

impl Source {
    #[inline(always)]
    fn body_from_seg(self, body_from_seg: &[Quat]) -> Quat {
        match self {
            Self::Sensor(s) => body_from_seg[s],
            Self::Rigid(s, offset) => body_from_seg[s] * offset,
            Self::Fixed(offset) => offset,
        }
    }
}

/// What a batch keeps between calls: the segments' sources and the
/// block's buffers (allocated once).
#[derive(Debug, Clone, Default)]
pub(super) struct Batch {
    sources: Vec<Source>,
    body_from_seg: Vec<Quat>,
    /// One joint's `parent_from_child` over the block: x, y, z, w.
    rel: [Vec<f32>; 4],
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
            sources,
            body_from_seg: alloc::vec![Quat::IDENTITY; BLOCK * n_sensors],
            rel: core::array::from_fn(|_| alloc::vec![0.0; BLOCK]),
        }
    }

    /// The block's `body_from_seg`, for the hot loop to fill.
    pub(super) fn block(&mut self, len: usize, n_sensors: usize) -> &mut [Quat] {
        &mut self.body_from_seg[..len * n_sensors]
    }

    /// Every joint's angles of the block (`len` frames, filled by
    /// [`block`](Self::block)) into `columns` (every column one after
    /// another, `n_frames` long) from frame `start`.
    pub(super) fn angles(
        &mut self,
        set: &AngleSet,
        len: usize,
        n_sensors: usize,
        columns: &mut [f32],
        n_frames: usize,
        start: usize,
    ) {
        self.angles_here(set, len, n_sensors, columns, n_frames, start);
    }

    /// [`angles`](Self::angles) for whatever instructions the caller was
    /// compiled with.
    #[inline(always)]
    fn angles_here(
        &mut self,
        set: &AngleSet,
        len: usize,
        n_sensors: usize,
        columns: &mut [f32],
        n_frames: usize,
        start: usize,
    ) {
        let frames = &self.body_from_seg[..len * n_sensors];
        for joint in &set.joints {
            let (parent, child) = (self.sources[joint.parent], self.sources[joint.child]);
            let [x, y, z, w] = &mut self.rel;
            for (f, frame) in frames.chunks_exact(n_sensors).enumerate() {
                // either sign: the angles are of the rotation's matrix
                let q = parent.body_from_seg(frame).conjugate() * child.body_from_seg(frame);
                (x[f], y[f], z[f], w[f]) = (q.x, q.y, q.z, q.w);
            }
            let rel = Soa {
                x: &x[..len],
                y: &y[..len],
                z: &z[..len],
                w: &w[..len],
            };
            joint.columns_batch(&rel, columns, n_frames, start);
        }
    }
}
