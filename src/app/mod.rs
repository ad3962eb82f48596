//! The application layer: one file per command, the only code that resolves the front end's
//! input ([`input::InputOptions`]), draws progress, words a flag in a message and maps an
//! error to the exit status (README "Command line"). Below it the library takes typed specs
//! and returns typed results; its errors name the parameter (the table's key), and this layer
//! says which flag or file set it. `cli/` parses arguments and calls these; the Python package
//! calls these or the typed library directly.

pub mod compare;
pub mod config;
pub mod drift;
pub mod export;
pub mod golden;
pub mod input;
pub mod output;
pub mod plot;
pub mod progress;
pub mod report;
pub mod simulate;
pub mod status;
pub mod sweep;
pub mod walk;
