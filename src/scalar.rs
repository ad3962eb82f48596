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
    /// Sine.
    fn sin(&self) -> Self;
    /// Cosine.
    fn cos(&self) -> Self;
    /// Square root.
    fn sqrt(&self) -> Self;
    /// Arc cosine.
    fn acos(&self) -> Self;
    /// `self.atan2(x)`: the angle of the point (x, self).
    fn atan2(&self, x: &Self) -> Self;
    /// Absolute value.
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
    /// Whether the by-reference operations below are cheaper than the by-value operators
    /// (true for MPFR, whose copies allocate; false for f64, whose by-value loops the compiler
    /// optimises best). Kernels with an in-place form (`linalg`) pick it by this; both
    /// forms give the same bits, and tests run both in both scalars.
    const IN_PLACE: bool = false;

    /// `self · rhs`, as `self.clone() * rhs.clone()` to the last bit.
    ///
    /// This and the other by-reference operations below exist for the MPFR reference path
    /// (spec/04-numerics.md §4.1): the by-value operators make every operand a fresh copy,
    /// which `Mp` overrides with in-place MPFR calls. Each keeps the rounding of the
    /// by-value expression it names (no fused multiply-add), so results are bitwise
    /// unchanged.
    fn mul_ref(&self, rhs: &Self) -> Self {
        self.clone() * rhs.clone()
    }
    /// `self += a · b`: the product rounded, then the sum (as `*self += a * b`).
    fn add_mul(&mut self, a: &Self, b: &Self) {
        *self += a.clone() * b.clone();
    }
    /// `self −= a · b`: the product rounded, then the difference (as `*self -= a * b`).
    fn sub_mul(&mut self, a: &Self, b: &Self) {
        *self -= a.clone() * b.clone();
    }
    /// `self += rhs`.
    fn add_assign_ref(&mut self, rhs: &Self) {
        *self += rhs.clone();
    }
    /// `self −= rhs`.
    fn sub_assign_ref(&mut self, rhs: &Self) {
        *self -= rhs.clone();
    }
    /// `self /= rhs`.
    fn div_assign_ref(&mut self, rhs: &Self) {
        *self /= rhs.clone();
    }
    /// |self| > |other| (false if either is NaN, as the comparison of `abs()` values).
    fn abs_gt(&self, other: &Self) -> bool {
        self.abs() > other.abs()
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
        // One correct rounding (to nearest) from the exact rational. When numerator and
        // denominator are exact in f64 (|n|, d ≤ 2^53), the IEEE quotient n/d is that
        // rounding (the sample times at a decimal dt: no MPFR on the f64 path); otherwise
        // round through a 53-bit MPFR float (rug's `Rational::to_f64` truncates).
        if let (Some(n), Some(d)) = (q.numer().to_i128(), q.denom().to_i128()) {
            if let Some(x) = f64_of_fraction(n, d) {
                return x;
            }
        }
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
    #[inline(always)]
    fn in_context<R>(_: (), f: impl FnOnce() -> R) -> R {
        f()
    }
    fn to_text(&self) -> String {
        // `{}` of f64 is the shortest text that round-trips.
        format!("{self}")
    }
    fn push_text(&self, out: &mut String) {
        push_shortest(out, *self);
    }
}

/// Appends `x` exactly as `format!("{x}")` prints it (the shortest text that round-trips,
/// without an exponent: `0.0000001`, `1000000000000000000000`, `-0`), from ryu's shortest
/// digits (tests compare the two on millions of values).
///
/// Both pick the shortest digits that read back as `x` and, of those, the closest to `x`;
/// they differ only when two such candidates are equally close (`{}` rounds the tie up, ryu
/// to even: 1394865425023536.25 prints as …536.3 and …536.2). Such an `x` is the midpoint
/// of two n-digit decimals with n ≥ 16 (their spacing must fit in one ulp, 2⁻⁵²|x|), so its
/// exact decimal expansion has at most 18 significant digits: those `x` (see
/// `short_exact_decimal`), and non-finite values, go to `{}` itself.
pub fn push_shortest(out: &mut String, x: f64) {
    if !x.is_finite() || short_exact_decimal(x) {
        use std::fmt::Write;
        write!(out, "{x}").expect("writing to a String");
        return;
    }
    let mut buf = ryu::Buffer::new();
    let text = buf.format_finite(x);
    // ryu writes `d.ddd`, `0.000ddd` or `d.ddde±x`. Without an exponent its text is that of
    // `{}` but for the `.0` it puts after an integer.
    if !text.as_bytes().contains(&b'e') {
        out.push_str(text.strip_suffix(".0").unwrap_or(text));
        return;
    }
    // With one, collect the digits and where the decimal point falls among them.
    let text = text.as_bytes();
    let mut i = usize::from(text[0] == b'-');
    let mut digits = [0u8; 24];
    let (mut n, mut int_len, mut in_fraction) = (0usize, 0i32, false);
    while i < text.len() && text[i] != b'e' {
        if text[i] == b'.' {
            in_fraction = true;
        } else {
            digits[n] = text[i];
            n += 1;
            int_len += i32::from(!in_fraction);
        }
        i += 1;
    }
    let mut exponent = 0i32;
    if i < text.len() {
        let negative = text.get(i + 1) == Some(&b'-');
        for &d in &text[i + 1 + usize::from(negative)..] {
            exponent = 10 * exponent + i32::from(d - b'0');
        }
        if negative {
            exponent = -exponent;
        }
    }
    let lead = digits[..n].iter().take_while(|&&b| b == b'0').count();
    let trail = digits[lead..n]
        .iter()
        .rev()
        .take_while(|&&b| b == b'0')
        .count();
    let digits = &digits[lead..n - trail];
    let point = int_len + exponent - lead as i32;
    // Laid out as `{}` does: at most 309 integer digits or 324 leading zeros.
    let mut line = [0u8; 352];
    let mut len = 0;
    let mut put = |bytes: &[u8]| {
        line[len..len + bytes.len()].copy_from_slice(bytes);
        len += bytes.len();
    };
    if x.is_sign_negative() {
        put(b"-");
    }
    let count = digits.len() as i32;
    if digits.is_empty() {
        put(b"0");
    } else if point <= 0 {
        put(b"0.");
        for _ in 0..-point {
            put(b"0");
        }
        put(digits);
    } else if point >= count {
        put(digits);
        for _ in 0..point - count {
            put(b"0");
        }
    } else {
        put(&digits[..point as usize]);
        put(b".");
        put(&digits[point as usize..]);
    }
    out.push_str(std::str::from_utf8(&line[..len]).expect("ASCII"));
}

/// Whether the exact decimal expansion of `x` may have at most 18 significant digits, the
/// only case where two shortest round-trip texts can tie (see [`push_shortest`]). With
/// x = m·2^e, m odd: for e < 0 the expansion is m·5^(−e)·10^e, whose significant digits are
/// those of m·5^(−e) (odd: no trailing zeros), fewer than 19 iff m·5^(−e) < 10^18; for e ≥ 0
/// an integer below 2^53 is its own unique shortest text, and larger ones are all sent to
/// `{}` (conservative).
fn short_exact_decimal(x: f64) -> bool {
    if x == 0.0 {
        return false;
    }
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (mut m, mut e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    let zeros = m.trailing_zeros();
    m >>= zeros;
    e += zeros as i32;
    if e >= 0 {
        return x.abs() >= 9_007_199_254_740_992.0; // 2^53
    }
    let k = (-e) as u32;
    // 5^26 > 10^18: beyond that the expansion is longer whatever m is.
    k <= 25 && u128::from(m) * 5u128.pow(k) < 1_000_000_000_000_000_000u128
}

/// n/d correctly rounded to f64 when n and d are exact in f64 (|n|, d ≤ 2^53, d > 0): one
/// IEEE division of exact operands is the correct rounding of the quotient, whether or not
/// the fraction is in lowest terms (spec/04-numerics.md §4.2). `None` otherwise.
pub fn f64_of_fraction(n: i128, d: i128) -> Option<f64> {
    const EXACT: u128 = 1 << f64::MANTISSA_DIGITS;
    (d > 0 && n.unsigned_abs() <= EXACT && d.unsigned_abs() <= EXACT).then(|| n as f64 / d as f64)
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
        let printed = crate::reference::significant_digits(bits);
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
    use proptest::prelude::*;

    /// `push_shortest` against `{}` (the standard library's shortest round-trip formatting,
    /// Grisu with Dragon4 fallback: an independent implementation of the same contract).
    fn assert_prints_as_display(x: f64) {
        let mut got = String::new();
        push_shortest(&mut got, x);
        assert_eq!(got, format!("{x}"), "bits {:#018x}", x.to_bits());
    }

    #[test]
    fn shortest_text_is_that_of_display() {
        // Every magnitude: 2^20 pseudo-random bit patterns (xorshift64*, fixed seed), all
        // exponents and signs, subnormals and the largest values included.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..(1 << 20) {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let x = f64::from_bits(state.wrapping_mul(0x2545_F491_4F6C_DD1D));
            if x.is_finite() {
                assert_prints_as_display(x);
            }
        }
        // Where the layout changes: zeros, powers of ten and their neighbours (ryu switches
        // to an exponent below 1e-5 and from 1e16), integers, the extremes.
        for x in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
        ] {
            assert_prints_as_display(x);
        }
        for k in -323..=308 {
            let p: f64 = format!("1e{k}").parse().unwrap();
            for x in [
                p,
                -p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits() - 1),
                1.5 * p,
                9.5 * p,
            ] {
                if x.is_finite() {
                    assert_prints_as_display(x);
                }
            }
        }
        // Ties between two shortest texts, and their neighbours: m·2^-k with few digits.
        for k in 1..=25u32 {
            for m in [1u64, 3, 5, 7, 11, 5_579_461_700_094_145, (1 << 53) - 1] {
                let x = m as f64 / 2f64.powi(k as i32);
                assert_prints_as_display(x);
                assert_prints_as_display(f64::from_bits(x.to_bits() + 1));
            }
        }
        // 1394865425023536.25: `{}` prints …536.3, ryu …536.2.
        assert_prints_as_display(f64::from_bits(0x4313_d27d_a8ac_08c1));
        for i in 0..100_000i64 {
            assert_prints_as_display(i as f64);
            assert_prints_as_display(i as f64 / 1000.0);
            assert_prints_as_display(((1i64 << 53) - i) as f64 * 1024.0);
        }
    }

    /// The reference rounding: the exact rational to nearest at 53 bits by MPFR.
    fn mpfr_rounding(q: &Rational) -> f64 {
        rug::Float::with_val(53, q).to_f64()
    }

    proptest! {
        /// The f64 fast path (exact numerator and denominator, IEEE division) is the correct
        /// rounding MPFR gives, on both sides of the 2^53 limit where it hands over to MPFR.
        #[test]
        fn f64_from_rational_rounds_as_mpfr(
            n in -(1i64 << 54)..(1i64 << 54),
            d in 1u64..(1u64 << 54),
            near in -4i64..4,
        ) {
            let limit = 1i64 << 53;
            for (n, d) in [(n, d), (limit + near, d), (n, (limit + near).unsigned_abs().max(1))] {
                let q = Rational::from((n, d));
                prop_assert_eq!(f64::from_rational(&q).to_bits(), mpfr_rounding(&q).to_bits());
            }
        }
    }

    proptest! {
        /// An unreduced fraction rounds as its value (the reach check's times are formed
        /// without reducing), and out-of-range operands are refused.
        #[test]
        fn f64_of_a_fraction_is_the_rounding_of_its_value(
            n in -(1i64 << 40)..(1i64 << 40),
            d in 1i64..(1i64 << 40),
            k in 1i64..(1i64 << 12),
        ) {
            let value = mpfr_rounding(&Rational::from((n, d)));
            let scaled = f64_of_fraction(i128::from(n) * i128::from(k), i128::from(d) * i128::from(k));
            prop_assert_eq!(scaled.map(f64::to_bits), Some(value.to_bits()));
            prop_assert_eq!(f64_of_fraction((1i128 << 53) + 1, 3), None);
            prop_assert_eq!(f64_of_fraction(1, (1i128 << 53) + 1), None);
            prop_assert_eq!(f64_of_fraction(1, 0), None);
        }
    }

    #[test]
    fn f64_from_rational_halfway_cases_and_zero() {
        // (2^53 + 1)/1 is halfway between two f64: past the fast path, MPFR rounds to even;
        // 1/3 and 2^53/3 stay on it. Zero is +0 on both.
        for q in [
            Rational::from(((1i64 << 53) + 1, 1)),
            Rational::from((1, 3)),
            Rational::from((1i64 << 53, 3)),
            Rational::from((-7, 400)),
            Rational::new(),
        ] {
            assert_eq!(
                f64::from_rational(&q).to_bits(),
                mpfr_rounding(&q).to_bits(),
                "{q}"
            );
        }
    }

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
        use crate::reference::{significant_digits, MAX_PRECISION};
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
