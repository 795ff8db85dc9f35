//! Floating-point functions for a `no_std` crate: `core` has no `sin`/`sqrt` for `f64`, so they route to libm.

pub(crate) use libm::{atan2, cbrt, cos, sin, sqrt};

/// The angle brought into (-pi, pi], so that differences of azimuths wrap correctly through north.
#[inline(always)]
pub fn wrap_pi(angle_rad: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    // Differences of azimuths are within a turn of the interval: one addition there, the same result as the
    // general form below (which would add the same multiple of two pi), without its software floor. An azimuth
    // in (-pi, pi] less one in [0, 2 pi) falls below the interval as often as in it.
    if angle_rad > -core::f64::consts::PI && angle_rad <= core::f64::consts::PI {
        return angle_rad;
    }
    if angle_rad > core::f64::consts::PI && angle_rad <= 3.0 * core::f64::consts::PI {
        return angle_rad - two_pi;
    }
    if angle_rad > -3.0 * core::f64::consts::PI && angle_rad <= -core::f64::consts::PI {
        return angle_rad + two_pi;
    }
    let wrapped = angle_rad - two_pi * libm::floor((angle_rad + core::f64::consts::PI) / two_pi);
    // floor() puts exactly +pi at -pi; the half-open interval we promise is (-pi, pi].
    if wrapped <= -core::f64::consts::PI {
        wrapped + two_pi
    } else {
        wrapped
    }
}

/// The angle brought into [0, 2 pi), the range of an azimuth.
pub fn wrap_two_pi(angle_rad: f64) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let wrapped = angle_rad - two_pi * libm::floor(angle_rad / two_pi);
    if wrapped >= two_pi {
        0.0
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn wrap_pi_through_north() {
        let d = wrap_pi(0.1f64.to_radians() - 359.9f64.to_radians());
        assert!((d - 0.2f64.to_radians()).abs() < 1e-12);
        assert!((wrap_pi(PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-15);
        assert!((wrap_pi(3.0 * PI + 0.5) - (-PI + 0.5)).abs() < 1e-12);
    }

    #[test]
    #[cfg(feature = "sim")]
    fn wrap_two_pi_range() {
        assert!((wrap_two_pi(-0.25) - (2.0 * PI - 0.25)).abs() < 1e-12);
        assert!((wrap_two_pi(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
        assert_eq!(wrap_two_pi(0.0), 0.0);
    }
}
