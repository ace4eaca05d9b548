"""Benchmarks a reviewer can trust: suites of problems x planners x seeds, with the paper's metrics."""
