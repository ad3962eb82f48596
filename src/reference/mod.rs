//! Reference precision: the MPFR scalar [`Mp`] (correctly rounded, precision chosen at run time)
//! that instantiates the same generic model, program and inverse dynamics as `f64`.

mod blocks;
mod mp;

/// The digits an MPFR float prints without loss (a fact of printing: [`crate::scalar::printing`]).
pub use crate::scalar::significant_digits;
pub use mp::{precision, with_precision, Mp, DEFAULT_PRECISION, MAX_PRECISION, MIN_PRECISION};
