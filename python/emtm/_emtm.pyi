"""Type stub of emtm's native module (the Rust half of the package)."""

from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

__version__: str

class CompileError(Exception):
    """The model has errors."""

    rendered: str
    """The report `emtm check --color never` prints."""
    diagnostics: List[Dict[str, Any]]
    """Each diagnostic: code, severity, message, file, start, end (byte offsets), line,
    column (from 1), label, help, notes."""

class NativeModel:
    @property
    def name(self) -> str: ...
    @property
    def coordinates(self) -> List[Tuple[str, str]]: ...
    @property
    def states(self) -> List[Tuple[str, str]]: ...
    @property
    def y_names(self) -> List[str]: ...
    @property
    def parameters(self) -> List[Tuple[str, float, str, Optional[str], bool]]: ...
    @property
    def outputs(self) -> List[Tuple[str, str]]: ...
    @property
    def set_arguments(self) -> List[str]: ...
    def with_set(self, set: Mapping[str, Union[str, float, int]]) -> "NativeModel": ...
    def eval(
        self,
        q: Optional[Sequence[float]] = None,
        qd: Optional[Sequence[float]] = None,
        x: Optional[Sequence[float]] = None,
        t: float = 0.0,
    ) -> Dict[str, Any]: ...
    def run(
        self,
        t_end: Optional[float] = None,
        dt_out: Optional[float] = None,
        rtol: Optional[float] = None,
        atol: Optional[float] = None,
        solver: str = "dopri5",
    ) -> Dict[str, Any]: ...
    def sample_into(
        self, results: Union[str, PathLike[str]], args: List[str], summary_name: str
    ) -> str: ...

def compile(
    path_or_text: str,
    model: Optional[str] = None,
    set: Optional[Mapping[str, Union[str, float, int]]] = None,
) -> NativeModel: ...

def merge(summaries: List[Union[str, PathLike[str]]], output: Union[str, PathLike[str]]) -> int: ...
