//! Physical units and dimensions.
