"""Shared test settings: Hypothesis runs derandomised so CI is reproducible."""

from hypothesis import settings

settings.register_profile("pierguard", derandomize=True, deadline=None, max_examples=300, print_blob=True)
settings.load_profile("pierguard")
