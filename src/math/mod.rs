//! The math under everything else, using nothing of the crate but its
//! errors: floating-point functions that `core` lacks (from `std` or from
//! `libm`; with both features on, `std` is used), the one input rule for
//! rotations ([`rotation`]), the symmetric eigen solver, the mean of a
//! still window ([`average`]), the axis fit ([`axis_fit`]) and resampling
//! by slerp ([`resample`]).

/// Standard gravity, m/s² (ISO 80000-3): what a still accelerometer reads,
/// where a source gives accelerations without it or in g.
pub(crate) const STANDARD_GRAVITY_M_S2: f32 = 9.806_65;

/// An angle `x` (radians) wrapped to `[-pi, pi)`.
pub(crate) fn wrap_f64(x: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    x - TAU * floor_f64((x + PI) / TAU)
}

pub mod average;
pub mod axis_fit;
pub(crate) mod eigen;
pub(crate) mod euler;
pub(crate) mod hinge_fit;
#[cfg(feature = "std")]
pub(crate) mod io;
pub(crate) mod names;
pub mod resample;
pub mod rotation;

#[cfg(feature = "std")]
mod imp {
    #[inline]
    pub(crate) fn atan2_f64(y: f64, x: f64) -> f64 {
        y.atan2(x)
    }
    #[inline]
    pub(crate) fn sin_cos_f64(x: f64) -> (f64, f64) {
        x.sin_cos()
    }
    #[inline]
    pub(crate) fn exp_f64(x: f64) -> f64 {
        x.exp()
    }
    #[inline]
    pub(crate) fn sqrt_f64(x: f64) -> f64 {
        x.sqrt()
    }
    #[inline(always)]
    pub(crate) fn sqrt(x: f32) -> f32 {
        x.sqrt()
    }
    #[inline]
    pub(crate) fn atan2(y: f32, x: f32) -> f32 {
        y.atan2(x)
    }
    #[inline]
    pub(crate) fn asin(x: f32) -> f32 {
        x.asin()
    }
    #[inline]
    pub(crate) fn floor_f64(x: f64) -> f64 {
        x.floor()
    }
    #[inline]
    pub(crate) fn ceil_f64(x: f64) -> f64 {
        x.ceil()
    }
    #[inline]
    pub(crate) fn round(x: f32) -> f32 {
        x.round()
    }
}

#[cfg(all(not(feature = "std"), feature = "libm"))]
mod imp {
    #[inline]
    pub(crate) fn atan2_f64(y: f64, x: f64) -> f64 {
        libm::atan2(y, x)
    }
    #[inline]
    pub(crate) fn sin_cos_f64(x: f64) -> (f64, f64) {
        (libm::sin(x), libm::cos(x))
    }
    #[inline]
    pub(crate) fn exp_f64(x: f64) -> f64 {
        libm::exp(x)
    }
    #[inline]
    pub(crate) fn sqrt_f64(x: f64) -> f64 {
        libm::sqrt(x)
    }
    #[inline(always)]
    pub(crate) fn sqrt(x: f32) -> f32 {
        libm::sqrtf(x)
    }
    #[inline]
    pub(crate) fn atan2(y: f32, x: f32) -> f32 {
        libm::atan2f(y, x)
    }
    #[inline]
    pub(crate) fn asin(x: f32) -> f32 {
        libm::asinf(x)
    }
    #[inline]
    pub(crate) fn floor_f64(x: f64) -> f64 {
        libm::floor(x)
    }
    #[inline]
    pub(crate) fn ceil_f64(x: f64) -> f64 {
        libm::ceil(x)
    }
    #[inline]
    pub(crate) fn round(x: f32) -> f32 {
        libm::roundf(x)
    }
}

// Without either feature `lib.rs` stops the build with a `compile_error!`;
// this stub only keeps that message the first and only one.
#[cfg(not(any(feature = "std", feature = "libm")))]
mod imp {
    pub(crate) fn atan2_f64(y: f64, _x: f64) -> f64 {
        y
    }
    pub(crate) fn sin_cos_f64(x: f64) -> (f64, f64) {
        (x, x)
    }
    pub(crate) fn exp_f64(x: f64) -> f64 {
        x
    }
    pub(crate) fn sqrt_f64(x: f64) -> f64 {
        x
    }
    pub(crate) fn sqrt(x: f32) -> f32 {
        x
    }
    pub(crate) fn atan2(y: f32, _x: f32) -> f32 {
        y
    }
    pub(crate) fn asin(x: f32) -> f32 {
        x
    }
    pub(crate) fn floor_f64(x: f64) -> f64 {
        x
    }
    pub(crate) fn ceil_f64(x: f64) -> f64 {
        x
    }
    pub(crate) fn round(x: f32) -> f32 {
        x
    }
}

pub(crate) use imp::*;
