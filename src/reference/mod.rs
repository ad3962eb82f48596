//! Reference precision: the MPFR scalar [`Mp`] (correctly rounded, precision chosen at run time)
//! that instantiates the same generic model, program and inverse dynamics as `f64`.

mod mp;

pub use mp::{
    precision, significant_digits, with_precision, Mp, DEFAULT_PRECISION, MAX_PRECISION,
    MIN_PRECISION,
};
