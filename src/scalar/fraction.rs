//! Exact fractions in machine integers: gcd and lowest terms, for the grids and layouts that
//! are formed in u64/u128 and handed on as canonical [`Rational`]s (spec/04-numerics.md §4.2).

use rug::Rational;

/// gcd(a, b) by Stein's algorithm (gcd(0, b) = b), in u64 when both fit (the usual case:
/// its shifts and subtractions are one instruction each, u128's two or more).
pub fn gcd(a: u128, b: u128) -> u128 {
    match (u64::try_from(a), u64::try_from(b)) {
        (Ok(a), Ok(b)) => u128::from(gcd64(a, b)),
        _ => gcd128(a, b),
    }
}

/// Stein's algorithm in one unsigned type (gcd(0, b) = b).
macro_rules! stein {
    ($name:ident, $t:ty) => {
        #[doc = concat!("[`gcd`] in ", stringify!($t), ".")]
        fn $name(mut a: $t, mut b: $t) -> $t {
            if a == 0 || b == 0 {
                return a | b;
            }
            let shift = (a | b).trailing_zeros();
            a >>= a.trailing_zeros();
            loop {
                b >>= b.trailing_zeros();
                if a > b {
                    std::mem::swap(&mut a, &mut b);
                }
                b -= a;
                if b == 0 {
                    return a << shift;
                }
            }
        }
    };
}
stein!(gcd64, u64);
stein!(gcd128, u128);

/// n/d for coprime n ≥ 0 and d > 0.
pub(crate) fn canonical(n: u128, d: u128) -> Rational {
    debug_assert!(d > 0 && gcd(n, d) == 1);
    // SAFETY: the caller reduced n/d to lowest terms with a positive denominator, which is
    // what `from_canonical` requires.
    unsafe { Rational::from_canonical(n, d) }
}

/// n/d (n ≥ 0, d > 0) as a canonical rational: reduced by their gcd here, not by GMP.
pub fn lowest_terms(n: u128, d: u128) -> Rational {
    assert!(d > 0, "a fraction's denominator is positive");
    let g = gcd(n, d);
    canonical(n / g, d / g)
}

/// n/d (d > 0) as a canonical rational, of either sign.
pub fn lowest(n: i128, d: u128) -> Rational {
    let q = lowest_terms(n.unsigned_abs(), d);
    if n < 0 {
        -q
    } else {
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowest_terms_are_the_rationals_own() {
        for (n, d) in [
            (0i128, 7u128),
            (6, 4),
            (-6, 4),
            (-1, 1),
            (1 << 100, 3 << 90),
            (5, 1),
        ] {
            let q = lowest(n, d);
            assert_eq!(q, Rational::from((n, d)), "{n}/{d}");
            assert!(*q.denom() > 0);
        }
        assert_eq!(gcd(0, 0), 0);
        assert_eq!(gcd(12, 18), 6);
        assert_eq!(gcd(3 << 100, 9 << 70), 3 << 70);
    }
}
