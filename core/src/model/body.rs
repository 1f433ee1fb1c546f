//! Robot bodies: the holonomic double integrator (eq. 2.10) and the
//! differential-drive vehicle (eq. 2.21) driven through its holonomic point by
//! output feedback linearisation (eq. 2.23–2.28), with the map Ψ and its inverse.

use glam::DVec2;

use crate::base::math;

/// State of a differential-drive robot, x = (r, θ, v, ω) of eq. 2.21.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffState {
    /// Centre of the wheel axis r, metres.
    pub center: DVec2,
    /// Heading θ, radians.
    pub theta: f64,
    /// Linear speed v along the heading, m/s.
    pub v: f64,
    /// Angular speed ω, rad/s.
    pub omega: f64,
}

/// The holonomic-point state δ = Ψ(x) of eq. 2.25: position, velocity, heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HpState {
    /// HP position (δ1, δ2).
    pub position: DVec2,
    /// HP velocity (δ3, δ4).
    pub velocity: DVec2,
    /// Heading δ5 = θ.
    pub theta: f64,
}

/// Ψ: robot state to HP state (eq. 2.23–2.25), with L the HP offset.
#[must_use]
pub fn psi(x: &DiffState, l: f64) -> HpState {
    let (s, c) = (math::sin(x.theta), math::cos(x.theta));
    HpState {
        position: x.center + l * DVec2::new(c, s),
        velocity: DVec2::new(x.v * c - l * x.omega * s, x.v * s + l * x.omega * c),
        theta: x.theta,
    }
}

/// Ψ⁻¹: HP state back to robot state (eq. 2.26–2.27).
#[must_use]
pub fn psi_inverse(d: &HpState, l: f64) -> DiffState {
    let (s, c) = (math::sin(d.theta), math::cos(d.theta));
    DiffState {
        center: d.position - l * DVec2::new(c, s),
        theta: d.theta,
        v: d.velocity.x * c + d.velocity.y * s,
        omega: (-d.velocity.x * s + d.velocity.y * c) / l,
    }
}

/// The force F and torque τ that make the HP accelerate at `c` (eq. 2.28):
/// u = A⁻¹ (c − b), b the velocity-dependent drift of q̈.
#[must_use]
pub fn linearising_control(x: &DiffState, c: DVec2, l: f64, mass: f64, inertia: f64) -> (f64, f64) {
    let (s, co) = (math::sin(x.theta), math::cos(x.theta));
    let w2 = x.omega * x.omega;
    let b = DVec2::new(
        -x.v * x.omega * s - l * w2 * co,
        x.v * x.omega * co - l * w2 * s,
    );
    let r = c - b;
    // A = [[cos/m, −L sin/J], [sin/m, L cos/J]], det A = L/(m J); its inverse is
    // [[m cos, m sin], [−J sin/L, J cos/L]].
    let force = mass * (co * r.x + s * r.y);
    let torque = inertia * (-s * r.x + co * r.y) / l;
    (force, torque)
}

/// A follower's body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Body {
    /// Omnidirectional: position and velocity of the centre.
    Holonomic {
        /// Centre.
        position: DVec2,
        /// Velocity.
        velocity: DVec2,
    },
    /// Differential drive with HP offset `l`.
    Differential {
        /// State (r, θ, v, ω).
        state: DiffState,
        /// HP offset L = α R.
        l: f64,
    },
}

impl Body {
    /// The point the formation forces act on: the centre, or the holonomic point.
    #[must_use]
    pub fn control_point(&self) -> DVec2 {
        match self {
            Self::Holonomic { position, .. } => *position,
            Self::Differential { state, l } => psi(state, *l).position,
        }
    }

    /// Velocity of the control point.
    #[must_use]
    pub fn control_velocity(&self) -> DVec2 {
        match self {
            Self::Holonomic { velocity, .. } => *velocity,
            Self::Differential { state, l } => psi(state, *l).velocity,
        }
    }

    /// Centre of the body disc.
    #[must_use]
    pub fn center(&self) -> DVec2 {
        match self {
            Self::Holonomic { position, .. } => *position,
            Self::Differential { state, .. } => state.center,
        }
    }

    /// Heading: the world x axis for a holonomic robot, θ for a differential one.
    #[must_use]
    pub fn heading(&self) -> f64 {
        match self {
            Self::Holonomic { .. } => 0.0,
            Self::Differential { state, .. } => state.theta,
        }
    }

    /// The same body where it is, with every velocity zero.
    #[must_use]
    pub fn at_rest(self) -> Self {
        match self {
            Self::Holonomic { position, .. } => Self::Holonomic {
                position,
                velocity: DVec2::ZERO,
            },
            Self::Differential { state, l } => Self::Differential {
                state: DiffState {
                    v: 0.0,
                    omega: 0.0,
                    ..state
                },
                l,
            },
        }
    }

    /// The body kept inside the world `[0, size.x] × [0, size.y]`: the edge
    /// is a wall. A centre beyond it is put back on it, and the velocity
    /// component that carried it out is dropped (a differential robot stops
    /// rolling; it keeps its heading). `None` when the body was inside.
    #[must_use]
    pub fn kept_inside(self, size: DVec2) -> Option<Self> {
        let c = self.center();
        let inside = c.clamp(DVec2::ZERO, size);
        if inside == c {
            return None;
        }
        Some(match self {
            Self::Holonomic { velocity, .. } => {
                let out = |moved: bool, v: f64| if moved { 0.0 } else { v };
                Self::Holonomic {
                    position: inside,
                    velocity: DVec2::new(
                        out(inside.x != c.x, velocity.x),
                        out(inside.y != c.y, velocity.y),
                    ),
                }
            }
            Self::Differential { state, l } => Self::Differential {
                state: DiffState {
                    center: inside,
                    v: 0.0,
                    omega: 0.0,
                    ..state
                },
                l,
            },
        })
    }

    /// Advances one step of `dt` under control-point acceleration `c`, by
    /// semi-implicit Euler: velocities first, then positions with the new
    /// velocities. Speed of the control point is clamped to `v_max`.
    pub fn advance(&mut self, c: DVec2, dt: f64, v_max: f64, mass: f64, inertia: f64) {
        match self {
            Self::Holonomic { position, velocity } => {
                *velocity = math::clamp_length(*velocity + c * dt, v_max);
                *position += *velocity * dt;
            }
            Self::Differential { state, l } => {
                let (force, torque) = linearising_control(state, c, *l, mass, inertia);
                state.v += dt * force / mass;
                state.omega += dt * torque / inertia;
                // q̇ is linear in (v, ω): scaling both scales the HP speed.
                let speed = math::length(psi(state, *l).velocity);
                if speed > v_max {
                    let k = v_max / speed;
                    state.v *= k;
                    state.omega *= k;
                }
                state.theta += dt * state.omega;
                state.center += dt * state.v * math::unit(state.theta);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::Rng;

    #[test]
    fn psi_and_its_inverse_round_trip() {
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let x = DiffState {
                center: DVec2::new(rng.uniform(-50.0, 50.0), rng.uniform(-50.0, 50.0)),
                theta: rng.uniform(-10.0, 10.0),
                v: rng.uniform(-5.0, 5.0),
                omega: rng.uniform(-5.0, 5.0),
            };
            let l = rng.uniform(0.05, 1.0);
            let back = psi_inverse(&psi(&x, l), l);
            assert!((back.center - x.center).length() < 1e-10);
            assert!((back.v - x.v).abs() < 1e-10 && (back.omega - x.omega).abs() < 1e-9);
            assert_eq!(back.theta, x.theta);
        }
    }

    /// With the linearising control the HP is a double integrator: q̈ = c.
    #[test]
    fn linearised_hp_follows_commanded_acceleration() {
        let l = 0.25;
        let dt = 1e-4;
        let mut rng = Rng::new(9);
        for _ in 0..50 {
            let state = DiffState {
                center: DVec2::ZERO,
                theta: rng.uniform(-3.0, 3.0),
                v: rng.uniform(-1.0, 1.0),
                omega: rng.uniform(-2.0, 2.0),
            };
            let c = DVec2::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
            let mut body = Body::Differential { state, l };
            let v0 = body.control_velocity();
            body.advance(c, dt, 100.0, 1.3, 0.04);
            let accel = (body.control_velocity() - v0) / dt;
            assert!(
                (accel - c).length() < 1e-2 * (1.0 + c.length()),
                "q̈ {accel} vs c {c}"
            );
        }
    }

    #[test]
    fn speed_clamp_holds_for_both_bodies() {
        let mut h = Body::Holonomic {
            position: DVec2::ZERO,
            velocity: DVec2::ZERO,
        };
        let mut d = Body::Differential {
            state: DiffState {
                center: DVec2::ZERO,
                theta: 0.3,
                v: 0.0,
                omega: 0.0,
            },
            l: 0.25,
        };
        for _ in 0..1000 {
            h.advance(DVec2::new(30.0, 10.0), 0.01, 2.0, 1.0, 0.03);
            d.advance(DVec2::new(30.0, 10.0), 0.01, 2.0, 1.0, 0.03);
        }
        assert!(h.control_velocity().length() <= 2.0 + 1e-12);
        assert!(d.control_velocity().length() <= 2.0 + 1e-9);
    }

    fn differential(theta: f64, v: f64, omega: f64) -> Body {
        Body::Differential {
            state: DiffState {
                center: DVec2::new(2.0, 3.0),
                theta,
                v,
                omega,
            },
            l: 0.5,
        }
    }

    #[test]
    fn a_body_reports_its_centre_heading_and_control_point() {
        let h = Body::Holonomic {
            position: DVec2::new(1.0, 2.0),
            velocity: DVec2::new(-3.0, 4.0),
        };
        assert_eq!(h.center(), DVec2::new(1.0, 2.0));
        assert_eq!(h.control_point(), DVec2::new(1.0, 2.0));
        assert_eq!(h.control_velocity(), DVec2::new(-3.0, 4.0));
        assert_eq!(h.heading(), 0.0);
        // Heading +90°, rolling at 2 m/s and turning at 1 rad/s, L = 0.5 m:
        // the HP sits 0.5 m ahead and moves forward at 2 and sideways at −L ω.
        let d = differential(core::f64::consts::FRAC_PI_2, 2.0, 1.0);
        assert_eq!(d.center(), DVec2::new(2.0, 3.0));
        assert_eq!(d.heading(), core::f64::consts::FRAC_PI_2);
        assert!((d.control_point() - DVec2::new(2.0, 3.5)).length() < 1e-15);
        assert!((d.control_velocity() - DVec2::new(-0.5, 2.0)).length() < 1e-15);
    }

    #[test]
    fn at_rest_keeps_the_pose_and_drops_every_speed() {
        let h = Body::Holonomic {
            position: DVec2::new(1.0, 2.0),
            velocity: DVec2::new(-3.0, 4.0),
        };
        assert_eq!(
            h.at_rest(),
            Body::Holonomic {
                position: DVec2::new(1.0, 2.0),
                velocity: DVec2::ZERO
            }
        );
        assert_eq!(
            differential(0.7, 2.0, -1.0).at_rest(),
            differential(0.7, 0.0, 0.0)
        );
    }

    #[test]
    fn the_world_edge_stops_only_the_motion_across_it() {
        let size = DVec2::new(10.0, 8.0);
        let h = |x: f64, y: f64| Body::Holonomic {
            position: DVec2::new(x, y),
            velocity: DVec2::new(1.0, -2.0),
        };
        assert_eq!(h(5.0, 4.0).kept_inside(size), None);
        assert_eq!(
            h(10.0, 0.0).kept_inside(size),
            None,
            "on the edge is inside"
        );
        assert_eq!(
            h(10.5, 4.0).kept_inside(size),
            Some(Body::Holonomic {
                position: DVec2::new(10.0, 4.0),
                velocity: DVec2::new(0.0, -2.0)
            })
        );
        assert_eq!(
            h(3.0, -0.1).kept_inside(size),
            Some(Body::Holonomic {
                position: DVec2::new(3.0, 0.0),
                velocity: DVec2::new(1.0, 0.0)
            })
        );
        let mut out = differential(0.7, 2.0, -1.0);
        if let Body::Differential { state, .. } = &mut out {
            state.center = DVec2::new(-1.0, 9.0);
        }
        let Some(Body::Differential { state, l }) = out.kept_inside(size) else {
            panic!("put back inside");
        };
        assert_eq!(
            (state.center, state.theta, state.v, state.omega, l),
            (DVec2::new(0.0, 8.0), 0.7, 0.0, 0.0, 0.5)
        );
    }

    /// Semi-implicit Euler: the new velocity moves the position, on numbers
    /// that are exact in binary.
    #[test]
    fn a_holonomic_step_moves_with_the_new_velocity() {
        let mut h = Body::Holonomic {
            position: DVec2::new(1.0, 2.0),
            velocity: DVec2::new(0.5, -0.25),
        };
        h.advance(DVec2::new(2.0, 1.0), 0.5, 10.0, 3.0, 7.0);
        assert_eq!(
            h,
            Body::Holonomic {
                position: DVec2::new(1.0 + 1.5 * 0.5, 2.0 + 0.25 * 0.5),
                velocity: DVec2::new(1.5, 0.25)
            }
        );
        // Clamped to exactly v_max, in the same direction.
        h.advance(DVec2::new(60.0, 80.0), 1.0, 5.0, 3.0, 7.0);
        assert!((h.control_velocity().length() - 5.0).abs() < 1e-12);
    }

    /// One differential step from rest along +x, by hand from eq. 2.28 with
    /// m = 2 kg, J = 0.25 kg m², L = 0.5 m, c = (1, 0.5) m/s², dt = 0.5 s:
    /// F = m c_x = 2 N, τ = J c_y / L = 0.25 N m, so v = dt F / m = 0.5 m/s,
    /// ω = dt τ / J = 0.5 rad/s, θ = dt ω = 0.25 rad and the centre rolls
    /// dt v = 0.25 m along the new heading.
    #[test]
    fn a_differential_step_follows_eq_2_28_then_rolls_along_the_new_heading() {
        let mut d = Body::Differential {
            state: DiffState {
                center: DVec2::new(1.0, 1.0),
                theta: 0.0,
                v: 0.0,
                omega: 0.0,
            },
            l: 0.5,
        };
        d.advance(DVec2::new(1.0, 0.5), 0.5, 10.0, 2.0, 0.25);
        let Body::Differential { state, .. } = d else {
            panic!("still differential");
        };
        assert_eq!((state.v, state.omega, state.theta), (0.5, 0.5, 0.25));
        let want = DVec2::new(1.0, 1.0) + 0.25 * DVec2::new(0.25_f64.cos(), 0.25_f64.sin());
        assert!((state.center - want).length() < 1e-15, "{}", state.center);
        // Too fast: v and ω scaled together until the HP moves at v_max.
        let mut fast = d;
        fast.advance(DVec2::new(40.0, 30.0), 0.5, 1.5, 2.0, 0.25);
        let Body::Differential { state: after, l } = fast else {
            panic!("still differential");
        };
        assert!((math::length(psi(&after, l).velocity) - 1.5).abs() < 1e-12);
        let unclamped = {
            let mut free = d;
            free.advance(DVec2::new(40.0, 30.0), 0.5, f64::INFINITY, 2.0, 0.25);
            let Body::Differential { state, .. } = free else {
                panic!("still differential");
            };
            state
        };
        assert!((after.v / after.omega - unclamped.v / unclamped.omega).abs() < 1e-12);
    }
}
