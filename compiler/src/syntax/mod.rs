//! Parsing: `grammar.pest` and its conversion into the owned [`crate::ast`].
