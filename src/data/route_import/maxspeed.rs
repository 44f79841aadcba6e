//! The OpenStreetMap `maxspeed` tag in its real syntax.
//!
//! Forms read (after trimming, case-insensitive unit words):
//! * a number, km/h: `"50"`, `"50.5"`; a JSON number counts the same;
//! * a number and a unit: `"50 km/h"`, `"50 kmh"`, `"50 kph"`, `"30 mph"`, `"30mph"`, `"10 knots"`
//!   (v [m/s] = v_kmh / 3.6, 0.44704 · v_mph, 0.514444 · v_knots);
//! * several values separated by `;` (`"50;30"`, lanes or times of day): the lowest one, so the
//!   plan never exceeds any of them;
//! * `"none"`: no legal limit (German Autobahn) → [`MaxSpeed::Unlimited`];
//! * anything else (`"signals"`, `"variable"`, `"walk"`, zone codes like `"DE:urban"`, a number
//!   ≤ 0 or above 400 km/h, an empty string) → [`MaxSpeed::Unknown`]: the caller uses its default
//!   limit and warns. Zone codes are not translated: their values differ between countries and
//!   change with legislation.

/// A parsed `maxspeed` value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MaxSpeed {
    /// A limit [m/s].
    Limit(f64),
    /// `none`: no legal limit.
    Unlimited,
    /// Not a speed (signals, variable, zone codes, garbage).
    Unknown,
}

/// Largest limit accepted [km/h]; anything above is a typing error.
const MAX_KMH: f64 = 400.0;

/// Parses one `maxspeed` value (see the module documentation).
pub fn parse_maxspeed(text: &str) -> MaxSpeed {
    let t = text.trim();
    if t.contains(';') {
        let mut best: Option<f64> = None;
        let mut unlimited = false;
        for part in t.split(';') {
            match parse_maxspeed(part) {
                MaxSpeed::Limit(v) => best = Some(best.map_or(v, |b: f64| b.min(v))),
                MaxSpeed::Unlimited => unlimited = true,
                MaxSpeed::Unknown => {}
            }
        }
        return match (best, unlimited) {
            (Some(v), _) => MaxSpeed::Limit(v),
            (None, true) => MaxSpeed::Unlimited,
            (None, false) => MaxSpeed::Unknown,
        };
    }
    let lower = t.to_ascii_lowercase();
    if lower == "none" {
        return MaxSpeed::Unlimited;
    }
    let end = lower
        .char_indices()
        .find(|&(_, c)| !(c.is_ascii_digit() || c == '.'))
        .map_or(lower.len(), |(i, _)| i);
    let (num, unit) = (&lower[..end], lower[end..].trim());
    let Ok(v) = num.parse::<f64>() else {
        return MaxSpeed::Unknown;
    };
    let factor = match unit {
        "" | "km/h" | "kmh" | "kph" | "km/hr" => 1.0 / 3.6,
        "mph" => 0.44704,
        "knots" | "knot" | "kn" => 1852.0 / 3600.0,
        _ => return MaxSpeed::Unknown,
    };
    if !(v > 0.0 && v * factor * 3.6 <= MAX_KMH) {
        return MaxSpeed::Unknown;
    }
    MaxSpeed::Limit(v * factor)
}

/// A JSON `maxspeed` value: a string as above, or a number [km/h].
pub fn maxspeed_from_json(v: &serde_json::Value) -> MaxSpeed {
    match v {
        serde_json::Value::String(s) => parse_maxspeed(s),
        serde_json::Value::Number(n) => n
            .as_f64()
            .map_or(MaxSpeed::Unknown, |k| parse_maxspeed(&k.to_string())),
        _ => MaxSpeed::Unknown,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kmh(v: MaxSpeed) -> f64 {
        match v {
            MaxSpeed::Limit(x) => x * 3.6,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn every_form_of_the_tag() {
        assert!((kmh(parse_maxspeed("50")) - 50.0).abs() < 1e-12);
        assert!((kmh(parse_maxspeed(" 50 km/h ")) - 50.0).abs() < 1e-12);
        assert!((kmh(parse_maxspeed("70kmh")) - 70.0).abs() < 1e-12);
        assert!((parse_maxspeed("30 mph") == MaxSpeed::Limit(30.0 * 0.44704)));
        assert!((parse_maxspeed("30mph") == MaxSpeed::Limit(30.0 * 0.44704)));
        assert!((kmh(parse_maxspeed("10 knots")) - 18.52).abs() < 1e-9);
        assert!((kmh(parse_maxspeed("50;30")) - 30.0).abs() < 1e-12);
        assert_eq!(parse_maxspeed("none"), MaxSpeed::Unlimited);
        assert_eq!(parse_maxspeed("None"), MaxSpeed::Unlimited);
        for bad in [
            "signals",
            "variable",
            "walk",
            "DE:urban",
            "",
            "0",
            "-5",
            "1e9",
            "50 furlongs",
        ] {
            assert_eq!(parse_maxspeed(bad), MaxSpeed::Unknown, "{bad}");
        }
        assert!((kmh(maxspeed_from_json(&serde_json::json!(80))) - 80.0).abs() < 1e-12);
        assert_eq!(
            maxspeed_from_json(&serde_json::json!(null)),
            MaxSpeed::Unknown
        );
    }
}
