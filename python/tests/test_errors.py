"""Bad input raises ProblemError (a ValueError) naming the key; a numerical failure raises
NumericalError (a RuntimeError); a panic in the core raises InternalError, not an abort. The
bad inputs are the CLI suite's own (tests/bad_inputs.json, kept equal to tests/cli.rs)."""

import json
import tomllib

import pytest

import maglev_design as md
from conftest import ROOT

SUITE = json.loads((ROOT / "tests" / "bad_inputs.json").read_text())


@pytest.mark.parametrize("case", SUITE, ids=[c["name"] for c in SUITE])
def test_the_cli_suite_raises_problem_error_naming_the_key(case):
    with pytest.raises(md.ProblemError) as info:
        md.Problem.from_toml(case["text"], "bad")
    e = info.value
    assert isinstance(e, ValueError)
    assert case["names"] in str(e), str(e)
    assert e.kind in {"unknown-key", "missing", "invalid", "conflict", "syntax"}
    assert e.file == "<text>"
    if e.kind in {"unknown-key", "missing", "invalid"}:
        # The key is the path named in the message, and the message says what is allowed.
        assert e.key and f"`{e.key}`" in str(e)
        assert e.allowed
    if e.kind == "invalid":
        assert e.value is not None


@pytest.mark.parametrize("case", SUITE, ids=[c["name"] for c in SUITE])
def test_the_same_input_as_a_dict_gets_the_same_message(case):
    try:
        data = tomllib.loads(case["text"])
    except tomllib.TOMLDecodeError:
        pytest.skip("not TOML: no dict form")
    with pytest.raises(md.ProblemError) as as_text:
        md.Problem.from_toml(case["text"], "bad")
    with pytest.raises(md.ProblemError) as as_dict:
        md.Problem.from_dict(data, "bad")
    assert str(as_dict.value).replace("<dict>", "<text>") == str(as_text.value)


def test_a_missing_file_is_a_problem_error(tmp_path):
    with pytest.raises(md.ProblemError) as info:
        md.load(tmp_path / "absent.toml")
    assert info.value.kind == "read" and "absent.toml" in str(info.value)


def test_a_value_with_no_toml_form_names_its_key():
    with pytest.raises(md.ProblemError) as info:
        md.Problem.from_dict({"guideway": {"span_m": object()}})
    assert info.value.key == "guideway.span_m"


def test_optimising_a_problem_without_design_names_the_missing_table():
    with pytest.raises(md.ProblemError) as info:
        md.load(ROOT / "problems" / "tr06_emsland_concrete.toml").optimise()
    assert info.value.key == "design"


def test_no_steady_state_raises_numerical_error():
    text = (
        (ROOT / "problems" / "report_baseline.toml")
        .read_text()
        .replace("primary_damping_ratio = 0.10", "primary_damping_ratio = 0.0")
        .replace("secondary_damping_ratio = 0.25", "secondary_damping_ratio = 0.0")
        .replace('coupling = "both"', 'coupling = "uncoupled"')
    )
    problem = md.Problem.from_toml(text, "undamped")
    with pytest.raises(md.NumericalError) as info:
        problem.run()
    assert isinstance(info.value, RuntimeError)
    assert "steady" in str(info.value)


def test_a_panic_in_the_core_is_an_exception():
    with pytest.raises(md.InternalError) as info:
        md._core._panic_for_tests()
    assert "bug" in str(info.value) and isinstance(info.value, RuntimeError)
