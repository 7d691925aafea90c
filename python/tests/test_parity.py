"""Every shipped problem gives the same numbers through Python as through the CLI's JSON, to
the last bit, and the same report."""

import json
import shutil
import tomllib

import pytest

import maglev_design as md
from conftest import PROBLEMS, ROOT, run_cli


@pytest.mark.parametrize("problem", PROBLEMS, ids=lambda p: p.stem)
def test_the_same_numbers_as_the_cli(problem, cli, tmp_path):
    out = tmp_path / "cli"
    # A design study replays its shipped evaluations on both sides (the optimiser itself is
    # tested in test_design.py): the parity here is of everything else.
    shipped = ROOT / "reports" / problem.stem
    replay = shipped if (shipped / "evaluations.jsonl").exists() else None
    if replay is not None:
        out.mkdir(parents=True)
        shutil.copy(replay / "evaluations.jsonl", out / "evaluations.jsonl")
    o = run_cli(cli, problem, out)
    # 3: a design study with no feasible design (the steel suspension study); it still
    # writes its summary.
    assert o.returncode in (0, 3), o.stderr
    expected = json.loads((out / "summary.json").read_text())
    result = md.load(problem).run(replay_dir=replay)
    # dict equality compares every float exactly: the JSON text is the core's, and both
    # parse it with the same shortest round-trip representation.
    assert result.to_dict() == expected
    assert result.to_json() == (out / "summary.json").read_text()
    cases = expected["cases"]
    assert [dict(c) for c in result.cases] == cases
    for c, e in zip(result.cases, cases):
        for key, value in e.items():
            if isinstance(value, float):
                assert isinstance(c[key], float) and c[key] == value


def test_write_report_writes_what_the_cli_writes(cli, tmp_path):
    problem = next(p for p in PROBLEMS if p.stem == "report_baseline")
    out = tmp_path / "cli"
    assert run_cli(cli, problem, out).returncode == 0
    written = md.load(problem).run().write_report(tmp_path / "py")
    assert written == tmp_path / "py"
    names = sorted(p.name for p in out.iterdir())
    assert sorted(p.name for p in written.iterdir()) == names
    assert "report.html" in names and "summary.json" in names
    for name in names:
        assert (written / name).read_bytes() == (out / name).read_bytes(), name


@pytest.mark.parametrize(
    "stem", ["tr06_emsland_concrete", "yang_wu_sprung_mass", "tr06_concrete_rough_line"]
)
def test_a_dict_with_the_files_keys_is_the_same_problem(stem):
    path = next(p for p in PROBLEMS if p.stem == stem)
    data = tomllib.loads(path.read_text())
    from_file = md.load(path).run().to_dict()
    from_dict = md.Problem.from_dict(data, stem)
    assert from_dict.run().to_dict() == from_file
    # to_toml gives a problem file that reads back as the same problem.
    again = md.Problem.from_toml(from_dict.to_toml(), stem)
    assert tomllib.loads(again.to_toml()) == data
    assert again.run().to_dict() == from_file


def test_to_toml_of_a_loaded_file_is_its_text():
    path = next(p for p in PROBLEMS if p.stem == "tr06_emsland_steel")
    assert md.load(path).to_toml() == path.read_text()


def test_a_saved_notebook_problem_runs_from_the_cli(cli, tmp_path):
    data = tomllib.loads(next(p for p in PROBLEMS if p.stem == "tr06_emsland_concrete").read_text())
    del data["analysis"]["sweep"]
    data["analysis"]["speeds_kmh"] = [200.0, 300.0]
    data["vehicle"]["secondary_damping_ratio"] = 0.2
    problem = md.Problem.from_dict(data, "notebook")
    saved = problem.save(tmp_path / "notebook.toml")
    o = run_cli(cli, saved, tmp_path / "out")
    assert o.returncode == 0, o.stderr
    assert json.loads((tmp_path / "out" / "summary.json").read_text()) == problem.run().to_dict()
