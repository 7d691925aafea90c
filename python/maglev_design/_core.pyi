"""Type stubs of the compiled core (`maglev_design._core`). Use the `maglev_design` package;
these are the calls it makes."""

from collections.abc import Callable
from typing import Any, Optional

import numpy as np

__version__: str

class ProblemError(ValueError):
    """Bad input: the problem was refused. `key` is the key path (`guideway.span_m`), `value`
    the value given, `allowed` what is allowed; `kind` is one of unknown-key, missing, invalid,
    conflict, syntax, read. Parts a kind has not are None."""

    kind: str
    file: str
    key: Optional[str]
    value: Optional[str]
    allowed: Optional[str]

class NumericalError(RuntimeError):
    """A computation failed: no steady state, a non-finite result, a failed QP."""

class InternalError(RuntimeError):
    """The core panicked: a bug, raised as an exception rather than aborting Python."""

class Problem:
    """A problem file's content, validated by the library's reader."""

    @staticmethod
    def load(path: str) -> Problem:
        """Reads and validates a problem file."""
    @staticmethod
    def from_toml(text: str, file: str = "<text>", stem: str = "problem") -> Problem:
        """Validates a problem given as TOML text."""
    @staticmethod
    def from_dict(data: dict[str, Any], stem: str = "problem") -> Problem:
        """Validates a problem given as a dict with a problem file's keys."""
    def to_toml(self) -> str:
        """The problem as TOML text."""
    @property
    def file(self) -> str:
        """The file as given (`<dict>`, `<text>` when built in Python)."""
    @property
    def stem(self) -> str:
        """The problem's short name."""
    @property
    def is_design(self) -> bool:
        """Whether the problem has a `[design]` table."""
    def run(
        self,
        progress: Optional[Callable[[dict[str, Any]], Any]] = None,
        replay_dir: Optional[str] = None,
    ) -> RunResult:
        """Runs the problem with the GIL released."""

class RunResult:
    """What a run computed."""

    def summary_json(self) -> str:
        """The exact text of summary.json."""
    def histories(self) -> list[dict[str, Any]]:
        """The time histories: `source`, `case`, `coupling`, `speed_kmh`, `crossing_samples`
        and float64 arrays (see `maglev_design.History`)."""
    def design_record(self) -> Optional[dict[str, Any]]:
        """`variable_names`, `variables` (evaluations × variables), `seconds`, and per load
        case `speeds_kmh` and one evaluations × speeds array per quantity."""
    def write_report(self, dir: str) -> str:
        """Writes every output into `dir`, as the command line does."""

def _panic_for_tests() -> None:
    """Panics inside the core, for the tests of the panic guard."""
