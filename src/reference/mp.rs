//! [`Mp`]: a newtype over `rug::Float` implementing [`Real`].
//!
//! The working precision is thread-local ([`with_precision`]). A new thread (a rayon worker)
//! starts at [`DEFAULT_PRECISION`], so code that fans out must carry the precision into each
//! worker explicitly (see `walk::evaluate_all`). A global atomic would make parallel tests
//! at different precisions interfere (issue 3's measurement).

use crate::scalar::{significant_digits, Real};
use num_traits::{One, Zero};
use rug::float::Constant;
use rug::{Assign, Float, Rational};
use std::cell::Cell;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// Precision (bits) of a thread that never set one.
pub const DEFAULT_PRECISION: u32 = 256;
/// Smallest accepted precision: below f64's 53 bits the "reference" would be worse than f64.
pub const MIN_PRECISION: u32 = 53;
/// Largest accepted precision (a resource limit; 1 M digits of nothing useful).
pub const MAX_PRECISION: u32 = 1 << 16;

thread_local! {
    static PRECISION: Cell<u32> = const { Cell::new(DEFAULT_PRECISION) };
}

/// The current thread's working precision in bits.
pub fn precision() -> u32 {
    PRECISION.with(Cell::get)
}

/// Runs `f` with the current thread's working precision set to `bits`, restoring it after
/// (also on unwind). The first call installs the per-thread block cache
/// (`reference::blocks`) as GMP's memory functions.
pub fn with_precision<R>(bits: u32, f: impl FnOnce() -> R) -> R {
    struct Restore(u32);
    impl Drop for Restore {
        fn drop(&mut self) {
            PRECISION.with(|p| p.set(self.0));
        }
    }
    super::blocks::install();
    let bits = bits.clamp(MIN_PRECISION, MAX_PRECISION);
    let _restore = Restore(PRECISION.with(|p| p.replace(bits)));
    f()
}

/// An MPFR number at the working precision of the thread that made it.
#[derive(Debug, PartialEq, PartialOrd)]
pub struct Mp(pub Float);

impl Clone for Mp {
    fn clone(&self) -> Mp {
        Mp(self.0.clone())
    }
    /// Into the existing number's limbs (no allocation at the same precision).
    fn clone_from(&mut self, source: &Mp) {
        self.0.clone_from(&source.0);
    }
}

impl Mp {
    /// The value in `Float`'s own representation.
    pub fn as_float(&self) -> &Float {
        &self.0
    }
    fn unary(&self, f: impl FnOnce(Float) -> Float) -> Mp {
        Mp(f(self.0.clone()))
    }
}

macro_rules! binary_op {
    ($tr:ident, $method:ident, $atr:ident, $amethod:ident) => {
        impl $tr for Mp {
            type Output = Mp;
            fn $method(self, rhs: Mp) -> Mp {
                // rug keeps the left operand's precision: mixing precisions would silently
                // drop the right operand's bits (spec/04-numerics.md §4.4).
                debug_assert_eq!(self.0.prec(), rhs.0.prec(), "MPFR precisions mixed");
                Mp($tr::$method(self.0, rhs.0))
            }
        }
        impl $atr for Mp {
            fn $amethod(&mut self, rhs: Mp) {
                debug_assert_eq!(self.0.prec(), rhs.0.prec(), "MPFR precisions mixed");
                $atr::$amethod(&mut self.0, rhs.0);
            }
        }
    };
}

binary_op!(Add, add, AddAssign, add_assign);
binary_op!(Sub, sub, SubAssign, sub_assign);
binary_op!(Mul, mul, MulAssign, mul_assign);
binary_op!(Div, div, DivAssign, div_assign);

impl Neg for Mp {
    type Output = Mp;
    fn neg(self) -> Mp {
        Mp(-self.0)
    }
}

impl Zero for Mp {
    fn zero() -> Mp {
        Mp(Float::new(precision()))
    }
    fn is_zero(&self) -> bool {
        self.0.is_zero()
    }
}

impl One for Mp {
    fn one() -> Mp {
        Mp(Float::with_val(precision(), 1))
    }
}

thread_local! {
    /// The rounded product of [`Real::add_mul`] / [`Real::sub_mul`], kept between calls so
    /// that they allocate nothing.
    static PRODUCT: std::cell::RefCell<Float> = std::cell::RefCell::new(Float::new(MIN_PRECISION));
}

/// Runs `f` with this thread's product scratch at precision `bits`.
fn with_product<R>(bits: u32, f: impl FnOnce(&mut Float) -> R) -> R {
    PRODUCT.with(|cell| {
        let mut scratch = cell.borrow_mut();
        if scratch.prec() != bits {
            scratch.set_prec(bits);
        }
        f(&mut scratch)
    })
}

/// The table of [`atan2_reduced`] has angles j·2^-ARG_TABLE_BITS (j an integer).
const ARG_TABLE_BITS: i32 = 6;

thread_local! {
    /// (sin, cos) of j·2^-ARG_TABLE_BITS at precision p, keyed by (p, j), each computed (one
    /// correctly rounded `sin_cos`) the first time this thread needs it: a walk's angles stay
    /// in a few radians, so a few hundred entries at most.
    static ARG_TABLE: std::cell::RefCell<std::collections::HashMap<(u32, i32), (Float, Float)>> =
        std::cell::RefCell::new(std::collections::HashMap::new());
}

/// atan2(s, c) at the precision p of `s`, within a few ulps (spec/04-numerics.md §4.6):
/// j = round(2^6 · atan2 in f64) names the table angle φ_j = j/64 (exact) nearest the
/// result; the point is rotated by −φ_j, s' = s cos φ_j − c sin φ_j, c' = c cos φ_j + s sin φ_j
/// (so c' > 0 and x = s'/c' = tan(φ − φ_j), |x| ≤ tan(2^-7 + 2^-50)), and
/// φ = φ_j + x − x³/3 + x⁵/5 − …, summed until a term is below 2^-(p+2) of the sum (19 terms
/// at 256 bits). Points f64 cannot place (a zero or non-finite coordinate in f64) take MPFR's
/// `atan2`.
fn atan2_reduced(s: &Float, c: &Float) -> Float {
    let p = s.prec();
    let (fs, fc) = (s.to_f64(), c.to_f64());
    if !(fs.is_finite() && fc.is_finite()) || fs == 0.0 || fc == 0.0 {
        return s.clone().atan2(c);
    }
    let j = (fs.atan2(fc) * f64::from(1 << ARG_TABLE_BITS)).round() as i32;
    let (mut x, mut den) = ARG_TABLE.with(|cell| {
        let mut table = cell.borrow_mut();
        let (sj, cj) = table.entry((p, j)).or_insert_with(|| {
            let mut sin = Float::with_val(p, j);
            sin >>= ARG_TABLE_BITS;
            let mut cos = Float::new(p);
            sin.sin_cos_mut(&mut cos);
            (sin, cos)
        });
        let mut x = Float::with_val(p, s * &*cj);
        with_product(p, |t| {
            t.assign(c * &*sj);
            x -= &*t;
        });
        let mut den = Float::with_val(p, c * &*cj);
        with_product(p, |t| {
            t.assign(s * &*sj);
            den += &*t;
        });
        (x, den)
    });
    x /= &den;
    // den becomes x², `power` the odd powers of x, `sum` the series.
    den.assign(x.square_ref());
    let mut power = x.clone();
    let mut sum = x;
    if let Some(top) = sum.get_exp() {
        let floor = top - p as i32 - 2;
        let mut term = Float::new(p);
        for k in 1u32.. {
            power *= &den;
            term.assign(&power / (2 * k + 1));
            match term.get_exp() {
                Some(e) if e >= floor => {}
                _ => break,
            }
            if k % 2 == 1 {
                sum -= &term;
            } else {
                sum += &term;
            }
        }
    }
    power.assign(j);
    power >>= ARG_TABLE_BITS;
    sum += &power;
    sum
}

/// Whether `acc ± a·b` is `acc` itself, bit for bit, without computing it: a·b is an exact
/// (signed) zero (one factor zero, the other finite) and `acc` is a non-zero finite number,
/// which adding or subtracting a zero leaves as it is. (A zero `acc` would take the product's
/// sign by the rules of signed zeros, so it is computed.) The sample path's matrices (M's
/// uncoupled legs, C_c, D_c, B) make many of the products zero.
fn zero_product_keeps(acc: &Float, a: &Float, b: &Float) -> bool {
    acc.is_normal() && ((a.is_zero() && b.is_finite()) || (b.is_zero() && a.is_finite()))
}

/// `scratch`'s number at precision `bits` (the product's: set once if it differs).
fn scratch_at(scratch: &mut Mp, bits: u32) -> &mut Float {
    if scratch.0.prec() != bits {
        scratch.0.set_prec(bits);
    }
    &mut scratch.0
}

impl Real for Mp {
    const IN_PLACE: bool = true;
    fn sq(&self) -> Mp {
        // MPFR's correctly rounded square: the bits of `self * self`, without the two copies.
        Mp(Float::with_val(self.0.prec(), self.0.square_ref()))
    }
    fn mul_assign_ref(&mut self, rhs: &Mp) {
        debug_assert_eq!(self.0.prec(), rhs.0.prec(), "MPFR precisions mixed");
        self.0 *= &rhs.0;
    }
    fn mul_ref(&self, rhs: &Mp) -> Mp {
        debug_assert_eq!(self.0.prec(), rhs.0.prec(), "MPFR precisions mixed");
        Mp(Float::with_val(self.0.prec(), &self.0 * &rhs.0))
    }
    fn add_mul(&mut self, a: &Mp, b: &Mp) {
        debug_assert!(
            a.0.prec() == b.0.prec() && a.0.prec() == self.0.prec(),
            "MPFR precisions mixed"
        );
        if zero_product_keeps(&self.0, &a.0, &b.0) {
            return;
        }
        // Two roundings, as `self + a * b` by value (rug's `+= &a * &b` would fuse them).
        with_product(a.0.prec(), |p| {
            p.assign(&a.0 * &b.0);
            self.0 += &*p;
        });
    }
    fn sub_mul(&mut self, a: &Mp, b: &Mp) {
        debug_assert!(
            a.0.prec() == b.0.prec() && a.0.prec() == self.0.prec(),
            "MPFR precisions mixed"
        );
        if zero_product_keeps(&self.0, &a.0, &b.0) {
            return;
        }
        with_product(a.0.prec(), |p| {
            p.assign(&a.0 * &b.0);
            self.0 -= &*p;
        });
    }
    fn add_mul_with(&mut self, a: &Mp, b: &Mp, scratch: &mut Mp) {
        if zero_product_keeps(&self.0, &a.0, &b.0) {
            return;
        }
        let p = scratch_at(scratch, a.0.prec());
        p.assign(&a.0 * &b.0);
        self.0 += &*p;
    }
    fn sub_mul_with(&mut self, a: &Mp, b: &Mp, scratch: &mut Mp) {
        if zero_product_keeps(&self.0, &a.0, &b.0) {
            return;
        }
        let p = scratch_at(scratch, a.0.prec());
        p.assign(&a.0 * &b.0);
        self.0 -= &*p;
    }
    fn add_assign_ref(&mut self, rhs: &Mp) {
        debug_assert_eq!(self.0.prec(), rhs.0.prec(), "MPFR precisions mixed");
        self.0 += &rhs.0;
    }
    fn sub_assign_ref(&mut self, rhs: &Mp) {
        debug_assert_eq!(self.0.prec(), rhs.0.prec(), "MPFR precisions mixed");
        self.0 -= &rhs.0;
    }
    fn div_assign_ref(&mut self, rhs: &Mp) {
        debug_assert_eq!(self.0.prec(), rhs.0.prec(), "MPFR precisions mixed");
        self.0 /= &rhs.0;
    }
    fn abs_gt(&self, other: &Mp) -> bool {
        self.0.cmp_abs(&other.0) == Some(std::cmp::Ordering::Greater)
    }
    fn from_rational(q: &Rational) -> Mp {
        Mp(Float::with_val(precision(), q))
    }
    fn from_int(n: i32) -> Mp {
        Mp(Float::with_val(precision(), n))
    }
    fn pi() -> Mp {
        Mp(Float::with_val(precision(), Constant::Pi))
    }
    fn sin(&self) -> Mp {
        self.unary(Float::sin)
    }
    fn cos(&self) -> Mp {
        self.unary(Float::cos)
    }
    fn sin_cos(&self) -> (Mp, Mp) {
        let mut s = self.0.clone();
        let mut c = Float::new(s.prec());
        s.sin_cos_mut(&mut c);
        (Mp(s), Mp(c))
    }
    fn sqrt(&self) -> Mp {
        self.unary(Float::sqrt)
    }
    fn acos(&self) -> Mp {
        self.unary(Float::acos)
    }
    fn atan2(&self, x: &Mp) -> Mp {
        Mp(self.0.clone().atan2(&x.0))
    }
    fn atan2_fast(&self, x: &Mp) -> Mp {
        debug_assert_eq!(self.0.prec(), x.0.prec(), "MPFR precisions mixed");
        Mp(atan2_reduced(&self.0, &x.0))
    }
    fn abs(&self) -> Mp {
        self.unary(Float::abs)
    }
    fn epsilon() -> Mp {
        let p = precision();
        Mp(Float::with_val(p, Float::i_exp(1, 1 - p as i32)))
    }
    fn bits() -> u32 {
        precision()
    }
    fn to_f64(&self) -> f64 {
        self.0.to_f64()
    }
    type Context = u32;
    fn context() -> u32 {
        precision()
    }
    fn in_context<R>(bits: u32, f: impl FnOnce() -> R) -> R {
        with_precision(bits, f)
    }
    fn to_text(&self) -> String {
        let digits = significant_digits(self.0.prec());
        self.0.to_string_radix(10, Some(digits))
    }
}

/// `approx` comparisons of MPFR numbers (and, through nalgebra's impls, of matrices of them),
/// with the same semantics as approx's `f64` impls: equal within an absolute `epsilon`, or
/// within `max_relative` of the larger magnitude. The defaults are the working precision's
/// ε = 2^(1−p), as `f64::EPSILON` is for f64.
impl approx::AbsDiffEq for Mp {
    type Epsilon = Mp;
    fn default_epsilon() -> Mp {
        Mp::epsilon()
    }
    fn abs_diff_eq(&self, other: &Mp, epsilon: Mp) -> bool {
        // NaN compares false, as for f64.
        (self.clone() - other.clone()).abs() <= epsilon
    }
}

impl approx::RelativeEq for Mp {
    fn default_max_relative() -> Mp {
        Mp::epsilon()
    }
    fn relative_eq(&self, other: &Mp, epsilon: Mp, max_relative: Mp) -> bool {
        if self == other {
            return true;
        }
        if self.0.is_infinite() || other.0.is_infinite() {
            return false;
        }
        let diff = (self.clone() - other.clone()).abs();
        if diff <= epsilon {
            return true;
        }
        let (a, b) = (self.abs(), other.abs());
        let largest = if a > b { a } else { b };
        diff <= largest * max_relative
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precision_is_scoped_and_restored() {
        assert_eq!(precision(), DEFAULT_PRECISION);
        with_precision(512, || {
            assert_eq!(Mp::one().0.prec(), 512);
            with_precision(113, || assert_eq!(Mp::pi().0.prec(), 113));
            assert_eq!(precision(), 512);
        });
        assert_eq!(precision(), DEFAULT_PRECISION);
    }

    /// The table-reduced atan2 against MPFR's correctly rounded one, at 256 and 1024 bits, on
    /// points all around the circle (every table angle, the branch cut at ±π, the axes, radii
    /// from 1e-3 to 1e3) and between table angles (the largest |x|, the most terms). Within
    /// 32 units of 2^-p of max(|φ|, 2^-6): the series' and the rotation's roundings (a few
    /// dozen, each ≤ half an ulp of a quantity ≤ 1, the rotation's cancellation costing up to
    /// 2^7 ulps of x but about an ulp of φ) stay well inside it (measured: 2.7 at 256 bits, 4 at
    /// 1024); a missing or wrong series term is 2^-40 or more off. At 256 bits the bound is
    /// 2^-251 ≈ 2.8e-76 of |φ|, below the 1e-70 the outputs may move.
    #[test]
    fn reduced_atan2_is_mpfrs_within_a_few_ulps() {
        for bits in [256u32, 1024] {
            with_precision(bits, || {
                // The error in units of 2^-p of max(|φ|, 2^-6).
                let mut worst = 0f64;
                let mut check = |phi: Float, radius: Float| {
                    let (mut s, mut c) = (phi.clone(), Float::new(bits));
                    s.sin_cos_mut(&mut c);
                    s *= &radius;
                    c *= &radius;
                    let fast = atan2_reduced(&s, &c);
                    let exact = s.clone().atan2(&c);
                    let scale = Float::with_val(bits, exact.abs_ref())
                        .max(&Float::with_val(bits, 1.0 / 64.0));
                    let err = Float::with_val(bits, &fast - &exact).abs() / scale;
                    let ulps = (err << bits).to_f64();
                    worst = worst.max(ulps);
                    assert!(
                        ulps <= 32.0,
                        "{bits} bits, φ = {}: {ulps} ulps, {} vs {}",
                        phi.to_f64(),
                        fast.to_f64(),
                        exact.to_f64()
                    );
                };
                let pi = Float::with_val(bits, Constant::Pi);
                for k in -210..=210 {
                    for off in [0, 1, -1, 2] {
                        // j/64 and half-way to the next table angle (± a little).
                        let mut phi = Float::with_val(bits, 2 * k + i32::from(off != 0));
                        phi >>= 7;
                        if off == 2 {
                            phi -= Float::with_val(bits, Float::i_exp(1, -40));
                        } else if off == -1 {
                            phi += Float::with_val(bits, Float::i_exp(1, -40));
                        }
                        if phi.clone().abs() >= pi {
                            continue;
                        }
                        for r in [1e-3, 1.0, 7.0, 1e3] {
                            check(phi.clone(), Float::with_val(bits, r));
                        }
                    }
                }
                // The axes, and just inside the branch cut at ±π.
                for q in 0..4 {
                    check(
                        Float::with_val(bits, &pi * q) / 2 - &pi,
                        Float::with_val(bits, 1),
                    );
                }
                let below_pi =
                    Float::with_val(bits, &pi - Float::with_val(bits, Float::i_exp(1, -100)));
                check(below_pi.clone(), Float::with_val(bits, 1));
                check(-below_pi, Float::with_val(bits, 1));
                eprintln!("{bits} bits: worst {worst} ulps");
            });
        }
    }

    #[test]
    fn approx_compares_at_the_working_precision() {
        use approx::{abs_diff_eq, relative_eq};
        with_precision(256, || {
            let one = Mp::from_int(1);
            let eps = Mp::epsilon();
            let third = Mp::from_int(1) / Mp::from_int(3);
            // 1 + ε is one ulp from 1: equal at the default ε, not at ε/2.
            let next = one.clone() + eps.clone();
            assert!(relative_eq!(next, one));
            assert!(!relative_eq!(
                next,
                one,
                epsilon = Mp::from_int(0),
                max_relative = eps.clone() / Mp::from_int(2)
            ));
            // An f64-sized error is far outside the 256-bit defaults.
            let f64_third = Mp::from_rational(&rug::Rational::from_f64(1.0 / 3.0).unwrap());
            assert!(!relative_eq!(third, f64_third));
            assert!(relative_eq!(
                third,
                f64_third,
                max_relative = Mp::from_rational(&rug::Rational::from((1, 1u64 << 52)))
            ));
            assert!(abs_diff_eq!(
                third,
                f64_third,
                epsilon = Mp::from_int(1) / Mp::from_int(1 << 30)
            ));
            assert!(!abs_diff_eq!(third, f64_third));
        });
    }
}
