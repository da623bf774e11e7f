"""The solver runs with the GIL released: two Python threads run two models at once.

Each run's wall-clock interval is taken inside the module, where it runs
without the GIL (Result.wall_interval, on the clock of time.monotonic()).
Had the module kept the GIL, the two intervals could not overlap at all,
whatever the machine's load; released, they do. No timing threshold.
"""

import threading
import time

import fchps


def test_two_runs_in_two_threads_overlap():
    results = [None, None]
    spans = [None, None]
    start = threading.Barrier(2)

    def work(k):
        start.wait()
        t0 = time.monotonic()
        results[k] = fchps.run("sim1", set={"run.t_end_s": 200})
        spans[k] = (t0, time.monotonic())

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = (r.wall_interval for r in results)
    # The intervals lie within the threads' own measurements (the same clock) ...
    for (s0, s1), (r0, r1) in zip(spans, ((a0, a1), (b0, b1))):
        assert s0 <= r0 < r1 <= s1
    # ... and each run started before the other ended.
    assert a0 < b1 and b0 < a1, ((a0, a1), (b0, b1))
    # Both ran the same model to the same result (no state shared between the runs).
    assert results[0].ok and results[1].ok
    assert results[0].summary["soc_final"] == results[1].summary["soc_final"]
    assert results[0].summary["steps"] == results[1].summary["steps"]
