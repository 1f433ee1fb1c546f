//! Interaction potentials V_I1 (spring), V_I2 (constant) and V_I3 (log), the
//! bump function β, and each potential's force magnitude f and energy V.
//!
//! Sign convention (eq. 2.13): the force on i is `−f(q_ij) q̂_ij`, so a
//! positive f attracts and a negative f repels.

use crate::base::config::{LinkParams, PotentialKind};
use crate::base::math;

/// One link class, ready to evaluate: shape, ξ, d0, d1 and the optional bump start a.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Potential {
    /// Shape.
    pub kind: PotentialKind,
    /// Scaling ξ.
    pub xi: f64,
    /// Desired distance d0.
    pub d0: f64,
    /// Range d1 (also the bump's end b).
    pub d1: f64,
    /// Bump start a; `None` without the bump.
    pub bump_a: Option<f64>,
}

/// Below this distance two bodies are treated as this far apart, so the log
/// potential's `d0³/q` and `ln q` stay finite when robots coincide.
pub const MIN_DISTANCE: f64 = 1e-6;

#[cfg(all(test, feature = "std"))]
std::thread_local! {
    /// The quadratures this test thread has worked out: what a readout
    /// costs, counted rather than timed.
    pub(crate) static QUADRATURES: core::cell::Cell<u64> = const { core::cell::Cell::new(0) };
}

/// Gauss–Legendre nodes and weights on [−1, 1], five points (exact to degree 9).
const GL_NODES: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683,
    0.0,
    0.538_469_310_105_683,
    0.906_179_845_938_664,
];
const GL_WEIGHTS: [f64; 5] = [
    0.236_926_885_056_189,
    0.478_628_670_499_366,
    0.568_888_888_888_889,
    0.478_628_670_499_366,
    0.236_926_885_056_189,
];
/// Panels of the composite quadrature over the bump's interval.
const GL_PANELS: usize = 16;

/// Taylor coefficients of sin s = s·Σ c_k s^(2k), k = 0…5: on |s| ≤ π/2 the
/// error is below 6·10⁻⁸. The bump uses this polynomial (not `libm::sin`) so
/// that the vectorised pair kernel and the scalar code evaluate the same
/// function, and every lane of every target gets the same bits.
pub const SIN_TAYLOR: [f64; 6] = [
    1.0,
    -1.0 / 6.0,
    1.0 / 120.0,
    -1.0 / 5040.0,
    1.0 / 362_880.0,
    -1.0 / 39_916_800.0,
];

/// sin s for |s| ≤ π/2 by [`SIN_TAYLOR`], Horner from the highest term.
#[must_use]
pub fn sin_poly(s: f64) -> f64 {
    let s2 = s * s;
    let mut acc = SIN_TAYLOR[5];
    for c in SIN_TAYLOR[..5].iter().rev() {
        acc = acc * s2 + c;
    }
    acc * s
}

/// The smooth part of the bump on t = (b − x)/(b − a) ∈ [0, 1]:
/// sin²(πt/2) = ½ + ½ sin(π(t − ½)).
#[must_use]
pub fn bump_of_t(t: f64) -> f64 {
    0.5 + 0.5 * sin_poly(core::f64::consts::PI * (t - 0.5))
}

/// The bump function β(x; a, b) of eq. 2.15: 1 up to a, sin² down to 0 at b.
#[must_use]
pub fn bump(x: f64, a: f64, b: f64) -> f64 {
    if x <= a {
        1.0
    } else if x <= b {
        bump_of_t((b - x) / (b - a))
    } else {
        0.0
    }
}

impl Potential {
    /// A link class from its scenario parameters, with ξ scaled by `xi_scale`.
    #[must_use]
    pub fn new(
        kind: PotentialKind,
        params: LinkParams,
        bump_a_fraction: Option<f64>,
        xi_scale: f64,
    ) -> Self {
        Self {
            kind,
            xi: params.xi * xi_scale,
            d0: params.d0,
            d1: params.d1,
            bump_a: bump_a_fraction.map(|f| f * params.d1),
        }
    }

    /// The force without the bump or the cutoff: the shape itself.
    fn raw_force(&self, q: f64) -> f64 {
        let q = q.max(MIN_DISTANCE);
        match self.kind {
            PotentialKind::Spring => self.xi * (q - self.d0),
            PotentialKind::Constant => {
                if q > self.d0 {
                    self.xi
                } else if q < self.d0 {
                    -self.xi
                } else {
                    0.0
                }
            }
            PotentialKind::Log => {
                let d03 = self.d0 * self.d0 * self.d0;
                self.xi * (q * q - d03 / q)
            }
        }
    }

    /// The closed-form potential of the shape, zero at d0.
    fn raw_energy(&self, q: f64) -> f64 {
        let q = q.max(MIN_DISTANCE);
        match self.kind {
            PotentialKind::Spring => 0.5 * self.xi * (q - self.d0) * (q - self.d0),
            // Erratum: eq. 2.17 writes ξ(q − d0), whose gradient would attract
            // everywhere; the potential of the force of eq. 2.18 is ξ|q − d0|.
            PotentialKind::Constant => self.xi * math::abs(q - self.d0),
            PotentialKind::Log => {
                let d03 = self.d0 * self.d0 * self.d0;
                // d0³ ln d0 → 0 as d0 → 0 (the tracking links use d0 = 0).
                let d0_term = if self.d0 > 0.0 {
                    d03 * math::ln(self.d0)
                } else {
                    0.0
                };
                self.xi * (q * q * q / 3.0 - d03 * math::ln(q) - d03 / 3.0 + d0_term)
            }
        }
    }

    /// Force magnitude f(q): positive attracts, negative repels; zero beyond d1.
    #[must_use]
    pub fn force(&self, q: f64) -> f64 {
        match self.bump_a {
            Some(a) => self.raw_force(q) * bump(q, a, self.d1),
            None if q > self.d1 => 0.0,
            None => self.raw_force(q),
        }
    }

    /// Potential V(q), with −dV/dq = −f: zero at d0 for every shape.
    ///
    /// Without the bump V drops to 0 beyond d1, as in eq. 2.12. With the bump V
    /// is the integral of the scaled force (the thesis integrates it
    /// numerically, Fig. 2.8b), here by composite Gauss–Legendre quadrature, and
    /// is constant beyond d1, so it is continuous there.
    #[must_use]
    pub fn energy(&self, q: f64) -> f64 {
        match self.bump_a {
            None if q > self.d1 => 0.0,
            None => self.raw_energy(q),
            Some(a) if q <= a => self.raw_energy(q),
            Some(a) => self.raw_energy(a) + self.bumped_integral(a, q.min(self.d1)),
        }
    }

    /// ∫ f(s) β(s) ds from `from` to `to`.
    fn bumped_integral(&self, from: f64, to: f64) -> f64 {
        #[cfg(all(test, feature = "std"))]
        QUADRATURES.with(|n| n.set(n.get() + 1));
        #[expect(
            clippy::cast_precision_loss,
            reason = "counts and indices stay far below 2^52"
        )]
        let h = (to - from) / GL_PANELS as f64;
        let mut sum = 0.0;
        for panel in 0..GL_PANELS {
            #[expect(
                clippy::cast_precision_loss,
                reason = "counts and indices stay far below 2^52"
            )]
            let mid = from + h * (panel as f64 + 0.5);
            for (node, weight) in GL_NODES.iter().zip(GL_WEIGHTS) {
                let s = mid + 0.5 * h * node;
                sum += weight * self.force(s);
            }
        }
        sum * 0.5 * h
    }
}

/// [`Potential::energy`] for many distances at once (a readout over every
/// pair of a swarm): the two numbers it works out again on every call past
/// the bump's start — V(a), and beyond d1 the whole plateau V(a) + ∫ from a
/// to d1, a quadrature of 80 forces — worked out once. The same bits as
/// `energy`, for every distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyCurve {
    potential: Potential,
    /// V(a) (0 without the bump).
    at_bump: f64,
    /// V beyond d1 with the bump (0 without it).
    plateau: f64,
}

impl EnergyCurve {
    /// The curve of `potential`.
    #[must_use]
    pub fn new(potential: Potential) -> Self {
        let (at_bump, plateau) = potential.bump_a.map_or((0.0, 0.0), |a| {
            let at = potential.raw_energy(a);
            (at, at + potential.bumped_integral(a, potential.d1))
        });
        Self {
            potential,
            at_bump,
            plateau,
        }
    }

    /// V(q), as [`Potential::energy`] computes it.
    #[must_use]
    pub fn energy(&self, q: f64) -> f64 {
        let p = &self.potential;
        match p.bump_a {
            Some(a) if q > a && q >= p.d1 => self.plateau,
            Some(a) if q > a => self.at_bump + p.bumped_integral(a, q),
            _ => p.energy(q),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all_shapes(bump: Option<f64>) -> [Potential; 3] {
        [
            PotentialKind::Spring,
            PotentialKind::Constant,
            PotentialKind::Log,
        ]
        .map(|kind| Potential {
            kind,
            xi: 0.7,
            d0: 3.0,
            d1: 5.0,
            bump_a: bump,
        })
    }

    /// −dV/dq must equal −f: the energy used by tests and plots is the one the forces come from.
    #[test]
    fn energy_derivative_matches_force_with_and_without_bump() {
        for bump in [None, Some(4.0)] {
            for p in all_shapes(bump) {
                for i in 1..48 {
                    let q = 0.1 * f64::from(i);
                    if (q - p.d0).abs() < 0.02 || (q - p.d1).abs() < 0.02 {
                        continue; // the kink of V_I2 and the cutoff
                    }
                    let h = 1e-5;
                    let dv = (p.energy(q + h) - p.energy(q - h)) / (2.0 * h);
                    let f = p.force(q);
                    assert!(
                        (dv - f).abs() < 1e-5 * (1.0 + f.abs()),
                        "{:?} bump {bump:?} q {q}: dV/dq {dv} f {f}",
                        p.kind
                    );
                }
            }
        }
    }

    /// Without the bump a link holds up to and including d1 (the pair
    /// kernel's `q ≤ d1`): exactly at d1 the force and the energy are the
    /// shape's own, just past it both are zero.
    #[test]
    fn without_the_bump_a_link_holds_at_exactly_d1() {
        for p in all_shapes(None) {
            let past = p.d1 * (1.0 + 1e-12);
            assert_eq!(p.force(p.d1), p.raw_force(p.d1), "{:?}", p.kind);
            assert!(p.force(p.d1) > 0.0, "{:?} still pulls at d1", p.kind);
            assert_eq!((p.force(past), p.energy(past)), (0.0, 0.0), "{:?}", p.kind);
            assert_eq!(p.energy(p.d1), p.raw_energy(p.d1), "{:?}", p.kind);
            assert!(p.energy(p.d1) > 0.0, "{:?}", p.kind);
        }
    }

    #[test]
    fn constant_shape_has_no_dead_band_around_d0() {
        // V_I2 pulls with ξ the moment q passes d0, and pushes with ξ below it.
        let p = all_shapes(None)
            .into_iter()
            .find(|p| p.kind == PotentialKind::Constant)
            .expect("V_I2");
        for eps in [1e-9, 1e-6, 1e-3] {
            assert_eq!(p.force(p.d0 + eps), p.xi, "at d0 + {eps}");
            assert_eq!(p.force(p.d0 - eps), -p.xi, "at d0 - {eps}");
        }
    }

    #[test]
    fn equilibrium_at_d0_attracts_beyond_repels_inside() {
        for p in all_shapes(None) {
            assert!(p.force(p.d0).abs() < 1e-12, "{:?}", p.kind);
            assert!(p.force(p.d0 + 0.5) > 0.0, "{:?} attracts beyond d0", p.kind);
            assert!(p.force(p.d0 - 0.5) < 0.0, "{:?} repels inside d0", p.kind);
            assert!(
                p.energy(p.d0).abs() < 1e-12,
                "{:?} zero energy at d0",
                p.kind
            );
            assert_eq!(p.force(p.d1 + 0.1), 0.0);
        }
    }

    #[test]
    fn bump_makes_force_and_energy_continuous_at_d1() {
        for p in all_shapes(Some(4.0)) {
            let below = p.force(p.d1 - 1e-7);
            assert!(
                below.abs() < 1e-6,
                "{:?} force {below} just below d1",
                p.kind
            );
            let jump = (p.energy(p.d1 + 1e-7) - p.energy(p.d1 - 1e-7)).abs();
            assert!(jump < 1e-6, "{:?} energy jump {jump}", p.kind);
        }
        assert_eq!(bump(1.0, 4.0, 5.0), 1.0);
        assert!((bump(4.5, 4.0, 5.0) - 0.5).abs() < 1e-12);
        assert_eq!(bump(5.5, 4.0, 5.0), 0.0);
    }

    #[test]
    fn log_potential_is_finite_at_zero_distance_and_with_zero_d0() {
        let p = Potential {
            kind: PotentialKind::Log,
            xi: 1.0,
            d0: 3.0,
            d1: 100.0,
            bump_a: None,
        };
        assert!(p.force(0.0).is_finite() && p.force(0.0) < 0.0);
        assert!(p.energy(0.0).is_finite());
        let tracking = Potential { d0: 0.0, ..p };
        assert!((tracking.energy(2.0) - 8.0 / 3.0).abs() < 1e-12);
        assert!((tracking.force(2.0) - 4.0).abs() < 1e-12);
    }

    /// Each shape's force and energy at a distance where they are easy by
    /// hand: ξ = 0.7, d0 = 3, q = 4 (and q = 2 inside d0).
    #[test]
    fn each_shape_gives_its_equations_values() {
        let [spring, constant, log] = all_shapes(None);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        // V_I1 (eq. 2.16): f = ξ (q − d0), V = ξ (q − d0)² / 2.
        assert!(close(spring.force(4.0), 0.7) && close(spring.force(2.0), -0.7));
        assert!(close(spring.energy(4.0), 0.35) && close(spring.energy(2.0), 0.35));
        // V_I2 (eq. 2.18): f = ±ξ, V = ξ |q − d0|.
        assert!(close(constant.force(4.0), 0.7) && close(constant.force(2.0), -0.7));
        assert!(close(constant.energy(4.5), 1.05) && close(constant.energy(2.0), 0.7));
        assert_eq!(constant.force(3.0), 0.0, "no push or pull at d0 itself");
        // V_I3 (eq. 2.19): f = ξ (q² − d0³/q), V = ξ (q³/3 − d0³ ln q − d0³/3 + d0³ ln d0).
        assert!(close(log.force(4.0), 0.7 * (16.0 - 27.0 / 4.0)));
        let v = |q: f64| 0.7 * (q * q * q / 3.0 - 27.0 * q.ln() - 9.0 + 27.0 * 3.0_f64.ln());
        assert!(close(log.energy(4.0), v(4.0)) && close(log.energy(2.0), v(2.0)));
        // Beyond d1 without the bump: no force and no energy (eq. 2.12).
        for p in [spring, constant, log] {
            assert_eq!((p.force(5.0 + 1e-9), p.energy(5.0 + 1e-9)), (0.0, 0.0));
            assert!(p.energy(5.0) != 0.0, "{:?} still counts at d1", p.kind);
        }
    }

    #[test]
    fn a_link_takes_its_parameters_with_xi_scaled_and_the_bump_a_fraction_of_d1() {
        let params = LinkParams {
            xi: 2.0,
            d0: 1.5,
            d1: 8.0,
        };
        let p = Potential::new(PotentialKind::Spring, params, Some(0.75), 0.25);
        assert_eq!(
            p,
            Potential {
                kind: PotentialKind::Spring,
                xi: 0.5,
                d0: 1.5,
                d1: 8.0,
                bump_a: Some(6.0)
            }
        );
        assert_eq!(
            Potential::new(PotentialKind::Log, params, None, 1.0).bump_a,
            None
        );
    }

    /// With the bump, V rises by ∫ f β from a on and stays constant past d1.
    #[test]
    fn the_bumped_energy_is_the_integral_of_the_bumped_force() {
        for p in all_shapes(Some(4.0)) {
            let plain = Potential { bump_a: None, ..p };
            assert_eq!(p.energy(3.5), plain.energy(3.5), "below a, the closed form");
            assert_eq!(p.energy(4.0), plain.energy(4.0), "a included");
            // A fine midpoint sum of f β from a = 4 to q = 4.6.
            let n = 20_000_u32;
            let h = 0.6 / f64::from(n);
            let sum: f64 = (0..n)
                .map(|i| p.force(4.0 + h * (f64::from(i) + 0.5)) * h)
                .sum();
            let rise = p.energy(4.6) - p.energy(4.0);
            assert!((rise - sum).abs() < 1e-9, "{:?}: {rise} vs {sum}", p.kind);
            assert_eq!(
                p.energy(7.0),
                p.energy(5.0),
                "{:?} constant past d1",
                p.kind
            );
        }
    }

    #[test]
    fn the_sine_polynomial_is_the_sine_on_its_interval() {
        for i in -20..=20 {
            let s = f64::from(i) * core::f64::consts::FRAC_PI_2 / 20.0;
            assert!((sin_poly(s) - s.sin()).abs() < 6e-8, "{s}");
        }
        assert_eq!(sin_poly(0.0), 0.0);
        assert!((bump_of_t(1.0) - 1.0).abs() < 1e-7 && bump_of_t(0.0).abs() < 1e-7);
        assert_eq!(bump(4.0, 4.0, 5.0), 1.0, "1 up to a, a included");
        assert!(bump(5.0, 4.0, 5.0).abs() < 1e-7, "0 at b");
        assert!(
            (bump(4.25, 4.0, 5.0) - (0.375 * core::f64::consts::PI).sin().powi(2)).abs() < 1e-7
        );
    }

    /// The curve gives `energy`'s bits at every distance: inside the bump's
    /// start, in the bump, at d1 exactly, beyond it, at the ends of the
    /// number line — for every shape, with and without the bump, and with a
    /// bump that starts past d1.
    #[test]
    fn an_energy_curve_is_energy_to_the_bit() {
        // The last: a bump that would start past d1.
        for bump in [None, Some(4.0), Some(6.0)] {
            for p in all_shapes(bump) {
                let curve = EnergyCurve::new(p);
                let mut qs = alloc::vec![
                    0.0,
                    MIN_DISTANCE / 2.0,
                    p.d0,
                    4.0,
                    p.d1,
                    p.d1 * (1.0 + 1e-15),
                    1e300,
                    f64::INFINITY,
                    f64::NAN,
                    -1.0,
                ];
                qs.extend((0..700).map(|i| 0.01 * f64::from(i)));
                for q in qs {
                    assert_eq!(
                        curve.energy(q).to_bits(),
                        p.energy(q).to_bits(),
                        "{:?} bump {bump:?} at {q}",
                        p.kind
                    );
                }
            }
        }
    }
}
