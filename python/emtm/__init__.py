"""emtm from Python: compile a model of a mobile machine, evaluate its equations at a state,
simulate it into numpy arrays, and run Monte-Carlo studies.

>>> import emtm
>>> model = emtm.compile("examples/pendulum.emtm", set={"m": "2 kg"})
>>> run = model.run(t_end=2.0, dt_out=0.01)
>>> run["theta"][:3]
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _emtm
from ._emtm import CompileError

__all__ = [
    "compile",
    "merge",
    "CompileError",
    "Model",
    "Parameter",
    "Result",
    "Evaluation",
    "Study",
    "__version__",
]
__version__: str = _emtm.__version__

SetValues = Mapping[str, Union[str, float, int]]


@dataclass(frozen=True)
class Parameter:
    """A parameter: its value in SI, the SI unit, the unit it was declared in, and whether it
    is computed from other parameters (and so cannot be set)."""

    name: str
    value: float
    unit: str
    declared_unit: Optional[str]
    derived: bool


@dataclass
class Result:
    """A trajectory: `columns` maps each column name (as in the CSV header, without the
    unit) to a numpy array; `units` gives each column's unit (SI for states, the declared
    unit for outputs; an enum's coding for its discrete variable)."""

    columns: Dict[str, np.ndarray]
    units: Dict[str, Optional[str]]
    events: List[Dict[str, Any]]
    stats: Dict[str, Any]
    failure: Optional[str]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __contains__(self, name: object) -> bool:
        return name in self.columns

    def __len__(self) -> int:
        return len(self.columns["time"])

    @property
    def ok(self) -> bool:
        """True if the run reached t_end or was stopped by an event."""
        return self.failure is None

    def to_pandas(self):
        """The columns as a pandas DataFrame indexed by time (needs pandas)."""
        import pandas as pd  # an optional dependency

        frame = pd.DataFrame(self.columns)
        frame.attrs["units"] = dict(self.units)
        return frame


@dataclass
class Evaluation:
    """The system at one state, in SI: M (n × n, rows and columns in `coordinates` order),
    f and q̈ (`qdd`, None where M is not positive definite) by coordinate, g by state,
    the kinetic and potential energies T and V, and the outputs."""

    t: float
    coordinates: List[str]
    states: List[str]
    y_names: List[str]
    y: np.ndarray
    M: np.ndarray
    f: np.ndarray
    g: np.ndarray
    qdd: Optional[np.ndarray]
    M_eigenvalues: Optional[np.ndarray]
    M_condition: Optional[float]
    T: float
    V: float
    outputs_si: Dict[str, float]

    def m(self, row: str, column: str) -> float:
        """The entry of M at the coordinates named `row` and `column`."""
        return float(self.M[self.coordinates.index(row), self.coordinates.index(column)])


@dataclass
class Study:
    """A Monte-Carlo study as `emtm run --samples` writes it: `summary` is `summary.json`
    parsed, `results` the directory holding it with `samples.csv` and `samples.parquet`."""

    summary: Dict[str, Any]
    results: str
    # The summary's file: `summary.json`, or `summary-shard-k-of-m.json` for a shard.
    summary_path: str = ""
    _kept: Any = field(default=None, repr=False)

    def statistic(self, name: str) -> Dict[str, Any]:
        """The statistics of the summary or random factor `name`."""
        for entry in self.summary.get("summaries", []) + self.summary.get("factors", []):
            if entry.get("name") == name:
                return entry
        raise KeyError(name)

    def samples(self):
        """The table of samples as a pandas DataFrame (needs pyarrow or pandas)."""
        import pandas as pd

        # A shard's table is named like its summary: samples-shard-k-of-m.parquet.
        summary = os.path.basename(self.summary_path) or "summary.json"
        stem = "samples" + summary[len("summary") : -len(".json")]
        try:
            return pd.read_parquet(os.path.join(self.results, stem + ".parquet"))
        except ImportError:
            return pd.read_csv(os.path.join(self.results, stem + ".csv"))


class Model:
    """A compiled model. Create it with `emtm.compile`."""

    def __init__(self, native: "_emtm.NativeModel"):
        self._native = native

    def __repr__(self) -> str:
        return f"<emtm.Model {self.name}: {len(self.coordinates)} coordinates, {len(self.states)} states>"

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def coordinates(self) -> List[str]:
        """The generalized coordinates, in the order of M's rows, f and q̈."""
        return [name for name, _ in self._native.coordinates]

    @property
    def states(self) -> List[str]:
        """The first-order states, in the order of g."""
        return [name for name, _ in self._native.states]

    @property
    def y_names(self) -> List[str]:
        """The solver state: coordinates, their rates `der(q)`, then the states."""
        return list(self._native.y_names)

    @property
    def units(self) -> Dict[str, str]:
        """The SI unit of each coordinate and state, and each output's reported unit."""
        units = dict(self._native.coordinates)
        units.update(dict(self._native.states))
        units.update(dict(self._native.outputs))
        return units

    @property
    def parameters(self) -> Dict[str, Parameter]:
        return {p[0]: Parameter(*p) for p in self._native.parameters}

    @property
    def outputs(self) -> List[str]:
        return [name for name, _ in self._native.outputs]

    def with_set(self, set: SetValues) -> "Model":
        """A copy compiled with these parameter values (as for `emtm.compile`)."""
        return Model(self._native.with_set(dict(set)))

    def eval(
        self,
        q: Optional[Sequence[float]] = None,
        qd: Optional[Sequence[float]] = None,
        x: Optional[Sequence[float]] = None,
        t: float = 0.0,
    ) -> Evaluation:
        """M, f, q̈, g, energies and outputs at a state in SI (parts not given: the initial
        state), as `emtm eval` computes them."""
        as_list = lambda v: None if v is None else [float(e) for e in np.ravel(v)]
        d = self._native.eval(as_list(q), as_list(qd), as_list(x), float(t))
        return Evaluation(**d)

    def run(
        self,
        t_end: Optional[float] = None,
        dt_out: Optional[float] = None,
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        solver: str = "dopri5",
        set: Optional[SetValues] = None,
    ) -> Result:
        """Simulate from t = 0 (times in seconds; unset settings: the model's `simulation`
        block, else emtm run's defaults). The GIL is released while it runs."""
        model = self.with_set(set) if set else self
        d = model._native.run(t_end, dt_out, rtol, atol, solver)
        return Result(**d)

    def sample(
        self,
        n: int,
        threads: Optional[int] = None,
        seed: Optional[int] = None,
        cycles: Optional[int] = None,
        t_end: Optional[float] = None,
        dt_out: Optional[float] = None,
        rtol: Optional[float] = None,
        solver: str = "dopri5",
        results: Optional[str] = None,
        shard: Optional[str] = None,
    ) -> Study:
        """Run `n` samples of the random parameters exactly as `emtm run --samples n` does
        (the same bits for any thread count). Results go to `results`, else a temporary
        directory kept as long as the Study. `shard="k/m"` runs slice k (from 0) of m of the
        samples, as `--shard k/m` does; `emtm.merge` combines the shards' summaries into the
        very summary one run over all samples writes."""
        args = ["--samples", str(int(n)), "--solver", solver]
        summary_name = "summary.json"
        if shard is not None:
            k, _, m = str(shard).partition("/")
            if not (k.isdigit() and m.isdigit()):
                raise ValueError(f"shard {shard!r}: write it as k/m with 0 <= k < m, e.g. \"0/4\"")
            args += ["--shard", f"{int(k)}/{int(m)}"]
            summary_name = f"summary-shard-{int(k)}-of-{int(m)}.json"
        for option, value in [
            ("--threads", threads),
            ("--seed", seed),
            ("--cycles", cycles),
        ]:
            if value is not None:
                args += [option, str(int(value))]
        for option, value in [("--t-end", t_end), ("--dt-out", dt_out), ("--rtol", rtol)]:
            if value is not None:
                args += [option, repr(float(value))]
        kept = None
        if results is None:
            kept = tempfile.TemporaryDirectory(prefix="emtm-samples-")
            results = kept.name
        summary_path = self._native.sample_into(results, args, summary_name)
        with open(summary_path, encoding="utf-8") as f:
            summary = json.load(f)
        return Study(
            summary=summary, results=str(results), summary_path=str(summary_path), _kept=kept
        )


def merge(
    summaries: List[Union[str, "os.PathLike[str]"]], output: Union[str, "os.PathLike[str]"]
) -> dict:
    """Combine the summaries of the shards of one run (`Study.summary_path` of each, in any
    order) into `output`, as `emtm merge` does, and return it parsed: with every shard, the
    very summary a single run over all samples writes. Raises `ValueError` when `emtm merge`
    refuses (shards of different runs, a sample twice); its message is on standard error."""
    paths = [os.fspath(p) for p in summaries]
    if _emtm.merge(paths, os.fspath(output)) != 0:
        raise ValueError(f"emtm merge refused {paths} (its message is on standard error)")
    with open(output, encoding="utf-8") as f:
        return json.load(f)


def compile(
    path_or_text: Union[str, "os.PathLike[str]"],
    model: Optional[str] = None,
    set: Optional[SetValues] = None,
) -> Model:
    """Compile a model: a path to a `.emtm` file (its imports are read relative to it) or
    the text of one (it may import the standard library only). `model` picks one when the
    file declares several; `set` gives parameter values, a string as on the command line
    (`"450 kg"`) or a number in SI. Errors raise `CompileError`, whose `diagnostics` list
    each problem's code, message and position and whose `rendered` is the report
    `emtm check` prints."""
    text = os.fspath(path_or_text)
    # A path that names no file is a mistake, not a model's text to parse.
    looks_like_path = isinstance(path_or_text, os.PathLike) or (
        "\n" not in text and text.strip().endswith(".emtm")
    )
    if looks_like_path and not os.path.isfile(text):
        raise FileNotFoundError(f"no model file {text!r}")
    return Model(_emtm.compile(text, model, dict(set) if set else None))
