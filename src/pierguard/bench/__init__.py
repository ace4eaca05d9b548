"""Benchmarks a reviewer can trust: suites of problems x planners x seeds, with the paper's metrics."""

from pierguard.bench.builtins import BUILTINS, builtin_problem
from pierguard.bench.reference import estimate_optimum, reference_optimum
from pierguard.bench.runner import run_suite
from pierguard.bench.suite import Suite, SuiteError

__all__ = [
    "BUILTINS",
    "Suite",
    "SuiteError",
    "builtin_problem",
    "estimate_optimum",
    "reference_optimum",
    "run_suite",
]
