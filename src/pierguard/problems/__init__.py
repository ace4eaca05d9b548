"""Planning problems: a map, end points and a clearance; validation and seeded sampling."""

from pierguard.problems.problem import DEFAULT_CLEARANCE, Problem

__all__ = [
    "DEFAULT_CLEARANCE",
    "Problem",
    "sample_problems",
]


def __getattr__(name: str):
    if name == "sample_problems":  # on first use: the sampler's imports (SciPy's ndimage) cost most of a second
        from pierguard.problems.generate import sample_problems

        globals()[name] = sample_problems
        return sample_problems
    raise AttributeError(f"module 'pierguard.problems' has no attribute {name!r}")
