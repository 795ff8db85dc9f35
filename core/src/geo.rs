//! Geodesy on the WGS-84 ellipsoid: geodetic coordinates, earth-centred earth-fixed (ECEF) positions, and local
//! east-north-up (ENU) frames at radar sites.
//!
//! Radar zones span 150 km and more, where a flat earth is off by kilometres in height; every conversion here is
//! exact on the ellipsoid (the ECEF to geodetic inverse uses Vermeille's closed form, not an iteration).

use nalgebra::{Matrix3, Vector3};

use crate::math::{atan2, cbrt, cos, sin, sqrt};

/// WGS-84 semi-major axis (m).
pub const SEMI_MAJOR_AXIS_M: f64 = 6_378_137.0;
/// WGS-84 flattening.
pub const FLATTENING: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared, `f (2 - f)`.
pub const ECCENTRICITY_SQUARED: f64 = FLATTENING * (2.0 - FLATTENING);
/// Radius of the sphere used where a spherical earth is close enough (first guesses, local axes): the
/// ellipsoid's mean of its equatorial and polar radii.
pub const SPHERE_RADIUS_M: f64 = SEMI_MAJOR_AXIS_M * (1.0 - FLATTENING / 2.0);

/// A position given by geodetic latitude, longitude and height above the WGS-84 ellipsoid.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Geodetic {
    pub latitude_rad: f64,
    pub longitude_rad: f64,
    pub height_m: f64,
}

impl Geodetic {
    pub fn from_degrees(latitude_deg: f64, longitude_deg: f64, height_m: f64) -> Self {
        Geodetic {
            latitude_rad: latitude_deg.to_radians(),
            longitude_rad: longitude_deg.to_radians(),
            height_m,
        }
    }

    pub fn latitude_deg(&self) -> f64 {
        self.latitude_rad.to_degrees()
    }

    pub fn longitude_deg(&self) -> f64 {
        self.longitude_rad.to_degrees()
    }

    /// The ECEF position (m).
    pub fn to_ecef(&self) -> Vector3<f64> {
        let (sin_lat, cos_lat) = (sin(self.latitude_rad), cos(self.latitude_rad));
        let (sin_lon, cos_lon) = (sin(self.longitude_rad), cos(self.longitude_rad));
        let prime_vertical_radius = SEMI_MAJOR_AXIS_M / sqrt(1.0 - ECCENTRICITY_SQUARED * sin_lat * sin_lat);
        let horizontal = (prime_vertical_radius + self.height_m) * cos_lat;
        Vector3::new(
            horizontal * cos_lon,
            horizontal * sin_lon,
            (prime_vertical_radius * (1.0 - ECCENTRICITY_SQUARED) + self.height_m) * sin_lat,
        )
    }

    /// The geodetic coordinates of an ECEF position, by Vermeille's closed form (J. Geodesy 76, 2002), exact for
    /// any point farther than about 43 km from the earth's centre.
    pub fn from_ecef(position: &Vector3<f64>) -> Self {
        let foot = Vermeille::new(position);
        Geodetic {
            latitude_rad: 2.0 * atan2(position.z, foot.d + foot.d_z),
            longitude_rad: atan2(position.y, position.x),
            height_m: foot.height_m(),
        }
    }

    /// Height above the ellipsoid of an ECEF position and the ellipsoid normal through it (the gradient of that
    /// height), for points within a few tens of km of the surface (aircraft), without a trigonometric call: the
    /// estimator's height residual needs both for every Mode C plot, and this is its hot path.
    ///
    /// Bowring's method (Survey Review 23, 1976): from the parametric latitude `beta`,
    /// `tan(lat) = (z + e'^2 b sin^3 beta) / (p - e^2 a cos^3 beta)`, then `tan(beta) = (1 - f) tan(lat)`. One step
    /// is good to about 0.1 mm at aircraft heights; [`BOWRING_STEPS`] steps are exact to rounding there. Within
    /// 1 m of the polar axis it falls back to the closed form.
    pub fn height_and_up_from_ecef(position: &Vector3<f64>) -> (f64, Vector3<f64>) {
        let (x, y, z) = (position.x, position.y, position.z);
        let horizontal = sqrt(x * x + y * y);
        if horizontal < 1.0 {
            let geodetic = Geodetic::from_ecef(position);
            return (geodetic.height_m, geodetic.up());
        }
        let e2 = ECCENTRICITY_SQUARED;
        let semi_minor = SEMI_MAJOR_AXIS_M * (1.0 - FLATTENING);
        let second_eccentricity_squared = e2 / (1.0 - e2);
        let mut tan_beta = z / (horizontal * (1.0 - FLATTENING));
        let mut tan_lat = 0.0;
        for _ in 0..BOWRING_STEPS {
            let cos_beta = 1.0 / sqrt(1.0 + tan_beta * tan_beta);
            let sin_beta = tan_beta * cos_beta;
            tan_lat = (z + second_eccentricity_squared * semi_minor * sin_beta * sin_beta * sin_beta)
                / (horizontal - e2 * SEMI_MAJOR_AXIS_M * cos_beta * cos_beta * cos_beta);
            tan_beta = (1.0 - FLATTENING) * tan_lat;
        }
        let cos_lat = 1.0 / sqrt(1.0 + tan_lat * tan_lat);
        let sin_lat = tan_lat * cos_lat;
        // h = p cos(lat) + z sin(lat) - a sqrt(1 - e^2 sin^2(lat)): well conditioned at every latitude.
        let height = horizontal * cos_lat + z * sin_lat - SEMI_MAJOR_AXIS_M * sqrt(1.0 - e2 * sin_lat * sin_lat);
        let up = Vector3::new(cos_lat * x / horizontal, cos_lat * y / horizontal, sin_lat);
        (height, up)
    }

    /// The unit normal of the ellipsoid here (local "up"), which is also the gradient of geodetic height with
    /// respect to the ECEF position.
    pub fn up(&self) -> Vector3<f64> {
        let cos_lat = cos(self.latitude_rad);
        Vector3::new(
            cos_lat * cos(self.longitude_rad),
            cos_lat * sin(self.longitude_rad),
            sin(self.latitude_rad),
        )
    }
}

/// Bowring steps of [`Geodetic::height_and_up_from_ecef`].
pub const BOWRING_STEPS: usize = 2;

/// The intermediate quantities of Vermeille's closed-form inverse.
struct Vermeille {
    k: f64,
    /// Vermeille's D: `latitude = atan2(z, d)`.
    d: f64,
    d_z: f64,
}

impl Vermeille {
    fn new(position: &Vector3<f64>) -> Self {
        let (x, y, z) = (position.x, position.y, position.z);
        let a2 = SEMI_MAJOR_AXIS_M * SEMI_MAJOR_AXIS_M;
        let e2 = ECCENTRICITY_SQUARED;
        let e4 = e2 * e2;
        let horizontal = sqrt(x * x + y * y);
        let p = (x * x + y * y) / a2;
        let q = (1.0 - e2) * z * z / a2;
        let r = (p + q - e4) / 6.0;
        let s = e4 * p * q / (4.0 * r * r * r);
        let t = cbrt(1.0 + s + sqrt(s * (2.0 + s)));
        let u = r * (1.0 + t + 1.0 / t);
        let v = sqrt(u * u + e4 * q);
        let w = e2 * (u + v - q) / (2.0 * v);
        let k = sqrt(u + v + w * w) - w;
        let d = k * horizontal / (k + e2);
        Vermeille {
            k,
            d,
            d_z: sqrt(d * d + z * z),
        }
    }

    fn height_m(&self) -> f64 {
        (self.k + ECCENTRICITY_SQUARED - 1.0) / self.k * self.d_z
    }
}

/// A local east-north-up frame: origin at a point, axes along the ellipsoid's east, north and normal there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalFrame {
    origin: Geodetic,
    origin_ecef: Vector3<f64>,
    /// Rows are the east, north and up unit vectors in ECEF.
    ecef_to_enu: Matrix3<f64>,
}

impl LocalFrame {
    pub fn at(origin: Geodetic) -> Self {
        let (sin_lat, cos_lat) = (sin(origin.latitude_rad), cos(origin.latitude_rad));
        let (sin_lon, cos_lon) = (sin(origin.longitude_rad), cos(origin.longitude_rad));
        #[rustfmt::skip]
        let ecef_to_enu = Matrix3::new(
            -sin_lon,           cos_lon,           0.0,
            -sin_lat * cos_lon, -sin_lat * sin_lon, cos_lat,
            cos_lat * cos_lon,  cos_lat * sin_lon,  sin_lat,
        );
        LocalFrame {
            origin,
            origin_ecef: origin.to_ecef(),
            ecef_to_enu,
        }
    }

    pub fn origin(&self) -> &Geodetic {
        &self.origin
    }

    pub fn origin_ecef(&self) -> &Vector3<f64> {
        &self.origin_ecef
    }

    /// The rotation taking ECEF directions to this frame's ENU directions.
    pub fn ecef_to_enu(&self) -> &Matrix3<f64> {
        &self.ecef_to_enu
    }

    pub fn enu_from_ecef(&self, position: &Vector3<f64>) -> Vector3<f64> {
        self.ecef_to_enu * (position - self.origin_ecef)
    }

    pub fn ecef_from_enu(&self, enu: &Vector3<f64>) -> Vector3<f64> {
        self.ecef_to_enu.transpose() * enu + self.origin_ecef
    }

    pub fn enu_from_geodetic(&self, position: &Geodetic) -> Vector3<f64> {
        self.enu_from_ecef(&position.to_ecef())
    }

    pub fn geodetic_from_enu(&self, enu: &Vector3<f64>) -> Geodetic {
        Geodetic::from_ecef(&self.ecef_from_enu(enu))
    }

    /// The rigid transform from this frame's ENU coordinates to `other`'s: `other_enu = rotation * enu + offset`.
    pub fn transform_to(&self, other: &LocalFrame) -> (Matrix3<f64>, Vector3<f64>) {
        let rotation = other.ecef_to_enu * self.ecef_to_enu.transpose();
        let offset = other.ecef_to_enu * (self.origin_ecef - other.origin_ecef);
        (rotation, offset)
    }
}
