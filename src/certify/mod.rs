//! The certificate of a model (spec/04-numerics.md §4.4): every certified property measured
//! now, with its tolerance and reason, computed once and shown by every part that needs it
//! ([`mod@certificate`]: the pipeline; [`property`], [`properties`], [`energy`], [`program`],
//! [`force_law`], [`force_programs`], [`mod@closed_loop`]: its parts), and its rendering as
//! Markdown ([`certificate_render`]) and HTML ([`certificate_html`]). What it measures comes
//! from [`crate::analysis`]; the application layer (`src/app/report.rs`) resolves the input
//! and words the commands it quotes.

pub mod certificate;
pub mod certificate_html;
pub mod certificate_render;
pub mod closed_loop;
pub mod energy;
pub mod force_law;
pub mod force_programs;
pub mod gait_map;
pub mod program;
pub mod properties;
pub mod property;

pub use certificate::{certificate, Certificate, CommandTexts, ForceLaw, Property};
