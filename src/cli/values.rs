//! The value parsers of the command line's flags (one home: every command that takes `--steps`,
//! `--max-rows`, `--seed`, a reference's bits or a tolerance parses it here), each with the
//! message that says why a value is refused.

/// A whole number from text, for the messages of the value parsers below: the number, or
/// why it is none (negative, fractional, not a number, out of range).
fn whole(s: &str, max: u64) -> Result<u64, &'static str> {
    let t = s.trim();
    if t.starts_with('-') && t[1..].bytes().all(|b| b.is_ascii_digit()) && t.len() > 1 {
        return Err("it is negative");
    }
    let unsigned = t.strip_prefix('+').unwrap_or(t);
    let digits = !unsigned.is_empty() && unsigned.bytes().all(|b| b.is_ascii_digit());
    match t.parse::<u64>() {
        Ok(n) if n <= max => Ok(n),
        // Digits only, beyond the range (also beyond u64): out of range, not fractional.
        Ok(_) => Err("it is out of range"),
        Err(_) if digits => Err("it is out of range"),
        Err(_) if t.parse::<f64>().is_ok() => Err("it is not a whole number"),
        Err(_) => Err("it is not a number"),
    }
}

/// `--steps K`: a whole number (validation says why 0 and 1 do not walk).
pub(super) fn steps(s: &str) -> Result<u32, String> {
    whole(s, u64::from(u32::MAX))
        .map(|n| n as u32)
        .map_err(|why| {
            format!(
                "{why}: the number of steps is a whole number from 2 to {}",
                u32::MAX
            )
        })
}

/// `simulate --seed N`: any whole number from 0 to 2^64 − 1.
pub(super) fn seed(s: &str) -> Result<u64, String> {
    whole(s, u64::MAX).map_err(|why| {
        format!(
            "{why}: the noise seed is a whole number from 0 to {}",
            u64::MAX
        )
    })
}

/// `--max-rows ROWS`: a whole number of rows, at least 1.
pub(super) fn max_rows(s: &str) -> Result<u64, String> {
    match whole(s, u64::MAX) {
        Ok(0) => Err("the row limit must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(why) => Err(format!(
            "{why}: the row limit is a whole number of rows, at least 1"
        )),
    }
}

/// `drift --precision BITS`: the MPFR reference's bits (f64 is what drift measures).
pub(super) fn reference_bits(s: &str) -> Result<u32, String> {
    use crate::reference::{MAX_PRECISION, MIN_PRECISION};
    match whole(s, u64::from(u32::MAX)) {
        Ok(b) if (u64::from(MIN_PRECISION)..=u64::from(MAX_PRECISION)).contains(&b) => Ok(b as u32),
        _ => Err(crate::analysis::drift::reference_bits_rule()),
    }
}

/// `compare --tol REL`: a finite non-negative number.
pub(super) fn tolerance(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(crate::analysis::TOLERANCE_RULE.into()),
    }
}

/// `sweep --every N`: a whole number of points, at least 1.
pub(super) fn every(s: &str) -> Result<u64, String> {
    match whole(s, u64::MAX) {
        Ok(0) => Err("every Nth point needs N at least 1".into()),
        Ok(n) => Ok(n),
        Err(why) => Err(format!("{why}: N is a whole number of points, at least 1")),
    }
}

/// `sweep --tau-max NM`: a finite positive torque.
pub(super) fn tau_max(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 => Ok(t),
        _ => Err("the torque limit is a positive number of N·m".into()),
    }
}
