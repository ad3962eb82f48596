//! The scalar abstraction: every equation of the crate is written once over [`Real`], and
//! instantiated with `f64` (fast path, [`float`]) and [`crate::reference::Mp`] (MPFR reference
//! path).
//!
//! Parameters never pass through an `f64` on their way into a scalar: they are exact
//! [`Decimal`]s ([`decimal`]: kept as the text the user wrote), turned into exact rationals,
//! and rounded once, correctly, to the scalar's precision (spec/04-numerics.md §4.2). Numbers
//! leave as loss-free text ([`printing`]).

pub mod decimal;
pub mod float;
pub mod fraction;
pub mod printing;

pub(crate) use decimal::dec;
pub use decimal::{quote_number, Decimal, DecimalError, DecimalLimits};
pub use float::f64_of_fraction;
pub use fraction::{gcd, lowest, lowest_terms};
pub use printing::{push_shortest, push_shortest_bytes, significant_digits};

use nalgebra::Scalar;
use num_traits::{One, Zero};
use rug::Rational;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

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
    /// `self.atan2(x)` within a few units in the last place, not necessarily correctly
    /// rounded: the angles of y_n at the reference precisions (spec/04-numerics.md §4.6),
    /// where MPFR's correctly rounded `atan2` is a third of a sample. By default `atan2`.
    fn atan2_fast(&self, x: &Self) -> Self {
        self.atan2(x)
    }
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
    /// Appends [`Real::to_text`] to a byte buffer (the CSV's lines; f64 formats in place).
    fn push_text_bytes(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(self.to_text().as_bytes());
    }
    /// A word that determines [`Real::to_text`]: two values with the same key print the same
    /// text (f64: its bits; `None` where no word does, as for MPFR values), so a writer may
    /// copy a repeated value's text instead of printing it again.
    fn text_key(&self) -> Option<u64> {
        None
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
    /// `self ·= rhs`.
    fn mul_assign_ref(&mut self, rhs: &Self) {
        *self *= rhs.clone();
    }
    /// [`Real::add_mul`], the product rounded into `scratch` (any number; a kernel keeps one
    /// across its calls, so that the reference path reaches no per-thread state per product).
    fn add_mul_with(&mut self, a: &Self, b: &Self, scratch: &mut Self) {
        let _ = scratch;
        self.add_mul(a, b);
    }
    /// [`Real::sub_mul`] with a kept `scratch`, as [`Real::add_mul_with`].
    fn sub_mul_with(&mut self, a: &Self, b: &Self, scratch: &mut Self) {
        let _ = scratch;
        self.sub_mul(a, b);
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
