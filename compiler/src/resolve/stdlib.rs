//! The standard library: `.emtm` sources under `stdlib/`, embedded in the compiler so that a
//! model's `use std.NAME;` works the same everywhere.

/// (module name, source) for every library module.
const MODULES: &[(&str, &str)] = &[
    (
        "std.driveline",
        include_str!("../../../stdlib/driveline.emtm"),
    ),
    (
        "std.hydraulics",
        include_str!("../../../stdlib/hydraulics.emtm"),
    ),
    (
        "std.mechanics",
        include_str!("../../../stdlib/mechanics.emtm"),
    ),
    ("std.soil", include_str!("../../../stdlib/soil.emtm")),
];

pub fn source(name: &str) -> Option<&'static str> {
    MODULES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

pub fn names() -> Vec<&'static str> {
    MODULES.iter().map(|(n, _)| *n).collect()
}

/// Every module with its source, for the test that compiles the whole library.
pub fn all() -> &'static [(&'static str, &'static str)] {
    MODULES
}
