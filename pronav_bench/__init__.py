"""Benchmarks: suites of worlds, closed-loop runs of every controller, reports and perf."""
