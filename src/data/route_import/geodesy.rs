//! Distances on the WGS84 ellipsoid between nearby points.
//!
//! For two points (φ₁, λ₁), (φ₂, λ₂) [rad] the distance [m] is taken on the plane tangent to
//! the ellipsoid at the mean latitude φ̄ = (φ₁ + φ₂)/2:
//!
//! d = √((M(φ̄) Δφ)² + (N(φ̄) cos φ̄ Δλ)²),
//!
//! with the meridional radius of curvature M = a(1 − e²)/(1 − e² sin²φ̄)^{3/2}, the prime-vertical
//! radius N = a/√(1 − e² sin²φ̄), a = 6 378 137 m, f = 1/298.257223563, e² = f(2 − f), and Δλ
//! wrapped into [−π, π]. This is the first term of the series of the geodesic distance in
//! Δφ, Δλ; what it leaves out grows like d³/R², so it is meant for the legs between consecutive
//! fixes or map nodes (metres to a few kilometres), not for long lines. `tests/route_import.rs`
//! checks it against Karney's geodesics (`geographiclib-rs`): relative error below 2e-6
//! (1.4e-6 measured, 1.3 cm) for legs of 1 m to 10 km at latitudes within ±75°, falling with
//! the square of the leg's length. Failure modes: none for finite input (NaN in, NaN out);
//! near the poles the tangent-plane picture degrades (roads there are rare).

/// WGS84 semi-major axis a [m].
pub const WGS84_A: f64 = 6_378_137.0;
/// WGS84 flattening f.
pub const WGS84_F: f64 = 1.0 / 298.257_223_563;

/// Distance [m] between two points given in degrees (latitude, longitude), see the module
/// documentation for the formula and its error.
pub fn distance(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let e2 = WGS84_F * (2.0 - WGS84_F);
    let (p1, p2) = (lat1.to_radians(), lat2.to_radians());
    let pm = 0.5 * (p1 + p2);
    let s = libm::sin(pm);
    let w2 = 1.0 - e2 * s * s;
    let n = WGS84_A / libm::sqrt(w2);
    let m = n * (1.0 - e2) / w2;
    let mut dl = (lon2 - lon1).to_radians();
    if dl > std::f64::consts::PI {
        dl -= 2.0 * std::f64::consts::PI;
    } else if dl < -std::f64::consts::PI {
        dl += 2.0 * std::f64::consts::PI;
    }
    let (dy, dx) = (m * (p2 - p1), n * libm::cos(pm) * dl);
    libm::sqrt(dy * dy + dx * dx)
}

/// The point at fraction `w` ∈ [0, 1] of the leg from (lat1, lon1) to (lat2, lon2) [deg],
/// linear in latitude and longitude (the leg is short: the difference to the geodesic's point
/// is of the order of the formula's error above). Longitude crosses ±180° the short way.
pub fn interpolate(lat1: f64, lon1: f64, lat2: f64, lon2: f64, w: f64) -> (f64, f64) {
    let mut dl = lon2 - lon1;
    if dl > 180.0 {
        dl -= 360.0;
    } else if dl < -180.0 {
        dl += 360.0;
    }
    let mut lon = lon1 + w * dl;
    if lon > 180.0 {
        lon -= 360.0;
    } else if lon < -180.0 {
        lon += 360.0;
    }
    (lat1 + w * (lat2 - lat1), lon)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_arc_second_of_latitude_and_longitude_at_the_equator() {
        // On the equator N = a and M = a(1 − e²): 1″ of longitude is a·π/648000 = 30.922 m.
        let d = distance(0.0, 0.0, 0.0, 1.0 / 3600.0);
        assert!(
            (d - WGS84_A * std::f64::consts::PI / 648_000.0).abs() < 1e-9,
            "{d}"
        );
        let e2 = WGS84_F * (2.0 - WGS84_F);
        let d = distance(0.0, 0.0, 1.0 / 3600.0, 0.0);
        let m = WGS84_A * (1.0 - e2) * std::f64::consts::PI / 648_000.0;
        assert!((d - m).abs() < 1e-6, "{d} vs {m}");
    }

    #[test]
    fn the_antimeridian_is_crossed_the_short_way() {
        let d = distance(10.0, 179.9999, 10.0, -179.9999);
        assert!(d > 20.0 && d < 23.0, "{d}");
        let (lat, lon) = interpolate(10.0, 179.9999, 10.0, -179.9999, 0.75);
        assert!(
            (lat - 10.0).abs() < 1e-12 && (lon + 179.99995).abs() < 1e-9,
            "{lon}"
        );
    }
}
