# The documentation site: `mkdocs build --strict` (installed by the dev or docs extra).
site_name: morf-drake
site_description: Adaptive CPG-based locomotion control as Drake Diagrams
docs_dir: docs
site_dir: site
use_directory_urls: false
theme:
  name: mkdocs
  highlightjs: false  # no CDN: the site works offline
nav:
  - Home: index.md
  - Getting started: getting_started.md
  - Concepts: concepts.md
  - Mechanisms and equations: mechanisms.md
  - Scenario reference: scenario_reference.md
  - Command-line reference: cli_reference.md
  - API reference:
      - Mechanisms: api/systems.md
      - Robots: api/robots.md
      - Gaits and runner: api/composing.md
      - Scenarios and runs: api/scenarios.md
      - Studies: api/studies.md
      - Learning: api/learning.md
      - Figures and replays: api/viz.md
      - Run monitor: api/monitor.md
  - Background:
      - Architecture: architecture.md
      - Robots: robots.md
      - Studies: studies.md
      - Reproduction scoreboard: reproduction.md
      - Learning: learning.md
      - Motor-layer modules: modules.md
      - Meshcat and replays: viz.md
      - Performance: performance.md
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
# Sphinx roles in docstrings (:func:`x`) rendered as cross-references (docs_gen).
hooks:
  - morf_drake/docs_gen.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_options:
              warn_missing_types: false  # the types are in the signatures or the text
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            show_signature_annotations: true
            separate_signature: true
