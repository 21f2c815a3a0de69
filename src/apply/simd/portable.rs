//! The portable path's lane: one plain `f32`, the reference every other
//! path is tested against.

use glam::Quat;

use super::Wide;

/// One lane: plain `f32`.
#[derive(Clone, Copy)]
pub(crate) struct F1(f32);

impl Wide for F1 {
    type Token = ();
    type Mask = bool;
    const LANES: usize = 1;

    #[inline(always)]
    fn splat((): (), v: f32) -> Self {
        F1(v)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        F1(self.0 - b.0)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        F1(self.0 * b.0)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        F1(self.0 * b.0 + c.0)
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        F1(c.0 - self.0 * b.0)
    }
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        F1(f32::from_bits(
            (self.0.to_bits() & 0x7fff_ffff) | (sign.0.to_bits() & 0x8000_0000),
        ))
    }
    #[inline(always)]
    fn ne_zero(self) -> bool {
        self.0 != 0.0
    }
    #[inline(always)]
    fn lt_zero(self) -> bool {
        self.0 < 0.0
    }
    #[inline(always)]
    fn any_zero(self) -> bool {
        self.0 == 0.0
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline(always)]
    fn outside(self, lo: f32, hi: f32) -> u32 {
        u32::from(!(self.0 >= lo && self.0 <= hi))
    }
    #[inline(always)]
    fn sample_of_lane(lane: usize) -> usize {
        lane
    }
    #[inline(always)]
    fn load((): (), get: impl Fn(usize) -> Quat) -> [Self; 4] {
        let q = get(0);
        [F1(q.w), F1(q.x), F1(q.y), F1(q.z)]
    }
    #[inline(always)]
    fn store(l: [Self; 4], mut put: impl FnMut(usize, Quat)) {
        put(0, Quat::from_xyzw(l[1].0, l[2].0, l[3].0, l[0].0));
    }
    #[inline(always)]
    fn load_scalars((): (), get: impl Fn(usize) -> f32) -> Self {
        F1(get(0))
    }
    #[inline(always)]
    fn store_by_sample(self, out: &mut [f32]) {
        out[0] = self.0;
    }
}
