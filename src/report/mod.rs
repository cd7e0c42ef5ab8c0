//! Rendering results for people (text tables) and programs (JSON objects), to any writer.
//! Nothing here opens files or decides exit codes.

pub mod analysis_text;
pub mod compare_text;
pub mod format;
pub mod plot;
pub mod riccati_text;
pub mod synth_text;
