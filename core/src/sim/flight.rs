//! Aircraft flights as chains of segments: straight legs (constant speed or constant acceleration), coordinated
//! turns (constant turn rate, from a rate or a bank angle), climbs and descents (constant or linearly changing
//! vertical rate), and the take-off and landing sequences built from them.
//!
//! # Geometry
//! Each segment is flown in the horizontal plane at the segment's start point and start height (the plane normal
//! to the WGS-84 ellipsoid there): a straight leg is a straight line there, a turn a circular arc, both in closed
//! form, so speeds are speeds over the ground at the aircraft's height (not scaled down to sea level). A point of
//! that plane is carried along the ellipsoid normal to the ellipsoid and then lifted to the segment's height above the
//! ellipsoid at that instant, so heights are exact geodetic heights (a "level" leg stays at constant height above
//! the ellipsoid, not in a flat plane that would climb 1.8 km over 150 km). The next segment starts in the tangent
//! plane of the end point, with the end heading carried over. The projection shortens ground distances by about
//! `d^3 / (3 R^2)` (under 1 m for a 50 km leg, about 25 m for 150 km) and puts a heading kink of order `(d/R)^2`
//! at a long segment's end; the truth is still exactly [`Flight::position_ecef`], which is what the plots sample.

use core::f64::consts::PI;

use nalgebra::Vector3;

use crate::geo::{Geodetic, LocalFrame};
use crate::math::{atan2, cos, sin};

use super::SimError;

/// Standard gravity (m/s^2), for turn rates from bank angles: `rate = g tan(bank) / speed`.
pub const STANDARD_GRAVITY_MPS2: f64 = 9.806_65;

/// The kinematic state of an aircraft at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlightState {
    /// Seconds of day.
    pub time_s: f64,
    /// Position; `height_m` is the height above the WGS-84 ellipsoid.
    pub position: Geodetic,
    /// Track angle over the ground, clockwise from true north in the local horizontal plane (rad).
    pub heading_rad: f64,
    /// Horizontal speed (m/s).
    pub speed_mps: f64,
    /// Rate of change of height (m/s, positive up).
    pub vertical_rate_mps: f64,
}

/// The horizontal path of a segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Turn {
    Straight,
    /// Constant turn rate (rad/s); positive turns right (clockwise seen from above).
    Rate(f64),
    /// Coordinated turn at this bank angle (rad, positive right): rate `g tan(bank) / speed`.
    Bank(f64),
}

/// The vertical profile of a segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Vertical {
    /// Constant vertical rate (m/s, positive up) for the whole segment; 0 is level flight.
    Rate(f64),
    /// Vertical rate changing linearly from the previous segment's end rate to this one (a rotation or a flare).
    RampTo(f64),
}

/// One segment of a flight. Speed changes linearly from the previous segment's end speed to `end_speed_mps`;
/// turns must be flown at constant speed (a turn with a speed change has no closed form and is refused).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub duration_s: f64,
    pub end_speed_mps: f64,
    pub turn: Turn,
    pub vertical: Vertical,
}

/// Take-off: ground roll at runway height accelerating from rest, rotation (vertical rate ramping up), climb-out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TakeOff {
    pub ground_roll_s: f64,
    /// Speed at the end of the ground roll (m/s).
    pub rotation_speed_mps: f64,
    /// Duration of the rotation: vertical rate ramps from 0 to `climb_rate_mps`.
    pub rotation_s: f64,
    pub climb_rate_mps: f64,
    pub climb_out_s: f64,
    /// Speed at the end of the climb-out (m/s).
    pub climb_out_speed_mps: f64,
}

impl Default for TakeOff {
    /// A medium jet: 35 s roll to 75 m/s (about 1.3 km), 4 s rotation, 120 s climb-out at 12 m/s to 130 m/s.
    fn default() -> Self {
        TakeOff {
            ground_roll_s: 35.0,
            rotation_speed_mps: 75.0,
            rotation_s: 4.0,
            climb_rate_mps: 12.0,
            climb_out_s: 120.0,
            climb_out_speed_mps: 130.0,
        }
    }
}

/// Landing: straight approach on a glide slope at constant speed, flare (descent rate ramping to 0 while slowing
/// to touchdown speed), roll-out on the runway decelerating.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    pub approach_s: f64,
    pub approach_speed_mps: f64,
    /// Glide slope angle (rad); the approach descent rate is `approach_speed * tan(glide_slope)`.
    pub glide_slope_rad: f64,
    pub flare_s: f64,
    pub touchdown_speed_mps: f64,
    pub rollout_s: f64,
    pub rollout_end_speed_mps: f64,
}

impl Default for Landing {
    /// 180 s approach at 70 m/s on a 3 degree slope (descent 3.67 m/s, from about 680 m), 6 s flare to 65 m/s,
    /// 30 s roll-out to 10 m/s.
    fn default() -> Self {
        Landing {
            approach_s: 180.0,
            approach_speed_mps: 70.0,
            glide_slope_rad: 3.0 * PI / 180.0,
            flare_s: 6.0,
            touchdown_speed_mps: 65.0,
            rollout_s: 30.0,
            rollout_end_speed_mps: 10.0,
        }
    }
}

/// One segment with its start state, ready for closed-form evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Leg {
    start_time_s: f64,
    duration_s: f64,
    /// Horizontal frame at the start point, at the start height.
    frame: LocalFrame,
    heading_rad: f64,
    speed_mps: f64,
    acceleration_mps2: f64,
    turn_rate_rad_s: f64,
    height_m: f64,
    vertical_rate_mps: f64,
    vertical_acceleration_mps2: f64,
}

impl Leg {
    /// Offset (east, north) in the leg's tangent plane, heading there, speed, height and vertical rate at `tau`
    /// seconds into the leg.
    fn kinematics(&self, tau: f64) -> (f64, f64, f64, f64, f64, f64) {
        let half_turn = 0.5 * self.turn_rate_rad_s * tau;
        // The chord from the start, along the mean heading: length v tau sinc(omega tau / 2) for a turn (exact,
        // and stable as omega -> 0), s(tau) for a straight leg.
        let chord = if self.turn_rate_rad_s == 0.0 {
            self.speed_mps * tau + 0.5 * self.acceleration_mps2 * tau * tau
        } else {
            self.speed_mps * tau * sinc(half_turn)
        };
        let mean_heading = self.heading_rad + half_turn;
        let east = chord * sin(mean_heading);
        let north = chord * cos(mean_heading);
        let heading = self.heading_rad + 2.0 * half_turn;
        let speed = self.speed_mps + self.acceleration_mps2 * tau;
        let height = self.height_m + self.vertical_rate_mps * tau + 0.5 * self.vertical_acceleration_mps2 * tau * tau;
        let vertical_rate = self.vertical_rate_mps + self.vertical_acceleration_mps2 * tau;
        (east, north, heading, speed, height, vertical_rate)
    }

    fn geodetic(&self, east: f64, north: f64, height: f64) -> Geodetic {
        let mut position = Geodetic::from_ecef(&self.frame.ecef_from_enu(&Vector3::new(east, north, 0.0)));
        position.height_m = height;
        position
    }

    fn position_ecef(&self, tau: f64) -> Vector3<f64> {
        let (east, north, _, _, height, _) = self.kinematics(tau);
        self.geodetic(east, north, height).to_ecef()
    }

    fn state(&self, tau: f64) -> FlightState {
        let (east, north, heading, speed, height, vertical_rate) = self.kinematics(tau);
        let position = self.geodetic(east, north, height);
        // The heading direction of the leg's plane, seen in the horizontal plane at the point reached.
        let direction_ecef = self.frame.ecef_to_enu().transpose() * Vector3::new(sin(heading), cos(heading), 0.0);
        let local = LocalFrame::at(Geodetic {
            height_m: 0.0,
            ..position
        });
        let direction = local.ecef_to_enu() * direction_ecef;
        FlightState {
            time_s: self.start_time_s + tau,
            position,
            heading_rad: crate::math::wrap_two_pi(atan2(direction.x, direction.y)),
            speed_mps: speed,
            vertical_rate_mps: vertical_rate,
        }
    }
}

fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        sin(x) / x
    }
}

/// One aircraft's flight: a start state and up to `S` segments. Before its start and after its end the aircraft is
/// not in the air (no plots); [`Flight::position_ecef`] holds the start or end position there.
#[derive(Clone, Debug, PartialEq)]
pub struct Flight<const S: usize> {
    start: FlightState,
    end: FlightState,
    legs: heapless::Vec<Leg, S>,
    /// 24-bit Mode S address, or `None` for an aircraft that only replies with a Mode 3/A code.
    pub mode_s_address: Option<u32>,
    /// Mode 3/A code (its four octal digits as a number, e.g. `0o7000`), if the aircraft squawks one.
    pub mode3a: Option<u16>,
    /// Whether the transponder reports Mode C (pressure altitude); radars report it only if they also do.
    pub mode_c: bool,
}

impl<const S: usize> Flight<S> {
    /// A flight that starts in `start` and has no segments yet. It gets Mode C and no identity codes.
    pub fn new(start: FlightState) -> Self {
        Flight {
            start,
            end: start,
            legs: heapless::Vec::new(),
            mode_s_address: None,
            mode3a: None,
            mode_c: true,
        }
    }

    /// Set the Mode S address and Mode 3/A code.
    pub fn with_identity(mut self, mode_s_address: Option<u32>, mode3a: Option<u16>) -> Self {
        self.mode_s_address = mode_s_address;
        self.mode3a = mode3a;
        self
    }

    /// Append a segment that starts where the flight now ends.
    pub fn segment(&mut self, segment: Segment) -> Result<&mut Self, SimError> {
        let from = self.end;
        let finite = segment.duration_s.is_finite() && segment.end_speed_mps.is_finite();
        if !finite || segment.duration_s <= 0.0 || segment.end_speed_mps < 0.0 {
            return Err(SimError::InvalidSegment);
        }
        let turn_rate_rad_s = match segment.turn {
            Turn::Straight => 0.0,
            Turn::Rate(rate) => rate,
            Turn::Bank(bank) if bank.abs() < 85f64.to_radians() && from.speed_mps > 0.0 => {
                STANDARD_GRAVITY_MPS2 * libm::tan(bank) / from.speed_mps
            }
            Turn::Bank(_) => return Err(SimError::InvalidSegment),
        };
        if !turn_rate_rad_s.is_finite()
            || (turn_rate_rad_s != 0.0 && (segment.end_speed_mps != from.speed_mps || from.speed_mps <= 0.0))
        {
            return Err(SimError::InvalidSegment);
        }
        let (vertical_rate_mps, end_vertical_rate) = match segment.vertical {
            Vertical::Rate(rate) => (rate, rate),
            Vertical::RampTo(rate) => (from.vertical_rate_mps, rate),
        };
        if !vertical_rate_mps.is_finite() || !end_vertical_rate.is_finite() {
            return Err(SimError::InvalidSegment);
        }
        let leg = Leg {
            start_time_s: from.time_s,
            duration_s: segment.duration_s,
            frame: LocalFrame::at(from.position),
            heading_rad: from.heading_rad,
            speed_mps: from.speed_mps,
            acceleration_mps2: (segment.end_speed_mps - from.speed_mps) / segment.duration_s,
            turn_rate_rad_s,
            height_m: from.position.height_m,
            vertical_rate_mps,
            vertical_acceleration_mps2: (end_vertical_rate - vertical_rate_mps) / segment.duration_s,
        };
        self.legs.push(leg).map_err(|_| SimError::TooManySegments)?;
        let mut end = leg.state(segment.duration_s);
        // Speed and time exactly as commanded, free of rounding in the closed form.
        end.speed_mps = segment.end_speed_mps;
        end.vertical_rate_mps = end_vertical_rate;
        self.end = end;
        Ok(self)
    }

    /// Straight and level at constant speed.
    pub fn straight(&mut self, duration_s: f64) -> Result<&mut Self, SimError> {
        let end_speed_mps = self.end.speed_mps;
        self.segment(Segment {
            duration_s,
            end_speed_mps,
            turn: Turn::Straight,
            vertical: Vertical::Rate(0.0),
        })
    }

    /// Straight and level, speed changing linearly to `end_speed_mps`.
    pub fn accelerate(&mut self, duration_s: f64, end_speed_mps: f64) -> Result<&mut Self, SimError> {
        self.segment(Segment {
            duration_s,
            end_speed_mps,
            turn: Turn::Straight,
            vertical: Vertical::Rate(0.0),
        })
    }

    /// Straight at constant speed with a constant vertical rate (negative descends).
    pub fn climb(&mut self, duration_s: f64, vertical_rate_mps: f64) -> Result<&mut Self, SimError> {
        let end_speed_mps = self.end.speed_mps;
        let vertical = Vertical::Rate(vertical_rate_mps);
        self.segment(Segment {
            duration_s,
            end_speed_mps,
            turn: Turn::Straight,
            vertical,
        })
    }

    /// A level coordinated turn through `angle_rad` (positive right) at `rate_rad_s` (its magnitude is used).
    pub fn turn(&mut self, angle_rad: f64, rate_rad_s: f64) -> Result<&mut Self, SimError> {
        let rate = rate_rad_s.abs();
        if rate == 0.0 {
            return Err(SimError::InvalidSegment);
        }
        let end_speed_mps = self.end.speed_mps;
        let turn = Turn::Rate(libm::copysign(rate, angle_rad));
        self.segment(Segment {
            duration_s: angle_rad.abs() / rate,
            end_speed_mps,
            turn,
            vertical: Vertical::Rate(0.0),
        })
    }

    /// A level coordinated turn through `angle_rad` (positive right) at bank angle `bank_rad` (magnitude used).
    pub fn turn_bank(&mut self, angle_rad: f64, bank_rad: f64) -> Result<&mut Self, SimError> {
        if self.end.speed_mps <= 0.0 {
            return Err(SimError::InvalidSegment);
        }
        let rate = STANDARD_GRAVITY_MPS2 * libm::tan(bank_rad.abs()) / self.end.speed_mps;
        self.turn(angle_rad, rate)
    }

    /// A take-off from `runway` (the brake-release point, at runway height above the ellipsoid) on `heading_rad`,
    /// releasing brakes at `time_s`: three segments.
    pub fn takeoff(runway: Geodetic, heading_rad: f64, time_s: f64, takeoff: &TakeOff) -> Result<Self, SimError> {
        let start = FlightState {
            time_s,
            position: runway,
            heading_rad,
            speed_mps: 0.0,
            vertical_rate_mps: 0.0,
        };
        let mut flight = Flight::new(start);
        flight
            .accelerate(takeoff.ground_roll_s, takeoff.rotation_speed_mps)?
            .segment(Segment {
                duration_s: takeoff.rotation_s,
                end_speed_mps: takeoff.rotation_speed_mps,
                turn: Turn::Straight,
                vertical: Vertical::RampTo(takeoff.climb_rate_mps),
            })?
            .segment(Segment {
                duration_s: takeoff.climb_out_s,
                end_speed_mps: takeoff.climb_out_speed_mps,
                turn: Turn::Straight,
                vertical: Vertical::Rate(takeoff.climb_rate_mps),
            })?;
        Ok(flight)
    }

    /// A landing that touches down at `touchdown` (at runway height) on `heading_rad` at `touchdown_time_s`: the
    /// flight starts on the approach, `approach_s + flare_s` earlier, at the height the glide slope and the flare
    /// descend from, so the wheels meet the runway height exactly; three segments. The approach start is placed
    /// back along the runway heading in the runway's tangent plane, so the touchdown point lies within metres of
    /// `touchdown` horizontally.
    pub fn landing(
        touchdown: Geodetic,
        heading_rad: f64,
        touchdown_time_s: f64,
        landing: &Landing,
    ) -> Result<Self, SimError> {
        let descent_rate = landing.approach_speed_mps * libm::tan(landing.glide_slope_rad);
        let height_loss = descent_rate * landing.approach_s + 0.5 * descent_rate * landing.flare_s;
        let distance = landing.approach_speed_mps * landing.approach_s
            + 0.5 * (landing.approach_speed_mps + landing.touchdown_speed_mps) * landing.flare_s;
        let runway_frame = LocalFrame::at(Geodetic {
            height_m: 0.0,
            ..touchdown
        });
        let back = Vector3::new(-distance * sin(heading_rad), -distance * cos(heading_rad), 0.0);
        let mut position = runway_frame.geodetic_from_enu(&back);
        position.height_m = touchdown.height_m + height_loss;
        let towards = LocalFrame::at(Geodetic {
            height_m: 0.0,
            ..position
        })
        .enu_from_geodetic(&Geodetic {
            height_m: 0.0,
            ..touchdown
        });
        let start = FlightState {
            time_s: touchdown_time_s - landing.approach_s - landing.flare_s,
            position,
            heading_rad: crate::math::wrap_two_pi(atan2(towards.x, towards.y)),
            speed_mps: landing.approach_speed_mps,
            vertical_rate_mps: -descent_rate,
        };
        let mut flight = Flight::new(start);
        flight
            .climb(landing.approach_s, -descent_rate)?
            .segment(Segment {
                duration_s: landing.flare_s,
                end_speed_mps: landing.touchdown_speed_mps,
                turn: Turn::Straight,
                vertical: Vertical::RampTo(0.0),
            })?
            .accelerate(landing.rollout_s, landing.rollout_end_speed_mps)?;
        Ok(flight)
    }

    /// The state the flight starts in.
    pub fn start(&self) -> &FlightState {
        &self.start
    }

    /// The state at the end of the last segment.
    pub fn end(&self) -> &FlightState {
        &self.end
    }

    pub fn start_s(&self) -> f64 {
        self.start.time_s
    }

    pub fn end_s(&self) -> f64 {
        self.end.time_s
    }

    /// Whether the aircraft is flying (between start and end) at `time_s`.
    pub fn is_active(&self, time_s: f64) -> bool {
        time_s >= self.start.time_s && time_s <= self.end.time_s
    }

    fn leg_at(&self, time_s: f64) -> Option<(&Leg, f64)> {
        let leg = self
            .legs
            .iter()
            .rev()
            .find(|leg| leg.start_time_s <= time_s)
            .or(self.legs.first())?;
        Some((leg, (time_s - leg.start_time_s).clamp(0.0, leg.duration_s)))
    }

    /// The true position (ECEF, m) at `time_s` (seconds of day), held at the start or end outside the flight.
    pub fn position_ecef(&self, time_s: f64) -> Vector3<f64> {
        match self.leg_at(time_s) {
            Some((leg, tau)) => leg.position_ecef(tau),
            None => self.start.position.to_ecef(),
        }
    }

    /// The true state at `time_s`, held at the start or end outside the flight (with the time asked for).
    pub fn state(&self, time_s: f64) -> FlightState {
        let mut state = match self.leg_at(time_s) {
            Some((leg, tau)) => leg.state(tau),
            None => self.start,
        };
        state.time_s = time_s;
        state
    }
}
