# The documentation site: `make docs` (or `mkdocs build --strict`) builds it offline into site/.
# Needs the docs extra: pip install '.[docs]'. docs/cli.md is generated: python docs/gen_cli.py;
# docs/figures/ too (python docs/gen_figures.py, docs/gen_screenshots.py; the hook makes the
# missing ones). docs/notebooks/*.ipynb are pages too (mkdocs-jupyter, not executed here).
site_name: samm
site_description: Optimal kinematic design of parallel haptic interfaces
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false
exclude_docs: |
  *.py
hooks:
  - docs/hooks.py
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorial: tutorial.md
  - "Notebook: a study in Jupyter": notebooks/quickstart.ipynb
  - Design your own device: design-your-own.md
  - Mechanisms:
      - 3-RPR: mechanisms/rpr3.md
      - Five-bar: mechanisms/fivebar.md
      - 3-RRR: mechanisms/rrr3.md
      - 3-PRR: mechanisms/prr3.md
      - Serial 2R arm: mechanisms/serial2r.md
  - The method: method.md
  - API reference: api.md
  - Command-line reference: cli.md
  - Device firmware (C code): integration.md
  - Cluster use: cluster.md
  - Architecture: architecture.md
  - Reliability: reliability.md
theme:
  name: mkdocs
  highlightjs: false          # no script from a CDN: the site works offline
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
plugins:
  - search
  - mkdocs-jupyter:            # the example notebooks as pages, as committed (the tests run them)
      execute: true
      allow_errors: false
      include_requirejs: false
      include_source: true
      cache: false             # nothing written beside the sources
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
            filters: ["!^_"]
            extensions:
              - docs/sphinx_roles.py:SphinxRoles   # Sphinx roles and citations to Markdown
