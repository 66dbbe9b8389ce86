//! Integration tests of the SAVGS processes live in `tests/`; this crate has
//! no library code of its own.
