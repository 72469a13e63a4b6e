site_name: tenstack
site_description: Design and analysis of stacked planar tensegrity mechanisms
docs_dir: docs
site_dir: site
strict: true
hooks:
  - docs/hooks.py
exclude_docs: |
  make_visuals.py
  hooks.py
  notebooks/*.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
  palette:
    primary: blue grey
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.arithmatex:
      generic: true
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorial (the paper, step by step): tutorial.md
  - Notebook tutorial: notebook.md
  - How-to:
      - Design files: howto/design-files.md
      - Sweeps on a Dask cluster: howto/dask.md
      - The explorer: howto/explorer.md
      - MuJoCo export: howto/mujoco.md
      - Jupyter displays: howto/jupyter.md
  - The model's assumptions: assumptions.md
  - API reference:
      - tenstack: reference/index.md
      - model: reference/model.md
      - analysis: reference/analysis.md
      - statics: reference/statics.md
      - design: reference/design.md
      - io: reference/io.md
      - plotting: reference/plotting.md
      - paper: reference/paper.md
