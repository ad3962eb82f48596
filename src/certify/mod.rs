//! The certificate of a model (spec/04-numerics.md §4.4): every certified property measured
//! now, with its tolerance and reason ([`mod@certificate`]), and its rendering as Markdown and
//! HTML ([`certificate_render`]). What it measures comes from [`crate::analysis`].

pub mod certificate;
pub mod certificate_render;

pub use certificate::{certificate, Certificate, ForceLaw, Property};
