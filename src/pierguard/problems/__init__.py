"""Planning problems: a map, end points and a clearance; validation and seeded sampling."""

from pierguard.problems.generate import sample_problems
from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem

__all__ = [
    "DEFAULT_CLEARANCE",
    "Problem",
    "sample_problems",
]
