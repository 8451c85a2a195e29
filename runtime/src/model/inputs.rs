//! The inputs of a model's code, typed: what the user sets ([`Inputs`]) and what the code
//! reads ([`Prepared`]), laid out as [`InputLayout`] says.
//!
//! ```text
//!   Inputs    [params (n_params) | discrete values (n_discrete)]
//!   Prepared  [params (n_params) | discrete values (n_discrete) | derived (n_derived)]
//! ```
//!
//! The derived values are what the model computes from the inputs alone (a compiled model's
//! hoisted parameter expressions). [`super::Model::prepare_into`] turns inputs into the
//! prepared vector once per parameter set and again after every change of a discrete value, in
//! a buffer that keeps its size, so preparing never allocates after the first time.

use std::ops::{Deref, Range};

/// Where each part of a model's input vector sits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct InputLayout {
    /// The user's parameters, first.
    pub n_params: usize,
    /// The discrete values (modes), after the parameters, one per
    /// [`super::Model::discrete_vars`] entry.
    pub n_discrete: usize,
    /// The values computed from the inputs alone, last (only in [`Prepared`]).
    pub n_derived: usize,
}

impl InputLayout {
    /// Length of [`Inputs`]: the parameters and the discrete values.
    pub fn n_inputs(&self) -> usize {
        self.n_params + self.n_discrete
    }

    /// Length of [`Prepared`].
    pub fn n_prepared(&self) -> usize {
        self.n_inputs() + self.n_derived
    }

    /// The parameters' positions.
    pub fn params(&self) -> Range<usize> {
        0..self.n_params
    }

    /// The discrete values' positions.
    pub fn discrete(&self) -> Range<usize> {
        self.n_params..self.n_inputs()
    }

    /// The derived values' positions (in [`Prepared`]).
    pub fn derived(&self) -> Range<usize> {
        self.n_inputs()..self.n_prepared()
    }
}

/// A model's inputs as the user sets them: the parameters, then the discrete values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inputs {
    /// `[params | discrete]`.
    values: Vec<f64>,
    n_params: usize,
}

impl Inputs {
    /// The parameters `params` with the discrete values `discrete`: the one place the input
    /// vector is put together. [`super::Model::inputs`] gives a model's parameters its
    /// initial discrete values.
    pub fn new(params: &[f64], discrete: impl IntoIterator<Item = f64>) -> Inputs {
        let mut values = params.to_vec();
        values.extend(discrete);
        Inputs {
            values,
            n_params: params.len(),
        }
    }

    /// The user's parameters.
    pub fn params(&self) -> &[f64] {
        &self.values[..self.n_params]
    }

    /// The user's parameters, to set (a drawn sample, a `--set`).
    pub fn params_mut(&mut self) -> &mut [f64] {
        &mut self.values[..self.n_params]
    }

    /// The discrete values.
    pub fn discrete(&self) -> &[f64] {
        &self.values[self.n_params..]
    }

    /// The discrete values, to set (an event's `assign`).
    pub fn discrete_mut(&mut self) -> &mut [f64] {
        &mut self.values[self.n_params..]
    }

    /// `[params | discrete]` as one slice.
    pub fn as_slice(&self) -> &[f64] {
        &self.values
    }
}

/// The vector a model's code reads: its [`Inputs`] followed by the values derived from them
/// ([`super::Model::prepare_into`]). It dereferences to that slice, which every evaluation
/// method of [`super::Model`] takes as `p`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prepared {
    values: Vec<f64>,
}

impl Prepared {
    /// Lay out `inputs` for `layout`, and return them with the derived slots for the model to
    /// fill. Reuses the buffer: after the first call with a layout it does not allocate.
    /// Parameters or discrete values that `inputs` lacks for `layout` are NaN (as are the
    /// derived slots until the model writes them), so a vector of the wrong shape gives NaN
    /// results rather than a read out of bounds.
    pub fn write(&mut self, layout: &InputLayout, inputs: &Inputs) -> (&[f64], &mut [f64]) {
        self.values.clear();
        self.values.resize(layout.n_prepared(), f64::NAN);
        let n_params = inputs.params().len().min(layout.n_params);
        self.values[..n_params].copy_from_slice(&inputs.params()[..n_params]);
        let n_discrete = inputs.discrete().len().min(layout.n_discrete);
        let discrete = layout.discrete().start;
        self.values[discrete..discrete + n_discrete]
            .copy_from_slice(&inputs.discrete()[..n_discrete]);
        let (inputs, derived) = self.values.split_at_mut(layout.n_inputs());
        (inputs, derived)
    }

    /// The whole vector.
    pub fn as_slice(&self) -> &[f64] {
        &self.values
    }
}

impl Deref for Prepared {
    type Target = [f64];

    fn deref(&self) -> &[f64] {
        &self.values
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prepared_lays_out_params_discrete_and_derived() {
        let layout = InputLayout {
            n_params: 2,
            n_discrete: 1,
            n_derived: 2,
        };
        assert_eq!(
            (layout.params(), layout.discrete(), layout.derived()),
            (0..2, 2..3, 3..5)
        );
        let inputs = Inputs::new(&[1.0, 2.0], [3.0]);
        assert_eq!(inputs.as_slice(), &[1.0, 2.0, 3.0]);
        let mut prepared = Prepared::default();
        let (given, derived) = prepared.write(&layout, &inputs);
        assert_eq!(given, &[1.0, 2.0, 3.0]);
        derived.copy_from_slice(&[4.0, 5.0]);
        assert_eq!(prepared.as_slice(), &[1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn inputs_of_another_shape_leave_nan_not_a_short_vector() {
        let layout = InputLayout {
            n_params: 2,
            n_discrete: 1,
            n_derived: 0,
        };
        let mut prepared = Prepared::default();
        let _ = prepared.write(&layout, &Inputs::new(&[1.0], []));
        assert_eq!(prepared.len(), 3);
        assert_eq!(prepared[0], 1.0);
        assert!(prepared[1].is_nan() && prepared[2].is_nan());
    }
}
