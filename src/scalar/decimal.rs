//! Exact decimals: the text the user wrote and its exact rational (spec/04-numerics.md §4.2),
//! the parser and the limits that keep hostile input from exhausting memory.

use super::{significant_digits, Real};
use rug::{Integer, Rational};
use std::fmt;
use std::str::FromStr;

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

/// How large a decimal may be: its digits and the decimal exponent of its leading digit
/// (its magnitude). Both keep `10^e` and the digit string from exhausting memory on hostile
/// input; neither depends on how the number is written (`5.000…0` with 5000 zeros has the
/// magnitude of 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DecimalLimits {
    /// Most significant digits written (leading zeros do not count).
    pub digits: usize,
    /// Largest |decimal exponent| of the leading digit: 1e4000 and 1e-4000 are at the limit
    /// of 4000.
    pub magnitude: i64,
}

impl DecimalLimits {
    /// Configuration files and command-line values: parameters are at most 1e12 anyway.
    pub const DEFAULT: DecimalLimits = DecimalLimits {
        digits: 10_000,
        magnitude: 4000,
    };

    /// Numbers an MPFR run at `bits` bits prints (and the CSV `compare` reads): twice the
    /// ⌈bits·log10 2⌉ + 1 digits it prints (room for another implementation's longer text),
    /// and magnitudes down to the square of its rounding noise (2^−bits ≈ 10^−digits) below
    /// the default range.
    pub fn for_bits(bits: u32) -> DecimalLimits {
        let printed = significant_digits(bits);
        DecimalLimits {
            digits: Self::DEFAULT.digits.max(2 * printed),
            magnitude: Self::DEFAULT.magnitude + 2 * printed as i64,
        }
    }
}

/// A number's text in a message: all of it if short, else its start and its length.
pub fn quote_number(text: &str) -> String {
    const SHOWN: usize = 24;
    if text.chars().count() <= 2 * SHOWN {
        return format!("`{text}`");
    }
    let head: String = text.chars().take(SHOWN).collect();
    format!("`{head}…` ({} characters)", text.chars().count())
}

impl FromStr for Decimal {
    type Err = DecimalError;

    /// Parses `[+-]digits[.digits][(e|E)[+-]digits]`, exactly, within
    /// [`DecimalLimits::DEFAULT`]. No NaN, no infinity, no hex.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Decimal::parse_within(s, DecimalLimits::DEFAULT)
    }
}

impl Decimal {
    /// Parses `[+-]digits[.digits][(e|E)[+-]digits]`, exactly, refusing numbers beyond
    /// `limits`. No NaN, no infinity, no hex.
    pub fn parse_within(s: &str, limits: DecimalLimits) -> Result<Decimal, DecimalError> {
        let text = s.trim();
        let bad = || DecimalError(format!("{} is not a decimal number", quote_number(text)));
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
        let exp: i64 = match exponent {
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
        // The significant digits: all of int_part.frac_part without its leading zeros.
        let all = format!("{int_part}{frac_part}");
        let Some(first) = all.bytes().position(|b| b != b'0') else {
            // Zero, however it is written.
            return Ok(Decimal {
                text: text.to_string(),
                value: Rational::new(),
            });
        };
        let significant = &all[first..];
        if significant.len() > limits.digits {
            return Err(DecimalError(format!(
                "{} has {} significant digits, more than the {} supported",
                quote_number(text),
                significant.len(),
                limits.digits
            )));
        }
        // The decimal exponent of the leading digit: its place counted from the point.
        let magnitude = exp + int_part.len() as i64 - 1 - first as i64;
        if magnitude.abs() > limits.magnitude {
            return Err(DecimalError(format!(
                "{} is out of the supported range (magnitudes from 1e-{m} to 1e{m})",
                quote_number(text),
                m = limits.magnitude
            )));
        }
        // value = significant · 10^(magnitude − (digits − 1)); bounded by both limits.
        let exp10 = magnitude - (significant.len() as i64 - 1);
        let mut num = Integer::from_str_radix(significant, 10).map_err(|_| bad())?;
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
        assert_eq!(q("-0.00e-999999").unwrap(), Rational::new());
        // Exponents of up to six digits; the leading digit's magnitude within ±4000, however
        // the number is written.
        assert_eq!(q("1e000003").unwrap(), Rational::from(1000));
        assert!(q("1e0000003").is_err());
        assert!(q("1e4000").is_ok() && q("1e-4000").is_ok());
        assert!(q("1e4001").is_err() && q("1e-4001").is_err());
        assert!(q("9.99e4000").is_ok() && q("10e4000").is_err());
        assert!(q("0.1e4001").is_ok(), "0.1e4001 = 1e4000");
        assert!(q("0.01e-3998").is_ok() && q("0.01e-3999").is_err());
        assert!(q("10e-4001").is_ok(), "10e-4001 = 1e-4000");
        // 5 with 5000 zeros after the point is 5 (the fractional digits are not an exponent).
        let five = format!("5.{}", "0".repeat(5000));
        assert_eq!(q(&five).unwrap(), Rational::from(5));
        assert_eq!(
            q(&format!("0.{}5", "0".repeat(5000))).unwrap_err().to_string(),
            "`0.0000000000000000000000…` (5003 characters) is out of the supported range (magnitudes from 1e-4000 to 1e4000)"
        );
        // At most 10 000 significant digits (leading zeros are free).
        assert!(
            q(&"1".repeat(10_000)).is_err(),
            "1e9999 · 1.11…: magnitude 9999"
        );
        assert!(q(&format!("1.{}", "1".repeat(9_999))).is_ok());
        assert!(q(&format!("1.{}", "1".repeat(10_000))).is_err());
        assert!(
            q(&format!("0.{}1.{}", "0".repeat(3000), "")).is_err(),
            "two points"
        );
        assert!(q(&format!("{}1", "0".repeat(20_000))).is_ok());
    }

    #[test]
    fn limits_follow_the_precision() {
        use crate::reference::MAX_PRECISION;
        // What a 65536-bit walk prints: 19729 + 1 digits, noise near 2^-65536 ≈ 1e-19729.
        let digits = significant_digits(MAX_PRECISION);
        let noise = format!("8.{}e-19700", "3".repeat(digits - 1));
        assert!(
            noise.parse::<Decimal>().is_err(),
            "beyond the default limits"
        );
        let limits = DecimalLimits::for_bits(MAX_PRECISION);
        let d = Decimal::parse_within(&noise, limits).unwrap();
        assert!(d.rational() > &Rational::new());
        // The square of that noise still parses; far below it does not.
        let square = format!("7e-{}", 2 * digits + 3900);
        assert!(Decimal::parse_within(&square, limits).is_ok());
        let beyond = format!("1e-{}", limits.magnitude + 1);
        assert!(Decimal::parse_within(&beyond, limits).is_err());
        // 256 bits keeps the default digits; the magnitude grows by twice its 79 digits.
        assert_eq!(
            DecimalLimits::for_bits(256),
            DecimalLimits {
                digits: 10_000,
                magnitude: 4000 + 2 * 79
            }
        );
    }

    #[test]
    fn messages_quote_only_the_start_of_a_long_number() {
        let long = format!("x{}", "1".repeat(20_000));
        let e = long.parse::<Decimal>().unwrap_err().to_string();
        assert_eq!(
            e,
            "`x11111111111111111111111…` (20001 characters) is not a decimal number"
        );
        assert_eq!(quote_number("1.5"), "`1.5`");
    }

    #[test]
    fn rational_text_is_exact() {
        assert_eq!(rational_text(&Rational::from((3, 5))), "0.6");
        assert_eq!(rational_text(&Rational::from((-7, 400))), "-0.0175");
        assert_eq!(rational_text(&Rational::from((1, 3))), "1/3");
        assert_eq!(rational_text(&Rational::from(17)), "17");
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
}
