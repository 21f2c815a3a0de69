//! The wide x86-64 paths through pulp's safe intrinsics: eight lanes of
//! AVX2 + FMA and sixteen of AVX-512F, found at run time.

use core::arch::x86_64::{__m128, __m256, __m512, __mmask16};

use glam::{Quat, Vec4};
use pulp::x86::{V3, V4};

use super::Wide;

// comparison predicates (`_CMP_*`)
const EQ_OQ: i32 = 0;
const LT_OQ: i32 = 17;
const LE_OQ: i32 = 18;
const NEQ_UQ: i32 = 4;
const GE_OQ: i32 = 29;

#[inline(always)]
fn m128(q: Quat) -> __m128 {
    q.into()
}

#[inline(always)]
fn quat(v: __m128) -> Quat {
    Quat::from_vec4(Vec4::from(v))
}

/// Eight lanes of AVX2 + FMA. Samples `2p + l` sit in lane `4l + p`
/// (the 4x4 transpose runs within each 128-bit half).
#[derive(Clone, Copy)]
pub(crate) struct F8(V3, __m256);

impl F8 {
    #[inline(always)]
    fn with(self, v: __m256) -> Self {
        F8(self.0, v)
    }
}

/// The 4x4 transposes within 128-bit lanes: `AoS` quaternions (x, y, z,
/// w) to components, and back (it is its own inverse).
#[inline(always)]
fn transpose8(s: V3, v: [__m256; 4]) -> [__m256; 4] {
    let t0 = s.avx._mm256_unpacklo_ps(v[0], v[1]);
    let t1 = s.avx._mm256_unpackhi_ps(v[0], v[1]);
    let t2 = s.avx._mm256_unpacklo_ps(v[2], v[3]);
    let t3 = s.avx._mm256_unpackhi_ps(v[2], v[3]);
    [
        s.avx._mm256_shuffle_ps::<0x44>(t0, t2),
        s.avx._mm256_shuffle_ps::<0xEE>(t0, t2),
        s.avx._mm256_shuffle_ps::<0x44>(t1, t3),
        s.avx._mm256_shuffle_ps::<0xEE>(t1, t3),
    ]
}

impl Wide for F8 {
    type Token = V3;
    type Mask = __m256;
    const LANES: usize = 8;

    #[inline(always)]
    fn splat(t: V3, v: f32) -> Self {
        F8(t, t.avx._mm256_set1_ps(v))
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self.with(self.0.avx._mm256_sub_ps(self.1, b.1))
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self.with(self.0.avx._mm256_mul_ps(self.1, b.1))
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        self.with(self.0.fma._mm256_fmadd_ps(self.1, b.1, c.1))
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        self.with(self.0.fma._mm256_fnmadd_ps(self.1, b.1, c.1))
    }
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        let s = self.0;
        let bit = s.avx._mm256_and_ps(sign.1, s.avx._mm256_set1_ps(-0.0));
        self.with(s.avx._mm256_xor_ps(self.1, bit))
    }
    #[inline(always)]
    fn ne_zero(self) -> __m256 {
        let s = self.0;
        s.avx
            ._mm256_cmp_ps::<NEQ_UQ>(self.1, s.avx._mm256_setzero_ps())
    }
    #[inline(always)]
    fn lt_zero(self) -> __m256 {
        let s = self.0;
        s.avx
            ._mm256_cmp_ps::<LT_OQ>(self.1, s.avx._mm256_setzero_ps())
    }
    #[inline(always)]
    fn any_zero(self) -> bool {
        let s = self.0;
        let eq = s
            .avx
            ._mm256_cmp_ps::<EQ_OQ>(self.1, s.avx._mm256_setzero_ps());
        s.avx._mm256_movemask_ps(eq) != 0
    }
    #[inline(always)]
    fn select(m: __m256, a: Self, b: Self) -> Self {
        a.with(a.0.avx._mm256_blendv_ps(b.1, a.1, m))
    }
    #[inline(always)]
    fn outside(self, lo: f32, hi: f32) -> u32 {
        let s = self.0;
        let ge = s
            .avx
            ._mm256_cmp_ps::<GE_OQ>(self.1, s.avx._mm256_set1_ps(lo));
        let le = s
            .avx
            ._mm256_cmp_ps::<LE_OQ>(self.1, s.avx._mm256_set1_ps(hi));
        let ok = s.avx._mm256_movemask_ps(s.avx._mm256_and_ps(ge, le));
        #[allow(clippy::cast_sign_loss)]
        let ok = ok as u32;
        !ok & 0xff
    }
    #[inline(always)]
    fn sample_of_lane(lane: usize) -> usize {
        2 * (lane % 4) + lane / 4
    }
    #[inline(always)]
    fn load(t: V3, get: impl Fn(usize) -> Quat) -> [Self; 4] {
        // no closures here: they would not inherit the target features
        let a = t.avx;
        let v = [
            a._mm256_set_m128(m128(get(1)), m128(get(0))),
            a._mm256_set_m128(m128(get(3)), m128(get(2))),
            a._mm256_set_m128(m128(get(5)), m128(get(4))),
            a._mm256_set_m128(m128(get(7)), m128(get(6))),
        ];
        let [x, y, z, w] = transpose8(t, v);
        [F8(t, w), F8(t, x), F8(t, y), F8(t, z)]
    }
    #[inline(always)]
    fn store(l: [Self; 4], mut put: impl FnMut(usize, Quat)) {
        let t = l[0].0;
        let v = transpose8(t, [l[1].1, l[2].1, l[3].1, l[0].1]);
        for (k, v) in v.into_iter().enumerate() {
            put(2 * k, quat(t.avx._mm256_castps256_ps128(v)));
            put(2 * k + 1, quat(t.avx._mm256_extractf128_ps::<1>(v)));
        }
    }
    #[inline(always)]
    fn load_scalars(t: V3, get: impl Fn(usize) -> f32) -> Self {
        let mut a = [0.0f32; 8];
        for (lane, a) in a.iter_mut().enumerate() {
            *a = get(Self::sample_of_lane(lane));
        }
        F8(t, pulp::cast(a))
    }
    #[inline(always)]
    fn store_by_sample(self, out: &mut [f32]) {
        // sample j from the lane that holds it
        let mut from = [0i32; 8];
        for lane in 0..8 {
            from[Self::sample_of_lane(lane)] = lane as i32;
        }
        let t = self.0;
        let v: [f32; 8] = pulp::cast(t.avx2._mm256_permutevar8x32_ps(self.1, pulp::cast(from)));
        out[..8].copy_from_slice(&v);
    }
}

/// Sixteen lanes of AVX-512F. Samples `4p + l` sit in lane `4l + p`.
#[derive(Clone, Copy)]
pub(crate) struct F16(V4, __m512);

impl F16 {
    #[inline(always)]
    fn with(self, v: __m512) -> Self {
        F16(self.0, v)
    }
}

#[inline(always)]
fn transpose16(s: V4, v: [__m512; 4]) -> [__m512; 4] {
    let f = s.avx512f;
    let t0 = f._mm512_unpacklo_ps(v[0], v[1]);
    let t1 = f._mm512_unpackhi_ps(v[0], v[1]);
    let t2 = f._mm512_unpacklo_ps(v[2], v[3]);
    let t3 = f._mm512_unpackhi_ps(v[2], v[3]);
    [
        f._mm512_shuffle_ps::<0x44>(t0, t2),
        f._mm512_shuffle_ps::<0xEE>(t0, t2),
        f._mm512_shuffle_ps::<0x44>(t1, t3),
        f._mm512_shuffle_ps::<0xEE>(t1, t3),
    ]
}

impl Wide for F16 {
    type Token = V4;
    type Mask = __mmask16;
    const LANES: usize = 16;

    #[inline(always)]
    fn splat(t: V4, v: f32) -> Self {
        F16(t, t.avx512f._mm512_set1_ps(v))
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self.with(self.0.avx512f._mm512_sub_ps(self.1, b.1))
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self.with(self.0.avx512f._mm512_mul_ps(self.1, b.1))
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        self.with(self.0.avx512f._mm512_fmadd_ps(self.1, b.1, c.1))
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        self.with(self.0.avx512f._mm512_fnmadd_ps(self.1, b.1, c.1))
    }
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        let s = self.0;
        let bit = s
            .avx512dq
            ._mm512_and_ps(sign.1, s.avx512f._mm512_set1_ps(-0.0));
        self.with(s.avx512dq._mm512_xor_ps(self.1, bit))
    }
    #[inline(always)]
    fn ne_zero(self) -> __mmask16 {
        let f = self.0.avx512f;
        f._mm512_cmp_ps_mask::<NEQ_UQ>(self.1, f._mm512_setzero_ps())
    }
    #[inline(always)]
    fn lt_zero(self) -> __mmask16 {
        let f = self.0.avx512f;
        f._mm512_cmp_ps_mask::<LT_OQ>(self.1, f._mm512_setzero_ps())
    }
    #[inline(always)]
    fn any_zero(self) -> bool {
        let f = self.0.avx512f;
        f._mm512_cmp_ps_mask::<EQ_OQ>(self.1, f._mm512_setzero_ps()) != 0
    }
    #[inline(always)]
    fn select(m: __mmask16, a: Self, b: Self) -> Self {
        a.with(a.0.avx512f._mm512_mask_blend_ps(m, b.1, a.1))
    }
    #[inline(always)]
    fn outside(self, lo: f32, hi: f32) -> u32 {
        let f = self.0.avx512f;
        let ge = f._mm512_cmp_ps_mask::<GE_OQ>(self.1, f._mm512_set1_ps(lo));
        let le = f._mm512_cmp_ps_mask::<LE_OQ>(self.1, f._mm512_set1_ps(hi));
        u32::from(!(ge & le))
    }
    #[inline(always)]
    fn sample_of_lane(lane: usize) -> usize {
        4 * (lane % 4) + lane / 4
    }
    #[inline(always)]
    fn load(t: V4, get: impl Fn(usize) -> Quat) -> [Self; 4] {
        // no closures here: they would not inherit the target features
        let (a, f, dq) = (t.avx, t.avx512f, t.avx512dq);
        let h: [__m256; 8] = [
            a._mm256_set_m128(m128(get(1)), m128(get(0))),
            a._mm256_set_m128(m128(get(3)), m128(get(2))),
            a._mm256_set_m128(m128(get(5)), m128(get(4))),
            a._mm256_set_m128(m128(get(7)), m128(get(6))),
            a._mm256_set_m128(m128(get(9)), m128(get(8))),
            a._mm256_set_m128(m128(get(11)), m128(get(10))),
            a._mm256_set_m128(m128(get(13)), m128(get(12))),
            a._mm256_set_m128(m128(get(15)), m128(get(14))),
        ];
        let v = [
            dq._mm512_insertf32x8::<1>(f._mm512_castps256_ps512(h[0]), h[1]),
            dq._mm512_insertf32x8::<1>(f._mm512_castps256_ps512(h[2]), h[3]),
            dq._mm512_insertf32x8::<1>(f._mm512_castps256_ps512(h[4]), h[5]),
            dq._mm512_insertf32x8::<1>(f._mm512_castps256_ps512(h[6]), h[7]),
        ];
        let [x, y, z, w] = transpose16(t, v);
        [F16(t, w), F16(t, x), F16(t, y), F16(t, z)]
    }
    #[inline(always)]
    fn store(l: [Self; 4], mut put: impl FnMut(usize, Quat)) {
        let t = l[0].0;
        let f = t.avx512f;
        let v = transpose16(t, [l[1].1, l[2].1, l[3].1, l[0].1]);
        for (k, v) in v.into_iter().enumerate() {
            put(4 * k, quat(f._mm512_castps512_ps128(v)));
            put(4 * k + 1, quat(f._mm512_extractf32x4_ps::<1>(v)));
            put(4 * k + 2, quat(f._mm512_extractf32x4_ps::<2>(v)));
            put(4 * k + 3, quat(f._mm512_extractf32x4_ps::<3>(v)));
        }
    }
    #[inline(always)]
    fn load_scalars(t: V4, get: impl Fn(usize) -> f32) -> Self {
        let mut a = [0.0f32; 16];
        for (lane, a) in a.iter_mut().enumerate() {
            *a = get(Self::sample_of_lane(lane));
        }
        F16(t, pulp::cast(a))
    }
    #[inline(always)]
    fn store_by_sample(self, out: &mut [f32]) {
        // sample j from the lane that holds it
        let mut from = [0i32; 16];
        for lane in 0..16 {
            from[Self::sample_of_lane(lane)] = lane as i32;
        }
        let t = self.0;
        let v: [f32; 16] = pulp::cast(t.avx512f._mm512_permutexvar_ps(pulp::cast(from), self.1));
        out[..16].copy_from_slice(&v);
    }
}
