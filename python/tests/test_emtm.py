"""The Python package against the emtm command: the same numbers bit for bit, labels in the
model's order, a hand derivation, errors with their codes and spans, the GIL released."""

import csv
import json
import math
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import emtm

ROOT = Path(__file__).resolve().parents[2]
PENDULUM = str(ROOT / "examples" / "pendulum.emtm")
CYCLE = str(ROOT / "examples" / "crane_cycle.emtm")
OSCILLATOR = str(ROOT / "tests" / "monte_carlo" / "oscillator.emtm")


def emtm_binary() -> str:
    binary = os.environ.get("EMTM_BIN", str(ROOT / "target" / "release" / "emtm"))
    if not os.path.exists(binary):
        pytest.skip(f"no emtm binary at {binary} (cargo build --release)")
    return binary


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [emtm_binary(), *args], cwd=ROOT, capture_output=True, text=True, check=True
    )


def read_csv(path: Path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_a_file_compiles_with_names_units_and_parameters():
    model = emtm.compile(PENDULUM, set={"m": "2 kg"})
    assert model.name == "Pendulum"
    assert model.coordinates == ["theta"]
    assert model.y_names == ["theta", "der(theta)"]
    assert model.outputs == ["x", "z"]
    assert model.units["x"] == "m"
    m = model.parameters["m"]
    assert (m.value, m.unit, m.declared_unit, m.derived) == (2.0, "kg", "kg", False)


def test_errors_carry_their_codes_spans_and_the_rendered_report():
    text = "model A {\n    param m: kg = 1 kg;\n    output y: m = lenght;\n}\n"
    with pytest.raises(emtm.CompileError) as caught:
        emtm.compile(text)
    error = caught.value
    assert error.diagnostics, error.rendered
    first = error.diagnostics[0]
    assert first["severity"] == "error"
    assert first["code"] == "unknown-name", first
    assert text.encode()[first["start"] : first["end"]] == b"lenght"
    assert (first["line"], first["column"]) == (3, 19)
    assert "lenght" in error.rendered and first["code"] in error.rendered


def test_a_run_holds_the_csv_values_bit_for_bit(tmp_path):
    csv_path = tmp_path / "cycle.csv"
    cli("run", CYCLE, "-o", str(csv_path))
    header, rows = read_csv(csv_path)
    result = emtm.compile(CYCLE).run()
    assert result.ok and len(result) == len(rows)
    names = [h.split(" [")[0] for h in header]
    assert list(result.columns) == names
    for j, name in enumerate(names):
        expected = [float(row[j]) for row in rows]
        got = result[name].tolist()
        assert got == expected, name
    assert result.units["time"] == "s"
    assert result.stats["solver"] == "dopri5" and result.stats["accepted_steps"] > 0
    assert [e["event"] for e in result.events], "the work cycle fires events"
    assert all(e["time"] in result["time"] for e in result.events)


def test_a_parquet_trajectory_reads_back_with_pyarrow(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    csv_path, parquet_path = tmp_path / "c.csv", tmp_path / "c.parquet"
    for out in (csv_path, parquet_path):
        cli("run", CYCLE, "--energy", "-o", str(out))
    table = pq.read_table(parquet_path)
    header, rows = read_csv(csv_path)
    assert table.column_names == [h.split(" [")[0] for h in header]
    for j, name in enumerate(table.column_names):
        assert table.column(name).to_pylist() == [float(r[j]) for r in rows], name
    meta = table.schema.metadata
    assert meta[b"emtm.model"] == b"CraneCycle"
    assert len(meta[b"emtm.model_fingerprint"]) == 64
    assert table.schema.field("kinetic_energy").metadata[b"unit"] == b"J"


def test_eval_labels_and_the_pendulum_mass_matrix_by_hand():
    m, l, theta = 3.0, 0.5, 0.4
    model = emtm.compile(PENDULUM, set={"m": "3 kg", "l": l})  # a number is SI
    e = model.eval(q=[theta], qd=[0.0])
    assert e.coordinates == ["theta"] and e.y_names == ["theta", "der(theta)"]
    assert abs(e.m("theta", "theta") - m * l * l) < 1e-14
    assert abs(e.f[0] + m * 9.81 * l * math.sin(theta)) < 1e-12
    assert abs(e.qdd[0] + 9.81 / l * math.sin(theta)) < 1e-12
    # The same numbers as `emtm eval`.
    out = cli("eval", PENDULUM, "--set", "m=3kg", "--set", "l=0.5m", "--at", f"q=[{theta}], qd=[0]")
    doc = json.loads(out.stdout)
    assert doc["labels"]["M_rows"] == e.coordinates
    assert doc["M"][0][0] == e.M[0, 0] and doc["f"][0] == e.f[0]


def test_samples_match_the_command_bit_for_bit(tmp_path):
    cli("run", OSCILLATOR, "--samples", "24", "--seed", "3", "--results", str(tmp_path), "--quiet")
    with open(tmp_path / "summary.json") as f:
        expected = json.load(f)
    model = emtm.compile(OSCILLATOR)
    for threads in (1, 2):
        study = model.sample(24, threads=threads, seed=3)
        assert study.summary == expected
    assert study.statistic("x_peak")["n"] == 24


def _one_shard(shard: str, results: str) -> str:
    """A shard of the oscillator's study, run in a process of its own."""
    return emtm.compile(OSCILLATOR).sample(24, seed=3, shard=shard, results=results).summary_path


def test_shards_run_in_parallel_processes_merge_to_the_single_run_bits(tmp_path):
    from concurrent.futures import ProcessPoolExecutor

    cli("run", OSCILLATOR, "--samples", "24", "--seed", "3", "--results", str(tmp_path / "one"), "--quiet")
    with ProcessPoolExecutor(max_workers=2) as pool:
        paths = list(
            pool.map(_one_shard, ["1/3", "0/3", "2/3"], [str(tmp_path / f"s{k}") for k in range(3)])
        )
    merged = tmp_path / "summary.json"
    summary = emtm.merge(paths, merged)
    assert merged.read_bytes() == (tmp_path / "one" / "summary.json").read_bytes()
    assert summary["completed"] == 24
    with pytest.raises(ValueError):
        emtm.merge([paths[0], paths[0]], tmp_path / "twice.json")
    with pytest.raises(ValueError):
        emtm.compile(OSCILLATOR).sample(24, shard="one of three")
    # A shard's table is its own: samples 8..16 of 24 for the second of three.
    pytest.importorskip("pandas")
    shard = emtm.compile(OSCILLATOR).sample(24, seed=3, shard="1/3", results=str(tmp_path / "t"))
    assert sorted(shard.samples()["sample"]) == list(range(8, 16))


def test_runs_release_the_gil():
    model = emtm.compile(PENDULUM)
    span = {}

    def work():
        span["start"] = time.perf_counter()
        model.run(t_end=3000.0, dt_out=1.0, rtol=1e-11)
        span["end"] = time.perf_counter()

    thread = threading.Thread(target=work)
    ticks = []
    thread.start()
    while thread.is_alive():
        ticks.append(time.perf_counter())
    thread.join()
    inside = [t for t in ticks if span["start"] + 0.01 < t < span["end"] - 0.01]
    assert span["end"] - span["start"] > 0.05, "the run is long enough to tell"
    # Held for the whole run, the GIL would let no tick in between.
    assert len(inside) > 100


def test_to_pandas_keeps_the_columns():
    pd = pytest.importorskip("pandas")
    result = emtm.compile(PENDULUM).run(t_end=0.1, dt_out=0.01)
    frame = result.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == list(result.columns)
    assert frame["theta"].tolist() == result["theta"].tolist()


def test_a_mistyped_path_is_a_missing_file_not_a_syntax_error():
    with pytest.raises(FileNotFoundError):
        emtm.compile(str(ROOT / "examples" / "pendlum.emtm"))
    with pytest.raises(FileNotFoundError):
        emtm.compile(ROOT / "examples" / "pendlum.emtm")


def test_bad_settings_are_value_errors():
    model = emtm.compile(PENDULUM)
    with pytest.raises(ValueError, match="rtol"):
        model.run(rtol=2.0)
    with pytest.raises(ValueError, match="solver"):
        model.run(solver="euler")
    with pytest.raises(ValueError, match="q has 2 values"):
        model.eval(q=[1.0, 2.0])
