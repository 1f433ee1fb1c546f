//! The one facade for transcendental functions: every one comes from `libm`,
//! so a trajectory is bit-identical natively and in wasm.

/// Square root (IEEE correctly rounded everywhere, routed here for uniformity).
#[must_use]
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Sine of `x` radians.
#[must_use]
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// Cosine of `x` radians.
#[must_use]
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// Four-quadrant arc tangent of `y / x`.
#[must_use]
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// Natural logarithm.
#[must_use]
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// Largest integer not above `x`: exact, as `libm::floor` is, bit for bit
/// (−0 stays −0), by truncation through `i64`, which the sensor pass's
/// tile lookups use on every robot and which libm's portable version makes
/// the costliest part of a clear robot's reading.
#[must_use]
#[inline]
#[expect(
    clippy::cast_possible_truncation,
    clippy::cast_precision_loss,
    reason = "|x| < 2^52 here: the truncation is exact, and so is its way back"
)]
pub fn floor(x: f64) -> f64 {
    // From 2^52 on (and for NaN and ±∞) every f64 is whole already.
    if abs(x) >= 4_503_599_627_370_496.0 || x.is_nan() {
        return x;
    }
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        // The truncation has x's sign but for a zero: keep x's there.
        f64::from_bits(t.to_bits() | (x.to_bits() & (1 << 63)))
    }
}

/// Smallest integer not below `x`.
#[must_use]
#[inline]
pub fn ceil(x: f64) -> f64 {
    libm::ceil(x)
}

/// Absolute value.
#[must_use]
#[inline]
pub fn abs(x: f64) -> f64 {
    libm::fabs(x)
}

/// Arc cosine of `x` in [−1, 1], in radians.
#[must_use]
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}

/// `x` raised to the power `y`.
#[must_use]
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// Base-10 logarithm.
#[must_use]
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

/// Nearest integer, halves away from zero.
#[must_use]
#[inline]
pub fn round(x: f64) -> f64 {
    libm::round(x)
}

/// √(x² + y²) without undue overflow.
#[must_use]
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// √(x² + y²) in `f32`, for the renderer's pixel-space points.
#[must_use]
#[inline]
pub fn hypotf(x: f32, y: f32) -> f32 {
    libm::hypotf(x, y)
}

/// Square root in `f32` (correctly rounded), for the pair kernel's lanes and the cells.
#[must_use]
#[inline]
pub fn sqrtf(x: f32) -> f32 {
    libm::sqrtf(x)
}

/// Tangent of `x` radians.
#[must_use]
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// Arc sine of `x` in [−1, 1], in radians.
#[must_use]
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// Arc tangent of `x`, in radians in [−π/2, π/2].
#[must_use]
#[inline]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}

/// Hyperbolic sine.
#[must_use]
#[inline]
pub fn sinh(x: f64) -> f64 {
    libm::sinh(x)
}

/// Hyperbolic cosine.
#[must_use]
#[inline]
pub fn cosh(x: f64) -> f64 {
    libm::cosh(x)
}

/// Hyperbolic tangent.
#[must_use]
#[inline]
pub fn tanh(x: f64) -> f64 {
    libm::tanh(x)
}

/// Inverse hyperbolic sine.
#[must_use]
#[inline]
pub fn asinh(x: f64) -> f64 {
    libm::asinh(x)
}

/// Inverse hyperbolic cosine (`x` ≥ 1).
#[must_use]
#[inline]
pub fn acosh(x: f64) -> f64 {
    libm::acosh(x)
}

/// Inverse hyperbolic tangent (`x` in (−1, 1)).
#[must_use]
#[inline]
pub fn atanh(x: f64) -> f64 {
    libm::atanh(x)
}

/// e raised to the power `x`.
#[must_use]
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// The integer part of `x`, rounded towards zero.
#[must_use]
#[inline]
pub fn trunc(x: f64) -> f64 {
    libm::trunc(x)
}

/// The remainder of `x / y` with the sign of `x` (C's `fmod`, Rust's `%`):
/// exact in IEEE arithmetic, routed here so that no float operation of a
/// script is left to the platform's own library.
#[must_use]
#[inline]
pub fn rem(x: f64, y: f64) -> f64 {
    libm::fmod(x, y)
}

/// Radians to degrees.
#[must_use]
#[inline]
pub fn degrees(rad: f64) -> f64 {
    rad * (180.0 / core::f64::consts::PI)
}

/// Degrees to radians.
#[must_use]
#[inline]
pub fn radians(deg: f64) -> f64 {
    deg * (core::f64::consts::PI / 180.0)
}

/// Length of a vector, through this facade.
#[must_use]
#[inline]
pub fn length(v: glam::DVec2) -> f64 {
    sqrt(v.x * v.x + v.y * v.y)
}

/// Unit vector at angle `theta` from the world x axis.
#[must_use]
#[inline]
pub fn unit(theta: f64) -> glam::DVec2 {
    glam::DVec2::new(cos(theta), sin(theta))
}

/// Scales `v` down so its length is at most `max` (a non-positive `max` gives zero).
#[must_use]
pub fn clamp_length(v: glam::DVec2, max: f64) -> glam::DVec2 {
    let len = length(v);
    if len <= max {
        v
    } else if max <= 0.0 || !len.is_finite() {
        // An infinite vector has no usable direction length; keep its direction by sign only.
        if max <= 0.0 {
            glam::DVec2::ZERO
        } else {
            let dir = glam::DVec2::new(sign(v.x), sign(v.y));
            dir * (max / length(dir).max(1.0))
        }
    } else {
        v * (max / len)
    }
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec2;

    #[test]
    fn the_facade_gives_the_functions_it_names() {
        assert_eq!(sqrt(2.25), 1.5);
        assert_eq!(sin(core::f64::consts::FRAC_PI_2), 1.0);
        assert_eq!(cos(0.0), 1.0);
        assert_eq!(atan2(1.0, -1.0), 3.0 * core::f64::consts::FRAC_PI_4);
        assert_eq!(ln(1.0), 0.0);
        assert!((ln(core::f64::consts::E) - 1.0).abs() < 1e-15);
        assert_eq!((floor(-1.5), floor(1.5)), (-2.0, 1.0));
        // floor is libm's, bit for bit: zeros' signs, halves, the edges of
        // exactness, non-finite values and a spread of magnitudes.
        let mut edge = alloc::vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            -1e-300,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9.3e18,
            -9.3e18,
            1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
        ];
        let mut rng = crate::base::rng::Rng::new(9);
        for _ in 0..20_000 {
            let e = rng.uniform(-60.0, 60.0);
            edge.push(rng.uniform(-1.0, 1.0) * libm::exp2(e));
        }
        for x in edge {
            assert_eq!(floor(x).to_bits(), libm::floor(x).to_bits(), "floor({x:e})");
        }
        assert!(floor(f64::NAN).is_nan());
        assert_eq!((ceil(-1.5), ceil(1.5)), (-1.0, 2.0));
        assert_eq!((abs(-3.0), abs(3.0)), (3.0, 3.0));
        assert!((tan(core::f64::consts::FRAC_PI_4) - 1.0).abs() < 1e-15);
        assert_eq!(asin(1.0), core::f64::consts::FRAC_PI_2);
        assert_eq!(atan(1.0), core::f64::consts::FRAC_PI_4);
        assert_eq!((sinh(0.0), cosh(0.0), tanh(0.0)), (0.0, 1.0, 0.0));
        assert!(
            (sinh(1.0) - (core::f64::consts::E - 1.0 / core::f64::consts::E) / 2.0).abs() < 1e-15
        );
        assert!(
            (cosh(1.0) - f64::midpoint(core::f64::consts::E, 1.0 / core::f64::consts::E)).abs()
                < 1e-15
        );
        assert_eq!((asinh(0.0), acosh(1.0), atanh(0.0)), (0.0, 0.0, 0.0));
        assert!((asinh(sinh(0.7)) - 0.7).abs() < 1e-15);
        assert!((acosh(cosh(0.7)) - 0.7).abs() < 1e-15);
        assert!((atanh(tanh(0.7)) - 0.7).abs() < 1e-15);
        assert!((exp(1.0) - core::f64::consts::E).abs() < 1e-15);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!((trunc(-1.7), trunc(1.7)), (-1.0, 1.0));
        assert_eq!((rem(7.5, 2.0), rem(-7.5, 2.0)), (1.5, -1.5));
        assert_eq!(degrees(core::f64::consts::PI), 180.0);
        assert_eq!(radians(180.0), core::f64::consts::PI);
        assert_eq!(radians(-90.0), -core::f64::consts::FRAC_PI_2);
        assert_eq!(length(DVec2::new(-3.0, 4.0)), 5.0);
        let u = unit(core::f64::consts::FRAC_PI_3);
        assert!((u - DVec2::new(0.5, 0.75_f64.sqrt())).length() < 1e-15);
    }

    #[test]
    fn clamp_length_shortens_only_what_is_too_long() {
        let v = DVec2::new(3.0, -4.0);
        assert_eq!(clamp_length(v, 5.0), v, "exactly at the limit");
        assert_eq!(clamp_length(v, 6.0), v);
        assert_eq!(clamp_length(v, 2.5), DVec2::new(1.5, -2.0));
        assert_eq!(clamp_length(v, 0.0), DVec2::ZERO);
        assert_eq!(clamp_length(v, -1.0), DVec2::ZERO);
        // Infinite: the direction by sign, at the limit's length.
        assert_eq!(
            clamp_length(DVec2::new(f64::INFINITY, 0.0), 2.0),
            DVec2::new(2.0, 0.0)
        );
        assert_eq!(
            clamp_length(DVec2::new(0.0, f64::NEG_INFINITY), 2.0),
            DVec2::new(0.0, -2.0)
        );
        let both = clamp_length(DVec2::new(f64::NEG_INFINITY, f64::INFINITY), 2.0);
        assert!(
            (both - DVec2::new(-2.0, 2.0) / 2.0_f64.sqrt()).length() < 1e-15,
            "{both}"
        );
        assert_eq!(
            clamp_length(DVec2::new(f64::INFINITY, 1.0), 0.0),
            DVec2::ZERO
        );
    }
}
