//! CSV output: the header layout, bit-exact round trip of every number, quoting, and the
//! name-count check.

mod common;

use common::adaptive_config;
use emtm_runtime::model::Model;
use emtm_runtime::output::csv::{write_row, write_solution};
use emtm_runtime::run::RunPlan;
use emtm_runtime::solvers::{Dopri5, OutputGrid};
use emtm_runtime::test_models::HarmonicOscillator;

#[test]
fn solution_round_trips_bit_exactly() {
    let params = [2.0, 8.0, 1.0, 0.5];
    let config = adaptive_config(1e-8, 1e-10, OutputGrid::Interval(0.25));
    let solution = RunPlan::new(&HarmonicOscillator, 2.0, config)
        .with_params(&params)
        .simulate(&mut Dopri5::new());
    assert!(solution.is_complete());
    let model = HarmonicOscillator;
    let mut bytes = Vec::new();
    write_solution(
        &mut bytes,
        &model.y_names(),
        &model.output_names(),
        &solution,
    )
    .expect("writing to a Vec cannot fail");
    let text = String::from_utf8(bytes).expect("csv is UTF-8");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("time,q,der(q),energy"));

    let mut n_rows = 0;
    for (sample_idx, line) in lines.enumerate() {
        let fields: Vec<f64> = line
            .split(',')
            .map(|field| field.parse().expect("every field is a number"))
            .collect();
        let mut expected = vec![solution.times[sample_idx]];
        expected.extend_from_slice(solution.y(sample_idx).expect("sample exists"));
        expected.extend_from_slice(solution.outputs_at(sample_idx).expect("sample exists"));
        let field_bits: Vec<u64> = fields.iter().map(|value| value.to_bits()).collect();
        let expected_bits: Vec<u64> = expected.iter().map(|value| value.to_bits()).collect();
        assert_eq!(field_bits, expected_bits, "row {sample_idx}: {line}");
        n_rows += 1;
    }
    assert_eq!(n_rows, 9);
}

#[test]
fn extreme_magnitudes_use_exponents_and_round_trip() {
    let values = [1e-300, -2.5e-7, 0.1, 123456.0, 3e20, 0.0, f64::MIN_POSITIVE];
    let mut bytes = Vec::new();
    write_row(&mut bytes, 1.5, &values, &[f64::NAN]).expect("writing to a Vec cannot fail");
    let text = String::from_utf8(bytes).expect("csv is UTF-8");
    assert_eq!(
        text,
        "1.5,1e-300,-2.5e-7,0.1,123456,3e20,0,2.2250738585072014e-308,NaN\n"
    );
    for (field, value) in text.trim_end().split(',').skip(1).zip(values) {
        assert_eq!(field.parse::<f64>().map(f64::to_bits), Ok(value.to_bits()));
    }
}

#[test]
fn names_are_quoted_only_when_needed_and_counts_are_checked() {
    let params = [1.0, 1.0, 1.0, 0.0];
    let config = adaptive_config(1e-6, 1e-9, OutputGrid::Times(vec![0.0]));
    let solution = RunPlan::new(&HarmonicOscillator, 1.0, config)
        .with_params(&params)
        .simulate(&mut Dopri5::new());
    let y_names = vec!["q,1".to_string(), "say \"v\"".to_string()];
    let mut bytes = Vec::new();
    write_solution(&mut bytes, &y_names, &["energy".to_string()], &solution)
        .expect("writing to a Vec cannot fail");
    let text = String::from_utf8(bytes).expect("csv is UTF-8");
    assert_eq!(text, "time,\"q,1\",\"say \"\"v\"\"\",energy\n0,1,0,0.5\n");

    let error = write_solution(&mut Vec::new(), &y_names, &[], &solution)
        .expect_err("one output name is missing");
    assert_eq!(error.kind(), std::io::ErrorKind::InvalidInput);
}
