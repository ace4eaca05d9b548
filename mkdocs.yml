# The documentation site: mkdocs build --strict (tests/docs/test_site.py builds it; the tutorials' blocks are run
# by tests/docs/test_tutorials.py). pip install -e ".[docs]", then mkdocs serve.
site_name: PierGuard
site_description: Fast, safe, collision-free 3D path planning for underwater robots inspecting coastal piers.
docs_dir: docs
exclude_docs: |
  hooks.py
  griffe_roles.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
hooks:
  - docs/hooks.py
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details
  - mkdocs-click
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/griffe_roles.py:SphinxRoles
            show_attribute_values: false
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_submodules: false
            merge_init_into_class: true
            show_if_no_docstring: false
            heading_level: 2
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - tutorials/index.md
      - From a scan to a mission: tutorials/scan-to-mission.md
      - Inspect a pier and fly it: tutorials/inspect-and-fly.md
      - Plan between two points: tutorials/plan-between-points.md
      - The Python API: tutorials/python-api.md
      - Benchmark your own planner: tutorials/benchmark-your-planner.md
      - Train a heuristic: tutorials/train-a-heuristic.md
  - Concepts:
      - concepts/index.md
      - The world and its clearance: concepts/world-and-clearance.md
      - The contact rule: concepts/contact-rule.md
      - What PierGuard adds to the paper: concepts/beyond-the-paper.md
      - The safety protocol: concepts/safety.md
      - Maps of real size: concepts/real-size.md
      - The architecture: concepts/architecture.md
  - CLI reference: cli.md
  - API reference:
      - api/index.md
      - Registries: registries.md
      - world: api/world.md
      - collision: api/collision.md
      - problems: api/problems.md
      - search: api/search.md
      - sampling: api/sampling.md
      - planners: api/planners.md
      - heuristic: api/heuristic.md
      - inspection: api/inspection.md
      - mission: api/mission.md
      - sim: api/sim.md
      - bench: api/bench.md
      - viz: api/viz.md
  - Results:
      - Current results: results.md
      - How the benchmarks are run: concepts/benchmark-method.md
      - The benchmark scripts: benchmark-scripts.md
      - Results history: results-history.md
  - Project:
      - Contributing: contributing.md
      - Changelog: changelog.md
