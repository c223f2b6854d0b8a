site_name: orelift
site_description: Ore particle motion in a laterally vibrating deep-sea mining riser
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - The model: model.md
  - Verification and validation: verification.md
  - The paper's studies: paper.md
  - Turbulent dispersion: dispersion.md
  - Regime atlas: atlas.md
  - The whole riser (1-D): riser.md
  - Performance: performance.md
  - API reference:
      - Running a case: api/simulate.md
      - Configuration: api/config.md
      - Sweeps: api/sweep.md
      - Regimes and the atlas: api/atlas.md
      - Wall load and wear: api/wear.md
      - The swarm: api/swarm.md
      - The whole riser: api/riser.md
      - Studies and the paper: api/paper.md
      - Validation: api/validation.md
  - Contributing: contributing.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
