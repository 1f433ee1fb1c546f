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
