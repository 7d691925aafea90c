"""A design study from Python: the optimum, its status, the multipliers and the record of
evaluations as numpy arrays, with progress."""

import numpy as np
import pytest

import maglev_design as md
from conftest import ROOT


@pytest.fixture(scope="module")
def design():
    events = []
    d = md.load(ROOT / "problems" / "tr06_ride_rigid.toml").optimise(progress=events.append)
    return d, events


def test_the_optimum_and_its_status(design):
    d, _ = design
    assert d.status in {"converged", "stalled", "iteration-limit", "infeasible"}
    assert d.status == d.result.to_dict()["design"]["status"]
    assert d.feasible == d.result.to_dict()["design"]["feasible_on_dense_grid"]
    bounds = d.summary["bounds"]
    for key, value in d.optimum.items():
        lo, hi = bounds[key]
        assert lo - 1e-9 <= value <= hi + 1e-9, key
    assert d.optimum_values.shape == (len(d.variable_names),)
    assert list(d.optimum_values) == [d.optimum[k] for k in d.variable_names]


def test_the_multipliers_as_arrays(design):
    d, _ = design
    m = d.multipliers
    n = len(d.summary["multipliers"])
    assert n > 0
    for k in ("constraint", "case", "speed_kmh", "value", "objective_per_limit", "active"):
        assert m[k].shape == (n,), k
    assert m["value"].dtype == np.float64 and m["active"].dtype == np.bool_
    assert set(m["constraint"]) == {c["quantity"] for c in d.summary["constraints"]}


def test_the_record_of_evaluations(design):
    d, _ = design
    r = d.record
    n = d.summary["evaluations"]
    nv = len(r["variable_names"])
    assert r["variables"].shape[1] == nv == 4
    # The record holds every distinct design evaluated (repeats come from the cache).
    assert 0 < r["variables"].shape[0] <= n
    assert r["seconds"].shape == (r["variables"].shape[0],)
    assert set(r["cases"]) == {c["name"] for c in d.summary["cases"]}
    for name, case in r["cases"].items():
        speeds = case["speeds_kmh"]
        for q, values in case.items():
            if q != "speeds_kmh":
                assert values.shape == (r["variables"].shape[0], len(speeds)), (name, q)
    # The objective at the optimum is in the record: a_w at the worst speed.
    aw = r["cases"]["baseline"]["comfort_wk_rms_m_s2"].max(axis=1)
    assert np.min(np.abs(aw - d.objective)) < 1e-12


def test_progress_reports_sqp_iterations(design):
    _, events = design
    its = [e for e in events if e["kind"] == "iteration"]
    assert its, "no iteration reported"
    assert all(e["name"] == "comfort_wk_rms_m_s2" and e["unit"] == "m/s²" for e in its)
    assert all(np.isfinite(e["objective"]) for e in its)


def test_every_limit_and_bound_carries_its_source(design):
    d, _ = design
    text = (ROOT / "problems" / "tr06_ride_rigid.toml").read_text()
    assert set(d.summary["bound_sources"]) == set(d.summary["bounds"])
    for key, source in d.summary["bound_sources"].items():
        assert source and source in text.replace('\\"', '"'), key
    for c in d.summary["constraints"]:
        assert c["source"] and c["source"] in text.replace('\\"', '"'), c["quantity"]
