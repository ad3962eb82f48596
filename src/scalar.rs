//! The scalar abstraction: every equation of the crate is written once over [`Real`], and
//! instantiated with `f64` (fast path) and [`crate::reference::Mp`] (MPFR reference path).
//!
//! Parameters never pass through an `f64` on their way into a scalar: they are exact
//! [`Decimal`]s (kept as the text the user wrote), turned into exact rationals, and rounded
//! once, correctly, to the scalar's precision (spec/04-numerics.md §4.2).

use nalgebra::Scalar;
use num_traits::{One, Zero};
use rug::{Integer, Rational};
use std::fmt;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use std::str::FromStr;

/// A real-number type the model, program of motion and inverse dynamics are generic over.
///
/// Only what the equations need: field operations, comparison (for pivoting), `sqrt`, the
/// trigonometric functions of the scalar itself, π of the scalar itself, and exact conversion
/// from rationals. `to_f64` exists for reports only; no equation uses it.
pub trait Real:
    Scalar
    + PartialOrd
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Send
    + Sync
{
    /// The rational `q`, correctly rounded to the working precision.
    fn from_rational(q: &Rational) -> Self;
    /// A small integer, exactly.
    fn from_int(n: i32) -> Self;
    /// π, correctly rounded to the working precision.
    fn pi() -> Self;
    fn sin(&self) -> Self;
    fn cos(&self) -> Self;
    fn sqrt(&self) -> Self;
    fn acos(&self) -> Self;
    /// `self.atan2(x)`: the angle of the point (x, self).
    fn atan2(&self, x: &Self) -> Self;
    fn abs(&self) -> Self;
    /// Machine epsilon of the working precision, 2^(1−p).
    fn epsilon() -> Self;
    /// The working precision p in bits (53 for f64).
    fn bits() -> u32;
    /// Nearest f64, for reports and comparisons only.
    fn to_f64(&self) -> f64;
    /// Text with enough significant digits that nothing is lost in print.
    fn to_text(&self) -> String;
    /// Appends [`Real::to_text`] to `out` (f64 formats in place, without a new string).
    fn push_text(&self, out: &mut String) {
        out.push_str(&self.to_text());
    }

    /// What a new thread must be told to compute in the same arithmetic (the working
    /// precision for MPFR; nothing for f64).
    type Context: Copy + Send + Sync;
    /// The current thread's context.
    fn context() -> Self::Context;
    /// Runs `f` in `ctx` (in a worker thread, before touching any scalar).
    fn in_context<R>(ctx: Self::Context, f: impl FnOnce() -> R) -> R;

    /// `self * self`.
    fn sq(&self) -> Self {
        self.clone() * self.clone()
    }
    /// (sin, cos) of `self`.
    fn sin_cos(&self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// The exact decimal `d` at the working precision.
    fn from_decimal(d: &Decimal) -> Self {
        Self::from_rational(d.rational())
    }
}

impl Real for f64 {
    fn from_rational(q: &Rational) -> Self {
        // One correct rounding (to nearest) from the exact rational; rug's `Rational::to_f64`
        // truncates, so round through a 53-bit MPFR float instead.
        rug::Float::with_val(53, q).to_f64()
    }
    fn from_int(n: i32) -> Self {
        f64::from(n)
    }
    fn pi() -> Self {
        std::f64::consts::PI
    }
    fn sin(&self) -> Self {
        f64::sin(*self)
    }
    fn cos(&self) -> Self {
        f64::cos(*self)
    }
    fn sin_cos(&self) -> (Self, Self) {
        f64::sin_cos(*self)
    }
    fn sqrt(&self) -> Self {
        f64::sqrt(*self)
    }
    fn acos(&self) -> Self {
        f64::acos(*self)
    }
    fn atan2(&self, x: &Self) -> Self {
        f64::atan2(*self, *x)
    }
    fn abs(&self) -> Self {
        f64::abs(*self)
    }
    fn epsilon() -> Self {
        f64::EPSILON
    }
    fn bits() -> u32 {
        f64::MANTISSA_DIGITS
    }
    fn to_f64(&self) -> f64 {
        *self
    }
    type Context = ();
    fn context() {}
    fn in_context<R>(_: (), f: impl FnOnce() -> R) -> R {
        f()
    }
    fn to_text(&self) -> String {
        // `{}` of f64 is the shortest text that round-trips.
        format!("{self}")
    }
    fn push_text(&self, out: &mut String) {
        use std::fmt::Write;
        write!(out, "{self}").expect("writing to a String");
    }
}

/// An exact decimal number, as written by the user (e.g. `"5.3"`, `"-1.75e-2"`).
///
/// Keeps the text for display and fingerprints and the exact rational for computation.
#[derive(Clone, PartialEq, Eq)]
pub struct Decimal {
    text: String,
    value: Rational,
}

/// Why a text is not a decimal number.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecimalError(pub String);

impl fmt::Display for DecimalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl std::error::Error for DecimalError {}

impl Decimal {
    /// The exact value.
    pub fn rational(&self) -> &Rational {
        &self.value
    }
    /// The text it was written as (normalised: no surrounding white space).
    pub fn text(&self) -> &str {
        &self.text
    }
    /// An exact rational as a decimal (the text is its shortest exact decimal expansion when
    /// the denominator has only factors 2 and 5, a fraction `p/q` otherwise).
    pub fn from_rational(value: Rational) -> Decimal {
        Decimal {
            text: rational_text(&value),
            value,
        }
    }
    /// Nearest f64 (reports and validation messages only).
    pub fn to_f64(&self) -> f64 {
        f64::from_rational(&self.value)
    }
}

impl fmt::Debug for Decimal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.text)
    }
}

impl fmt::Display for Decimal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.text)
    }
}

/// Largest decimal exponent accepted; keeps `10^e` from exhausting memory on hostile input.
const MAX_EXPONENT: i64 = 4000;

impl FromStr for Decimal {
    type Err = DecimalError;

    /// Parses `[+-]digits[.digits][(e|E)[+-]digits]`, exactly. No NaN, no infinity, no hex.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let text = s.trim();
        let bad = || DecimalError(format!("`{text}` is not a decimal number"));
        let (neg, body) = match text.as_bytes().first() {
            Some(b'-') => (true, &text[1..]),
            Some(b'+') => (false, &text[1..]),
            Some(_) => (false, text),
            None => return Err(DecimalError("empty text is not a decimal number".into())),
        };
        let (mantissa, exponent) = match body.find(['e', 'E']) {
            Some(i) => (&body[..i], Some(&body[i + 1..])),
            None => (body, None),
        };
        let (int_part, frac_part) = match mantissa.find('.') {
            Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
            None => (mantissa, ""),
        };
        let digits_ok = |p: &str| p.bytes().all(|b| b.is_ascii_digit());
        if (int_part.is_empty() && frac_part.is_empty())
            || !digits_ok(int_part)
            || !digits_ok(frac_part)
        {
            return Err(bad());
        }
        let mut exp10: i64 = match exponent {
            None => 0,
            Some(e) => {
                let (eneg, edigits) = match e.as_bytes().first() {
                    Some(b'-') => (true, &e[1..]),
                    Some(b'+') => (false, &e[1..]),
                    _ => (false, e),
                };
                if edigits.is_empty() || !digits_ok(edigits) || edigits.len() > 6 {
                    return Err(bad());
                }
                let v: i64 = edigits.parse().map_err(|_| bad())?;
                if eneg {
                    -v
                } else {
                    v
                }
            }
        };
        exp10 -= frac_part.len() as i64;
        if exp10.abs() > MAX_EXPONENT || int_part.len() + frac_part.len() > 10_000 {
            return Err(DecimalError(format!(
                "`{text}` is out of the supported range (|exponent| ≤ {MAX_EXPONENT})"
            )));
        }
        let all_digits = format!("{int_part}{frac_part}");
        let mut num = Integer::from_str_radix(&all_digits, 10).map_err(|_| bad())?;
        if neg {
            num = -num;
        }
        let pow = Integer::from(Integer::u_pow_u(10, exp10.unsigned_abs() as u32));
        let value = if exp10 >= 0 {
            Rational::from(num * pow)
        } else {
            Rational::from((num, pow))
        };
        Ok(Decimal {
            text: text.to_string(),
            value,
        })
    }
}

/// Exact decimal text of a rational whose denominator is 2^a 5^b; `p/q` otherwise.
fn rational_text(q: &Rational) -> String {
    let mut den = q.denom().clone();
    let (mut twos, mut fives) = (0u32, 0u32);
    while den.is_divisible_u(2) {
        den /= 2;
        twos += 1;
    }
    while den.is_divisible_u(5) {
        den /= 5;
        fives += 1;
    }
    if den != 1 {
        return format!("{}/{}", q.numer(), q.denom());
    }
    let places = twos.max(fives);
    let scaled = q.numer() * Integer::from(Integer::u_pow_u(10, places)) / q.denom();
    let neg = scaled < 0;
    let digits = scaled.abs().to_string();
    let places = places as usize;
    let body = if places == 0 {
        digits
    } else if digits.len() > places {
        format!(
            "{}.{}",
            &digits[..digits.len() - places],
            &digits[digits.len() - places..]
        )
    } else {
        format!("0.{}{}", "0".repeat(places - digits.len()), digits)
    };
    if neg {
        format!("-{body}")
    } else {
        body
    }
}

/// Parses a decimal literal known to be valid (the compiled-in defaults).
pub(crate) fn dec(s: &str) -> Decimal {
    s.parse().expect("compiled-in decimal literal")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_parses_exactly() {
        let d: Decimal = "5.3".parse().unwrap();
        assert_eq!(d.rational(), &Rational::from((53, 10)));
        let d: Decimal = "-1.75e-2".parse().unwrap();
        assert_eq!(d.rational(), &Rational::from((-7, 400)));
        let d: Decimal = "2E3".parse().unwrap();
        assert_eq!(d.rational(), &Rational::from(2000));
    }

    #[test]
    fn decimal_rejects_non_numbers() {
        for s in [
            "",
            "nan",
            "inf",
            "1..2",
            "1e",
            "0x10",
            "--1",
            ".",
            "1e9999999",
            "1,5",
            // A second exponent sign (Rust's integer parser alone would take "+5").
            "1e++5",
            "1e+-5",
            "1e-+5",
        ] {
            assert!(s.parse::<Decimal>().is_err(), "{s:?} accepted");
        }
    }

    #[test]
    fn decimal_signs_exponents_and_limits() {
        let q = |s: &str| s.parse::<Decimal>().map(|d| d.rational().clone());
        assert_eq!(q("+5").unwrap(), Rational::from(5));
        assert_eq!(q("1e+2").unwrap(), Rational::from(100));
        assert_eq!(q(".5").unwrap(), Rational::from((1, 2)));
        assert_eq!(q("5.").unwrap(), Rational::from(5));
        // Exponents of up to six digits; |exponent| ≤ 4000 after the fraction shifts it.
        assert_eq!(q("1e000003").unwrap(), Rational::from(1000));
        assert!(q("1e0000003").is_err());
        assert!(q("1e4000").is_ok() && q("1e-4000").is_ok());
        assert!(q("1e4001").is_err() && q("1e-4001").is_err());
        assert!(
            q("0.1e4001").is_ok(),
            "the fraction brings the exponent back to 4000"
        );
        assert!(
            q("10e-4001").is_err(),
            "digits before the point do not shift the exponent"
        );
        // At most 10 000 digits in all.
        assert!(q(&"1".repeat(10_000)).is_ok());
        assert!(q(&"1".repeat(10_001)).is_err());
        assert!(q(&format!("1.{}e9999", "1".repeat(9_999))).is_ok());
        assert!(q(&format!("1.{}e10000", "1".repeat(10_000))).is_err());
    }

    #[test]
    fn rational_text_is_exact() {
        assert_eq!(rational_text(&Rational::from((3, 5))), "0.6");
        assert_eq!(rational_text(&Rational::from((-7, 400))), "-0.0175");
        assert_eq!(rational_text(&Rational::from((1, 3))), "1/3");
        assert_eq!(rational_text(&Rational::from(17)), "17");
    }

    #[test]
    fn epsilon_and_bits_describe_the_arithmetic() {
        // ε = 2^(1−p): 1 + ε is the next number after 1, 1 + ε/2 rounds back to 1 (ties to even).
        assert_eq!(f64::bits(), 53);
        let eps = <f64 as Real>::epsilon();
        assert!(1.0 + eps > 1.0 && 1.0 + eps / 2.0 == 1.0);
        crate::reference::with_precision(113, || {
            use crate::reference::Mp;
            assert_eq!(Mp::bits(), 113);
            let one = Mp::from_int(1);
            let eps = Mp::epsilon();
            assert!(one.clone() + eps.clone() > one);
            assert!(one.clone() + eps / Mp::from_int(2) == one);
        });
    }

    #[test]
    fn decimals_print_as_written_and_errors_say_why() {
        let d: Decimal = " 2.250 ".parse().unwrap();
        assert_eq!(d.text(), "2.250");
        assert_eq!(format!("{d}"), "2.250");
        assert_eq!(format!("{d:?}"), "2.250");
        let e = "x1".parse::<Decimal>().unwrap_err();
        assert_eq!(e.to_string(), "`x1` is not a decimal number");
    }

    #[test]
    fn f64_from_rational_rounds_to_nearest() {
        // 0.1 parsed by Rust's correctly rounded parser is the reference rounding.
        assert_eq!(f64::from_rational(&Rational::from((1, 10))), 0.1);
        assert_eq!(f64::from_rational(&Rational::from((53, 10))), 5.3);
        assert_eq!(f64::from_rational(&Rational::from((2, 3))), 2.0 / 3.0);
    }
}
