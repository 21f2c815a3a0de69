//! Where a simulated body is: the ten-link skeleton's geometry, where each
//! sensor sits on its segment, the pelvis's sway while walking, and from
//! them every sensor's position and specific force.

use glam::{Quat, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::N_SEGMENTS;
use crate::body::skeleton::Skeleton;

/// The body's geometry, drawn from its own random stream so that the
/// readings of a seed do not depend on it.
pub(super) struct Geometry {
    /// Every segment's parent (the ten-link skeleton's tree).
    parent: [Option<usize>; N_SEGMENTS],
    /// Every segment's proximal joint from its parent's, body frame at
    /// N-pose, metres.
    origin: [Vec3; N_SEGMENTS],
    /// Every sensor from its segment's proximal joint, body frame at
    /// N-pose, metres: part of the way along the segment, and off its axis
    /// by the thickness of the limb.
    sensor_at: [Vec3; N_SEGMENTS],
    /// The pelvis's sway amplitudes while walking, metres: sideways (at
    /// the step rhythm's half rate), up and down, forward and back.
    sway: Vec3,
}

impl Geometry {
    /// The geometry of the paper's ten-link model, 1.75 m tall, with the
    /// sensors' places and the sway drawn from `seed`.
    pub(super) fn draw(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6E0_3E7E_0000_0001);
        let mut uniform = |lo: f32, hi: f32| lo + (hi - lo) * rng.random::<f32>();
        let skeleton = Skeleton::paper_ten_link();
        let mut parent = [None; N_SEGMENTS];
        let mut origin = [Vec3::ZERO; N_SEGMENTS];
        let mut sensor_at = [Vec3::ZERO; N_SEGMENTS];
        for (i, seg) in skeleton.segments().iter().take(N_SEGMENTS).enumerate() {
            parent[i] = seg.parent;
            origin[i] = seg.origin_m;
            let along = seg.direction * seg.length_m * uniform(0.3, 0.7);
            // a direction across the segment, drawn uniformly around it
            let angle = uniform(0.0, core::f32::consts::TAU);
            let across = Quat::from_axis_angle(seg.direction, angle)
                * seg.direction.any_orthonormal_vector();
            sensor_at[i] = along + across * uniform(0.04, 0.08);
        }
        let sway = Vec3::new(
            uniform(0.005, 0.02),
            uniform(0.01, 0.03),
            uniform(0.02, 0.04),
        );
        Self {
            parent,
            origin,
            sensor_at,
            sway,
        }
    }

    /// The pelvis's displacement at gait phase `w` (radians), scaled by
    /// `ramp` (0 standing, 1 walking), body frame at N-pose before the
    /// trunk's rotation: forward and back and up and down twice a stride,
    /// sideways once, a quarter stride after the trunk's turn (as in gait,
    /// where the pelvis turns most at heel strike and is furthest over the
    /// foot at midstance).
    pub(super) fn sway_at(&self, w: f32, ramp: f32) -> Vec3 {
        ramp * Vec3::new(
            self.sway.x * (2.0 * w + 1.0).sin(),
            self.sway.y * (2.0 * w).cos(),
            self.sway.z * w.cos(),
        )
    }

    /// Every sensor's position, body frame at N-pose, metres, with the
    /// root (the hip joints' midpoint) at `root` and each segment turned by
    /// `parts[i]` from the N-pose (its `bodyn_from_seg * seg_from_body(N)`).
    pub(super) fn sensor_positions(
        &self,
        parts: &[Quat; N_SEGMENTS],
        root: Vec3,
    ) -> [Vec3; N_SEGMENTS] {
        let mut joint = [Vec3::ZERO; N_SEGMENTS];
        let mut out = [Vec3::ZERO; N_SEGMENTS];
        for i in 0..N_SEGMENTS {
            joint[i] = match self.parent[i] {
                None => root + parts[i] * self.origin[i],
                Some(p) => joint[p] + parts[p] * self.origin[i],
            };
            out[i] = joint[i] + parts[i] * self.sensor_at[i];
        }
        out
    }
}
