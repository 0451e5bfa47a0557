//! Physical ranges of lengths, positions and speeds. A robot cell is metres across and
//! moves at metres per second; a size of 1e200 m is a typo, and the collision library
//! (parry) panics on such magnitudes (`epa3.rs: index out of bounds` at about 1e200 m),
//! so every size, position and speed a scenario gives is checked against these bounds
//! before anything is built. The bounds are wide enough for any cell (a micrometre to a
//! kilometre) and narrow enough that products of them (k · δ, c · v) stay far from
//! overflow. Values are shown in Rust's shortest form (`1e200`, not 201 digits).

/// Smallest length (m) of a shape's size, a radius, a contact ramp.
pub const MIN_LENGTH_M: f64 = 1e-6;
/// Largest length (m) of a shape's size, a radius, a contact ramp.
pub const MAX_LENGTH_M: f64 = 1e3;
/// Largest |entry| (m) of a position in the world or in a frame, and of an offset.
pub const MAX_POSITION_M: f64 = 1e3;
/// Largest speed (m/s): a keyframe segment's, a slip velocity, the live offset speed.
pub const MAX_SPEED_M_S: f64 = 1e3;
/// Range of a mesh's scale factor along each axis (dimensionless): micrometres to
/// kilometres from a mesh in metres.
pub const MIN_SCALE: f64 = 1e-6;
pub const MAX_SCALE: f64 = 1e3;

/// `v` is finite and within [`lo`, `hi`] (in `unit`); else the problem.
fn between(v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), String> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(format!(
            "is {v:?} {unit}, must be from {lo:e} to {hi:e} {unit}"
        ))
    }
}

/// `v` is a length within [`MIN_LENGTH_M`, `MAX_LENGTH_M`]; else the problem.
pub fn length(v: f64) -> Result<(), String> {
    between(v, MIN_LENGTH_M, MAX_LENGTH_M, "m")
}

/// Every entry of `v` a length in range; else the problem, naming the entry.
pub fn lengths(v: &[f64]) -> Result<(), String> {
    each(v, length)
}

/// `v` is a position coordinate (m) within ±[`MAX_POSITION_M`].
pub fn coordinate(v: f64) -> Result<(), String> {
    if v.is_finite() && v.abs() <= MAX_POSITION_M {
        Ok(())
    } else {
        Err(format!(
            "is {v:?} m, must be finite and within ±{MAX_POSITION_M:e} m"
        ))
    }
}

/// Every entry of a position (m) within ±[`MAX_POSITION_M`]; else the problem.
pub fn position(v: &[f64]) -> Result<(), String> {
    each(v, coordinate)
}

/// Range of a body part's or an object's mass (kg): a fingertip's gram to a heavy cart.
pub const MIN_MASS_KG: f64 = 1e-3;
pub const MAX_MASS_KG: f64 = 1e4;

/// `v` is a mass (kg) within [`MIN_MASS_KG`, `MAX_MASS_KG`]; else the problem.
pub fn mass(v: f64) -> Result<(), String> {
    between(v, MIN_MASS_KG, MAX_MASS_KG, "kg")
}

/// `v` is a speed (m/s) above 0 and at most [`MAX_SPEED_M_S`].
pub fn speed(v: f64) -> Result<(), String> {
    if v.is_finite() && v > 0.0 && v <= MAX_SPEED_M_S {
        Ok(())
    } else {
        Err(format!(
            "is {v:?} m/s, must be positive and at most {MAX_SPEED_M_S:e} m/s"
        ))
    }
}

/// The speed of a keyframe segment from `from` to `to` (m, world) in `dt` (s) at most
/// [`MAX_SPEED_M_S`]; a segment of no duration is a jump (no velocity), allowed.
pub fn segment_speed(from: &[f64; 3], to: &[f64; 3], dt: f64) -> Result<(), String> {
    if dt <= 0.0 {
        return Ok(());
    }
    let d = from
        .iter()
        .zip(to)
        .map(|(a, b)| (b - a) * (b - a))
        .sum::<f64>()
        .sqrt();
    let v = d / dt;
    if v <= MAX_SPEED_M_S {
        Ok(())
    } else {
        Err(format!(
            "moves {d:?} m in {dt:?} s since the previous pose, {v:.3e} m/s; at most {MAX_SPEED_M_S:e} m/s"
        ))
    }
}

/// Every entry of a scale within [`MIN_SCALE`, `MAX_SCALE`]; else the problem.
pub fn scale(v: &[f64]) -> Result<(), String> {
    each(v, |x| {
        if x.is_finite() && (MIN_SCALE..=MAX_SCALE).contains(&x) {
            Ok(())
        } else {
            Err(format!(
                "is {x:?}, must be from {MIN_SCALE:e} to {MAX_SCALE:e}"
            ))
        }
    })
}

/// A direction (a plane's normal): finite, and long enough that normalising it neither
/// divides by an underflowed zero (entries of 1e-200) nor by an overflowed infinity.
pub fn direction(v: &[f64]) -> Result<(), String> {
    let n2: f64 = v.iter().map(|x| x * x).sum();
    if v.iter().all(|x| x.is_finite()) && n2.is_finite() && n2.sqrt() >= 1e-12 {
        Ok(())
    } else {
        Err("must be a finite non-zero vector (length from 1e-12 to 1e150)".into())
    }
}

/// The entry-wise check of a vector, the problem prefixed with the entry's index (a
/// one-entry vector is checked as the value).
fn each(v: &[f64], check: impl Fn(f64) -> Result<(), String>) -> Result<(), String> {
    for (i, x) in v.iter().enumerate() {
        if let Err(m) = check(*x) {
            return Err(if v.len() > 1 {
                format!("entry {i} {m}")
            } else {
                m
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_inclusive_and_refuse_the_rest() {
        assert!(length(1e-6).is_ok() && length(1e3).is_ok());
        for bad in [0.0, 9.9e-7, 1000.1, 1e200, f64::NAN, f64::INFINITY, -1.0] {
            assert!(length(bad).is_err(), "{bad}");
        }
        assert!(position(&[-1e3, 0.0, 1e3]).is_ok());
        let e = position(&[0.0, 1e200, 0.0]).unwrap_err();
        assert!(e.starts_with("entry 1 is 1e200 m"), "{e}");
        assert!(speed(1e3).is_ok() && speed(1e3 + 1.0).is_err() && speed(0.0).is_err());
        assert!(direction(&[0.0, 0.0, 1.0]).is_ok());
        // Underflows to a zero norm, overflows to an infinite one.
        assert!(direction(&[1e-200, 0.0, 0.0]).is_err());
        assert!(direction(&[1e200, 0.0, 0.0]).is_err());
        assert!(segment_speed(&[0.0; 3], &[1.0, 0.0, 0.0], 1e-3).is_ok());
        assert!(segment_speed(&[0.0; 3], &[1.0, 0.0, 0.0], 1e-4).is_err());
        assert!(segment_speed(&[0.0; 3], &[1.0, 0.0, 0.0], 0.0).is_ok());
        assert!(scale(&[0.001, 1.0, 1e3]).is_ok() && scale(&[1e4, 1.0, 1.0]).is_err());
    }
}
