//! [`Real`] for `f64`: the fast path, every parameter rounded once from its exact rational
//! (spec/04-numerics.md §4.2).

use super::{push_shortest, push_shortest_bytes, Real};
use rug::Rational;

impl Real for f64 {
    fn from_rational(q: &Rational) -> Self {
        // One correct rounding (to nearest) from the exact rational. When numerator and
        // denominator are exact in f64 (|n|, d ≤ 2^53), the IEEE quotient n/d is that
        // rounding (the sample times at a decimal dt: no MPFR on the f64 path); otherwise
        // round through a 53-bit MPFR float (rug's `Rational::to_f64` truncates).
        // Fractions in i64 first: their conversion to f64 is one instruction, an i128's a
        // library call (the same values: both are exact below 2^53).
        if let (Some(n), Some(d)) = (q.numer().to_i64(), q.denom().to_i64()) {
            const EXACT: u64 = 1 << f64::MANTISSA_DIGITS;
            if d > 0 && n.unsigned_abs() <= EXACT && d.unsigned_abs() <= EXACT {
                return n as f64 / d as f64;
            }
        } else if let (Some(n), Some(d)) = (q.numer().to_i128(), q.denom().to_i128()) {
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
    fn push_text_bytes(&self, out: &mut Vec<u8>) {
        push_shortest_bytes(out, *self);
    }
    fn text_key(&self) -> Option<u64> {
        // `{}`'s text is a function of the bits (−0 and 0 differ in both).
        Some(self.to_bits())
    }
}

/// n/d correctly rounded to f64 when n and d are exact in f64 (|n|, d ≤ 2^53, d > 0): one
/// IEEE division of exact operands is the correct rounding of the quotient, whether or not
/// the fraction is in lowest terms (spec/04-numerics.md §4.2). `None` otherwise.
pub fn f64_of_fraction(n: i128, d: i128) -> Option<f64> {
    const EXACT: u128 = 1 << f64::MANTISSA_DIGITS;
    (d > 0 && n.unsigned_abs() <= EXACT && d.unsigned_abs() <= EXACT).then(|| n as f64 / d as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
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
    fn f64_from_rational_rounds_to_nearest() {
        // 0.1 parsed by Rust's correctly rounded parser is the reference rounding.
        assert_eq!(f64::from_rational(&Rational::from((1, 10))), 0.1);
        assert_eq!(f64::from_rational(&Rational::from((53, 10))), 5.3);
        assert_eq!(f64::from_rational(&Rational::from((2, 3))), 2.0 / 3.0);
    }
}
