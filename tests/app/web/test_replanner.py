"""The coalescing re-planner: newest wins, results never go backwards, errors reported."""

import threading

from chainfold.app.web.design.replanner import Replanner


def _collect():
    published, errors = [], []
    return (
        published,
        errors,
        (lambda r, g: published.append((r, g))),
        (lambda e, g: errors.append((str(e), g))),
    )


def test_a_burst_is_coalesced_to_the_first_and_the_newest():
    gate = threading.Event()
    computed = []

    def compute(job):
        computed.append(job)
        if job == 1:
            gate.wait(5)
        return job * 10

    published, errors, publish, on_error = _collect()
    r = Replanner(compute, publish, on_error)
    r.request(1)
    while not computed:
        pass
    for job in (2, 3, 4):  # arrive while job 1 is computing
        r.request(job)
    gate.set()
    assert r.wait_idle(5)
    r.stop()
    assert computed == [1, 4]
    assert published == [(10, 1), (40, 4)]
    assert r.stats.dropped == 2 and errors == []


def test_an_error_of_the_newest_request_is_reported():
    def compute(job):
        raise ValueError(f"bad {job}")

    published, errors, publish, on_error = _collect()
    r = Replanner(compute, publish, on_error)
    r.request("a")
    assert r.wait_idle(5)
    r.stop()
    assert published == [] and errors == [("bad a", 1)]


def test_busy_is_reported_around_work():
    states = []
    published, errors, publish, on_error = _collect()
    r = Replanner(lambda j: j, publish, on_error, on_busy=states.append)
    r.request(1)
    assert r.wait_idle(5)
    r.stop()
    assert states[0] is True and published == [(1, 1)]
