"""Shared fixtures: the repository's shipped problems and the command-line binary."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PROBLEMS = sorted((ROOT / "problems").glob("*.toml"))


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `maglev-design` binary: $MAGLEV_DESIGN_BIN, or the release build (built if absent)."""
    given = os.environ.get("MAGLEV_DESIGN_BIN")
    if given:
        return Path(given)
    binary = ROOT / "target" / "release" / "maglev-design"
    if not binary.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "maglev-design"], cwd=ROOT, check=True
        )
    return binary


def run_cli(cli: Path, problem: Path, out: Path) -> subprocess.CompletedProcess:
    """`maglev-design run problem --out out --quiet`."""
    return subprocess.run(
        [str(cli), "run", str(problem), "--out", str(out), "--quiet"],
        capture_output=True,
        text=True,
    )
