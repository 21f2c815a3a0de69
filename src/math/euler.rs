//! Euler and Cardan angles of a rotation, written without a branch or a
//! library call, so that the joint angles of many frames compile to SIMD
//! (the compiler vectorises a loop over frames that calls them) and a
//! single frame gets the very same numbers.
//!
//! Each sequence is intrinsic, as glam's [`EulerRot`](glam::EulerRot):
//! `zxy(q) = (a, b, c)` with `q = Rz(a) Rx(b) Ry(c)`. Each takes the
//! rotation as `[x, y, z, w]`, of either sign (the matrix of `q` and `-q`
//! is one), so that no SIMD type is in the loop. They agree with
//! glam's `to_euler` to within a few `f32` ulps (a test checks it over
//! random rotations); glam's goes through `libm`'s `atan2`, which does not
//! vectorise.

use core::f32::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use crate::math::sqrt;

/// `tan(pi / 8)`: above it, the argument is reduced about `pi / 4`.
const TAN_PI_8: f32 = 0.414_213_57;

/// Below this, the middle angle's cosine (or sine, for a repeated axis)
/// is taken as zero and the first and third angles are not separable: the
/// third is set to zero, as glam does.
const DEGENERATE: f32 = 16.0 * f32::EPSILON;

/// `atan2(y, x)` in radians, to about 1e-7 (Cephes' `atanf` polynomial on
/// `[0, tan(pi/8)]` after range reduction), with `libm`'s signs of zero:
/// `atan2(+-0, -0) = +-pi`. Branch-free.
#[inline(always)]
pub(crate) fn atan2(y: f32, x: f32) -> f32 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    // u = t or (t - 1) / (t + 1) for t = num / den, in one division
    let reduced = num > TAN_PI_8 * den;
    let (top, bottom) = if reduced {
        (num - den, num + den)
    } else {
        (num, den)
    };
    let u = if bottom > 0.0 { top / bottom } else { 0.0 };
    let z = u * u;
    let p =
        (((8.053_744_5e-2 * z - 1.387_768_6e-1) * z + 1.997_771_1e-1) * z - 3.333_295e-1) * z * u
            + u;
    let r = if reduced { FRAC_PI_4 + p } else { p };
    let r = if swap { FRAC_PI_2 - r } else { r };
    let r = if x.is_sign_negative() { PI - r } else { r };
    r.copysign(y)
}

/// The rotation matrix's entries `m[row][col]` of a unit quaternion.
#[inline(always)]
fn matrix(q: [f32; 4]) -> [[f32; 3]; 3] {
    let [x, y, z, w] = q;
    let (x2, y2, z2) = (x + x, y + y, z + z);
    let (xx, yy, zz) = (x * x2, y * y2, z * z2);
    let (xy, xz, yz) = (x * y2, x * z2, y * z2);
    let (wx, wy, wz) = (w * x2, w * y2, w * z2);
    [
        [1.0 - (yy + zz), xy - wz, xz + wy],
        [xy + wz, 1.0 - (xx + zz), yz - wx],
        [xz - wy, yz + wx, 1.0 - (xx + yy)],
    ]
}

/// `(a, b, c)` with `q = Rz(a) Rx(b) Ry(c)`, radians; `b` in `[-pi/2, pi/2]`.
#[inline(always)]
pub(crate) fn zxy(q: [f32; 4]) -> (f32, f32, f32) {
    let m = matrix(q);
    let cb = sqrt(m[2][0] * m[2][0] + m[2][2] * m[2][2]);
    let b = atan2(m[2][1], cb);
    let free = cb > DEGENERATE;
    // the arguments chosen, not the results: one atan2 for `a`
    let (ay, ax) = if free {
        (-m[0][1], m[1][1])
    } else {
        (m[1][0], m[0][0])
    };
    let a = atan2(ay, ax);
    let c = if free { atan2(-m[2][0], m[2][2]) } else { 0.0 };
    (a, b, c)
}

/// `(a, b, c)` with `q = Ry(a) Rx(b) Ry(c)`, radians; `b` in `[0, pi]`.
#[inline(always)]
pub(crate) fn yxy(q: [f32; 4]) -> (f32, f32, f32) {
    let m = matrix(q);
    let sb = sqrt(m[0][1] * m[0][1] + m[2][1] * m[2][1]);
    let b = atan2(sb, m[1][1]);
    let free = sb > DEGENERATE;
    // at b = 0, q = Ry(a + c); at b = pi, m[0][2] = -sin(a) for c = 0
    let locked_y = if m[1][1] < 0.0 { -m[0][2] } else { m[0][2] };
    let (ay, ax) = if free {
        (m[0][1], m[2][1])
    } else {
        (locked_y, m[0][0])
    };
    let a = atan2(ay, ax);
    let c = if free { atan2(m[1][0], -m[1][2]) } else { 0.0 };
    (a, b, c)
}

/// `(a, b, c)` with `q = Rx(a) Rz(b) Ry(c)`, radians; `b` in `[-pi/2, pi/2]`.
#[inline(always)]
pub(crate) fn xzy(q: [f32; 4]) -> (f32, f32, f32) {
    let m = matrix(q);
    let cb = sqrt(m[0][0] * m[0][0] + m[0][2] * m[0][2]);
    let b = atan2(-m[0][1], cb);
    let free = cb > DEGENERATE;
    let (ay, ax) = if free {
        (m[2][1], m[1][1])
    } else {
        (-m[1][2], m[2][2])
    };
    let a = atan2(ay, ax);
    let c = if free { atan2(m[0][2], m[0][0]) } else { 0.0 };
    (a, b, c)
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;
    use glam::{EulerRot, Quat};

    fn quats() -> impl Iterator<Item = Quat> {
        // a deterministic spread over the sphere of rotations, and the
        // rotations of the locks
        let mut s = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        };
        let random: alloc::vec::Vec<Quat> = (0..20_000)
            .map(|_| Quat::from_xyzw(next(), next(), next(), next()).normalize())
            .collect();
        random.into_iter().chain([
            Quat::IDENTITY,
            Quat::from_rotation_x(FRAC_PI_2),
            Quat::from_rotation_x(-FRAC_PI_2),
            Quat::from_rotation_x(PI),
            Quat::from_rotation_z(FRAC_PI_2) * Quat::from_rotation_y(0.3),
            Quat::from_rotation_y(0.7) * Quat::from_rotation_x(PI),
        ])
    }

    fn close(a: f32, b: f32) -> bool {
        // equal as angles (pi and -pi are one)
        let d = (a - b).abs();
        d.min(2.0 * PI - d) < 3e-6
    }

    #[test]
    fn atan2_matches_f64_atan2_to_3e_7_and_libms_signs_of_zero() {
        let mut worst = 0.0f32;
        for q in quats() {
            for (y, x) in [(q.x, q.y), (q.z, q.w), (q.y, -q.z), (-q.w, -q.x)] {
                worst = worst.max((atan2(y, x) - (f64::from(y).atan2(f64::from(x)) as f32)).abs());
            }
        }
        assert!(worst < 3e-7, "{worst}");
        for (y, x) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (0.0, -1.0),
            (-0.0, -1.0),
        ] {
            assert_eq!(atan2(y, x).to_bits(), y.atan2(x).to_bits(), "({y}, {x})");
        }
    }

    #[test]
    fn each_sequence_matches_glams_to_euler_and_rebuilds_its_rotation() {
        for (ours, order) in [
            (zxy as fn([f32; 4]) -> (f32, f32, f32), EulerRot::ZXY),
            (yxy, EulerRot::YXY),
            (xzy, EulerRot::XZY),
        ] {
            for q in quats() {
                let (a, b, c) = ours(q.to_array());
                let rebuilt = Quat::from_euler(order, a, b, c);
                assert!(
                    rebuilt.dot(q).abs() > 1.0 - 1e-6,
                    "{order:?} {q}: {a} {b} {c}"
                );
                let (ga, gb, gc) = q.to_euler(order);
                // away from the locks the angles are unique: glam's
                if (b.cos().abs() > 1e-2 && order != EulerRot::YXY)
                    || (b.sin() > 1e-2 && order == EulerRot::YXY)
                {
                    assert!(
                        close(a, ga) && close(b, gb) && close(c, gc),
                        "{order:?} {q}: ({a}, {b}, {c}) vs ({ga}, {gb}, {gc})"
                    );
                }
            }
        }
    }
}
