//! The four-lane path: glam's `Vec4` (SSE2 on x86, NEON on aarch64).

use glam::Quat;

use super::Wide;

/// Four lanes: glam's `Vec4` (SSE2 on x86, NEON on aarch64, scalar
/// elsewhere).
#[derive(Clone, Copy)]
pub(crate) struct F4(glam::Vec4);

impl Wide for F4 {
    type Token = ();
    type Mask = glam::BVec4A;
    const LANES: usize = 4;

    #[inline(always)]
    fn splat((): (), v: f32) -> Self {
        F4(glam::Vec4::splat(v))
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        F4(self.0 - b.0)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        F4(self.0 * b.0)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        F4(self.0 * b.0 + c.0)
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        F4(c.0 - self.0 * b.0)
    }
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        F4(self.0.copysign(sign.0))
    }
    #[inline(always)]
    fn ne_zero(self) -> glam::BVec4A {
        self.0.cmpne(glam::Vec4::ZERO)
    }
    #[inline(always)]
    fn lt_zero(self) -> glam::BVec4A {
        self.0.cmplt(glam::Vec4::ZERO)
    }
    #[inline(always)]
    fn any_zero(self) -> bool {
        self.0.cmpeq(glam::Vec4::ZERO).any()
    }
    #[inline(always)]
    fn select(m: glam::BVec4A, a: Self, b: Self) -> Self {
        F4(glam::Vec4::select(m, a.0, b.0))
    }
    #[inline(always)]
    fn outside(self, lo: f32, hi: f32) -> u32 {
        let ok = self.0.cmpge(glam::Vec4::splat(lo)) & self.0.cmple(glam::Vec4::splat(hi));
        !ok.bitmask() & 0xf
    }
    #[inline(always)]
    fn sample_of_lane(lane: usize) -> usize {
        lane
    }
    #[inline(always)]
    fn load((): (), get: impl Fn(usize) -> Quat) -> [Self; 4] {
        let m = glam::Mat4::from_cols(get(0).into(), get(1).into(), get(2).into(), get(3).into())
            .transpose();
        // the rows of the original were x, y, z, w
        [F4(m.w_axis), F4(m.x_axis), F4(m.y_axis), F4(m.z_axis)]
    }
    #[inline(always)]
    fn store(l: [Self; 4], mut put: impl FnMut(usize, Quat)) {
        let [w, x, y, z] = l;
        let m = glam::Mat4::from_cols(x.0, y.0, z.0, w.0).transpose();
        put(0, Quat::from_vec4(m.x_axis));
        put(1, Quat::from_vec4(m.y_axis));
        put(2, Quat::from_vec4(m.z_axis));
        put(3, Quat::from_vec4(m.w_axis));
    }
    #[inline(always)]
    fn load_scalars((): (), get: impl Fn(usize) -> f32) -> Self {
        F4(glam::Vec4::new(get(0), get(1), get(2), get(3)))
    }
    #[inline(always)]
    fn store_by_sample(self, out: &mut [f32]) {
        self.0.write_to_slice(out);
    }
}
