"""The GIL is released while the core computes: another Python thread keeps running."""

import threading
import time

import maglev_design as md
from conftest import ROOT


def sweep(points: int) -> md.Problem:
    text = (ROOT / "problems" / "tr06_emsland_concrete.toml").read_text()
    text = text.replace(
        "sweep = { kmh_from = 50.0, kmh_to = 500.0, points = 46 }",
        f"sweep = {{ kmh_from = 100.0, kmh_to = 500.0, points = {points} }}",
    )
    return md.Problem.from_toml(text, "sweep")


def test_a_second_thread_runs_while_a_sweep_computes():
    problem = sweep(200)
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.02)
    start = time.perf_counter()
    result = problem.run()
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    assert len(result.cases) == 400
    # Holding the GIL, the counter could not tick at all during the call; released, it ticks
    # about once a millisecond. Ask for a tenth of that, so a loaded machine cannot fail it.
    assert len(during) >= max(3, 0.1 * (end - start) / 0.001), (len(during), end - start)


def test_progress_reaches_the_callback():
    events = []
    result = sweep(20).run(progress=events.append)
    cases = [e for e in events if e["kind"] == "case"]
    assert len(cases) == len(result.cases) == 40
    assert sorted(e["done"] for e in cases) == list(range(1, 41))
    assert all(e["total"] == 40 for e in cases)


def test_an_exception_in_the_callback_is_raised_after_the_run():
    def fail(event):
        raise KeyError("from the callback")

    try:
        sweep(4).run(progress=fail)
    except KeyError as e:
        assert "from the callback" in str(e)
    else:
        raise AssertionError("the callback's exception was swallowed")
