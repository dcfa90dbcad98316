"""Shared by the benchmark scripts: median wall time over repeats."""
import statistics
import time


def median_time(fn, repeats):
    """Median seconds of `repeats` calls of fn, and fn's last value."""
    times, value = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), value
