//! Reference interpreter over a tape.
