//! Whether a `summary.json` read back is one emtm could have written: its header sane, its
//! shard the slice `--shard k/n` gives, its sample ranges inside that slice, and every count
//! consistent with the ranges, the header and the others. `emtm merge` checks each input, so
//! a damaged or hand-edited file is refused instead of merged into plausible statistics.

use emtm_runtime::monte_carlo::runner::{
    Accumulators, MAX_FAILURES_LISTED, MAX_SAMPLES_AT_T_END_LISTED,
};
use emtm_runtime::solvers::{MIN_RTOL, SolverKind};

use crate::summary::{Header, Summary, Unit};

/// The first contradiction found in `summary`, as a sentence fragment.
pub fn check(summary: &Summary) -> Result<(), String> {
    check_header(&summary.header)?;
    let slice = slice_of(summary)?;
    let state = &summary.state;
    state.indices.check_within(slice.clone())?;
    check_against_plan(&summary.header, state)?;

    let completed = state.indices.len();
    let expected = slice.end - slice.start;
    claim("`completed`", summary.completed, completed)?;
    if summary.partial != (completed < expected) {
        return Err(format!(
            "`partial` is {} but {completed} of the {expected} samples ran",
            summary.partial
        ));
    }
    claim("`failed`", summary.failed, state.n_failed)?;
    if state.n_failed > completed {
        return Err(format!(
            "{} samples failed of the {completed} that ran",
            state.n_failed
        ));
    }
    let n_ok = completed - state.n_failed;
    check_failures(summary, state)?;
    check_value_counts(&summary.header, state, n_ok)?;
    check_warnings(summary, state, n_ok)?;
    check_work(summary, state, n_ok)
}

/// What the header says of the run itself, whatever the shard.
fn check_header(h: &Header) -> Result<(), String> {
    if h.samples == 0 {
        return Err("the run has 0 samples".into());
    }
    if h.cycles == 0 || h.plan.cycles != h.cycles {
        return Err(format!(
            "`cycles` is {} but the plan has {}",
            h.cycles, h.plan.cycles
        ));
    }
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !positive(h.t_end) || !positive(h.dt_out) || !positive(h.atol) {
        return Err("`t_end`, `dt_out` and `atol` must be finite and positive".into());
    }
    if !(MIN_RTOL..1.0).contains(&h.rtol) {
        return Err(format!("`rtol` {} is out of range", h.rtol));
    }
    if SolverKind::by_name(&h.solver).is_none() {
        return Err(format!("`solver` `{}` is not a solver", h.solver));
    }
    let is_hex = h.model_hash.len() == 64 && h.model_hash.bytes().all(|b| b.is_ascii_hexdigit());
    if !is_hex {
        return Err("`model_hash` is not a SHA-256 fingerprint".into());
    }
    let plan = &h.plan;
    units("factor_units", &h.factor_units, plan.factors.len())?;
    units("summary_units", &h.summary_units, plan.summaries.len())?;
    units("rainflow_units", &h.rainflow_units, plan.rainflows.len())?;
    if h.summary_texts.len() != plan.summaries.len() {
        return Err(format!(
            "{} `summary_texts` for {} summaries",
            h.summary_texts.len(),
            plan.summaries.len()
        ));
    }
    Ok(())
}

fn units(field: &str, units: &[Unit], expected: usize) -> Result<(), String> {
    if units.len() != expected {
        return Err(format!(
            "{} `{field}` for {expected} quantities",
            units.len()
        ));
    }
    match units
        .iter()
        .find(|u| !(u.scale.is_finite() && u.scale > 0.0))
    {
        Some(u) => Err(format!(
            "`{field}`: unit `{}` has the scale {}",
            u.text, u.scale
        )),
        None => Ok(()),
    }
}

/// The sample indices the file is responsible for: its shard's slice, or the whole run.
fn slice_of(summary: &Summary) -> Result<std::ops::Range<u64>, String> {
    let samples = summary.header.samples;
    let Some(shard) = &summary.shard else {
        return Ok(0..samples);
    };
    if shard.count == 0 || shard.index >= shard.count {
        return Err(format!(
            "shard {} of {} does not exist",
            shard.index, shard.count
        ));
    }
    let first = crate::sample::slice_start(samples, shard.index, shard.count);
    let end = crate::sample::slice_start(samples, shard.index + 1, shard.count);
    if (shard.first, shard.end) != (first, end) {
        return Err(format!(
            "shard {} of {} of {samples} samples is {first}..{end}, not {}..{}",
            shard.index, shard.count, shard.first, shard.end
        ));
    }
    Ok(first..end)
}

/// The statistics have the quantities, thresholds and classes the plan declares: merging
/// them into the empty statistics of the plan checks all of it.
fn check_against_plan(h: &Header, state: &Accumulators) -> Result<(), String> {
    let mut empty =
        Accumulators::new(&h.plan).map_err(|e| format!("the plan is not valid: {e}"))?;
    empty
        .merge(state)
        .map_err(|e| format!("the statistics do not match the plan: {e}"))
}

/// The listed failures: the first `min(failed, 1000)` by index, each a sample that ran, in
/// a cycle that exists.
fn check_failures(summary: &Summary, state: &Accumulators) -> Result<(), String> {
    let listed = state.failures.len() as u64;
    let expected = state.n_failed.min(MAX_FAILURES_LISTED as u64);
    if listed != expected {
        return Err(format!(
            "{listed} failures are listed for {} failed samples",
            state.n_failed
        ));
    }
    if summary.failures != state.failures {
        return Err("`failures` differ from the statistics' own list".into());
    }
    sorted_members("failure", state.failures.iter().map(|f| f.index), state)?;
    match state
        .failures
        .iter()
        .find(|f| f.cycle == 0 || f.cycle > summary.header.cycles)
    {
        Some(f) => Err(format!(
            "sample {} failed in cycle {} of {}",
            f.index, f.cycle, summary.header.cycles
        )),
        None => Ok(()),
    }
}

/// Each summary saw one value per completed sample, each per-sample factor one, each
/// per-cycle factor one per cycle; a histogram counts the summary's finite values.
fn check_value_counts(h: &Header, state: &Accumulators, n_ok: u64) -> Result<(), String> {
    for (spec, stats) in h.plan.summaries.iter().zip(&state.summaries) {
        let values = stats.n().saturating_add(stats.n_non_finite());
        if values != n_ok {
            return Err(format!(
                "summary `{}` has {values} values for {n_ok} completed samples",
                spec.name
            ));
        }
    }
    for ((spec, stats), histogram) in h
        .plan
        .summaries
        .iter()
        .zip(&state.summaries)
        .zip(&state.histograms)
    {
        if let Some(histogram) = histogram
            && histogram.total() != stats.n()
        {
            return Err(format!(
                "the histogram of `{}` counts {} of its {} values",
                spec.name,
                histogram.total(),
                stats.n()
            ));
        }
    }
    let per_cycle = n_ok
        .checked_mul(u64::from(h.cycles))
        .ok_or("the counts overflow")?;
    for (factor, stats) in h.plan.factors.iter().zip(&state.factors) {
        let expected = if factor.per_cycle { per_cycle } else { n_ok };
        let values = stats.n().saturating_add(stats.n_non_finite());
        if values != expected {
            return Err(format!(
                "factor `{}` has {values} values where {n_ok} completed samples drew {expected}",
                factor.name
            ));
        }
    }
    Ok(())
}

/// Warning counts: of declared events, at most one per completed sample, as reported.
fn check_warnings(summary: &Summary, state: &Accumulators, n_ok: u64) -> Result<(), String> {
    let declared = &summary.header.warning_events;
    for (event, &n) in &state.warned_samples {
        if !declared.iter().any(|w| &w.event == event) {
            return Err(format!("warnings of `{event}`, which has no `warn` action"));
        }
        if n > n_ok {
            return Err(format!(
                "event `{event}` warned in {n} of {n_ok} completed samples"
            ));
        }
    }
    let reported: Vec<(&str, u64)> = summary
        .warnings
        .iter()
        .map(|w| (w.event.as_str(), w.samples))
        .collect();
    let recorded: Vec<(&str, u64)> = declared
        .iter()
        .map(|w| {
            let n = state.warned_samples.get(&w.event).copied().unwrap_or(0);
            (w.event.as_str(), n)
        })
        .collect();
    if reported != recorded {
        return Err("`warnings` differ from the statistics' counts".into());
    }
    Ok(())
}

/// The solver work reported is the statistics' own; cycles and samples that ran to `t_end`
/// are among the completed ones.
fn check_work(summary: &Summary, state: &Accumulators, n_ok: u64) -> Result<(), String> {
    let w = &summary.work;
    let pairs = [
        ("steps", w.steps, state.n_steps),
        ("rejected_steps", w.rejected_steps, state.n_rejected_steps),
        ("rhs_evaluations", w.rhs_evaluations, state.n_rhs_evals),
        (
            "jacobian_evaluations",
            w.jacobian_evaluations,
            state.n_jacobian_evals,
        ),
        (
            "lu_decompositions",
            w.lu_decompositions,
            state.n_lu_decompositions,
        ),
        ("events", w.events, state.n_events),
        (
            "cycles_at_t_end",
            w.cycles_at_t_end,
            state.n_cycles_at_t_end,
        ),
        (
            "samples_at_t_end",
            w.samples_at_t_end,
            state.n_samples_at_t_end,
        ),
    ];
    for (field, reported, recorded) in pairs {
        claim(&format!("`work.{field}`"), reported, recorded)?;
    }
    if w.first_samples_at_t_end != state.samples_at_t_end {
        return Err("`work.first_samples_at_t_end` differs from the statistics' list".into());
    }
    let cycles = u64::from(summary.header.cycles);
    let n_cycles = n_ok.checked_mul(cycles).ok_or("the counts overflow")?;
    if state.n_cycles_at_t_end > n_cycles {
        return Err(format!(
            "{} cycles ran to t_end of the {n_cycles} cycles of the completed samples",
            state.n_cycles_at_t_end
        ));
    }
    let n = state.n_samples_at_t_end;
    let listed = state.samples_at_t_end.len() as u64;
    // Summaries written before the samples were recorded have neither count nor list.
    let recorded = n > 0 || listed > 0;
    if recorded
        && (n > n_ok
            || n > state.n_cycles_at_t_end
            || n.saturating_mul(cycles) < state.n_cycles_at_t_end
            || listed != n.min(MAX_SAMPLES_AT_T_END_LISTED as u64))
    {
        return Err(format!(
            "{n} samples ({listed} listed) are said to have the {} cycles that ran to t_end",
            state.n_cycles_at_t_end
        ));
    }
    sorted_members(
        "sample that ran to t_end",
        state.samples_at_t_end.iter().copied(),
        state,
    )
}

/// `indices` strictly increasing, each a sample that ran.
fn sorted_members(
    what: &str,
    indices: impl Iterator<Item = u64>,
    state: &Accumulators,
) -> Result<(), String> {
    let mut previous = None;
    for index in indices {
        if previous.is_some_and(|p| p >= index) {
            return Err(format!("the {what} list is not in increasing order"));
        }
        if !state.indices.contains(index) {
            return Err(format!("{what} {index} is not among the samples that ran"));
        }
        previous = Some(index);
    }
    Ok(())
}

fn claim(field: &str, stated: u64, actual: u64) -> Result<(), String> {
    if stated == actual {
        Ok(())
    } else {
        Err(format!(
            "{field} is {stated}, but the statistics hold {actual}"
        ))
    }
}
