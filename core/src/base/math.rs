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

/// Largest integer not above `x`.
#[must_use]
#[inline]
pub fn floor(x: f64) -> f64 {
    libm::floor(x)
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
        assert_eq!((ceil(-1.5), ceil(1.5)), (-1.0, 2.0));
        assert_eq!((abs(-3.0), abs(3.0)), (3.0, 3.0));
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
