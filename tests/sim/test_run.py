"""The run's set-up: the keywords of simulate and the Scenario they fill stay one list with one set of defaults."""

import dataclasses
import inspect

from pierguard.sim.run import Scenario, simulate


def test_scenario_holds_simulates_keywords_with_the_same_defaults():
    keywords = {name: p.default for name, p in inspect.signature(simulate).parameters.items()
                if p.kind is inspect.Parameter.KEYWORD_ONLY and name not in ("rng", "progress")}
    fields = {f.name: f.default for f in dataclasses.fields(Scenario)}
    assert keywords == fields
