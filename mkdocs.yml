site_name: jaxtaxi
site_description: A differentiable JAX simulator for aircraft taxi ride-comfort design studies
docs_dir: docs
strict: true
exclude_docs: |
  hooks/
theme:
  name: material
  features: [navigation.sections, content.code.copy]
nav:
  - Home: index.md
  - Using jaxtaxi: commands.md
  - The model: model.md
  - Solver choice: solver.md
  - Case files: cases.md
  - Comfort check: comfort.md
  - Results files: results.md
  - Design-study sweeps: sweeps.md
  - Design studies by gradient: fit.md
  - Errors and interrupts: errors.md
  - Performance: performance.md
  - Architecture: architecture.md
  - Studies:
      - Flat-spot resonance: studies/flat_spot_resonance.ipynb
      - The paper reproduced: studies/paper_reproduction.ipynb
      - What the modelling choices do: studies/physics_effects.ipynb
      - Response magnitudes on the runway presets: studies/runway_magnitudes.ipynb
      - Damping fit: studies/damping_fit.ipynb
      - Strut tuning: studies/strut_tuning.ipynb
      - Sensitivity study: studies/sensitivity_study.ipynb
  - API:
      - Simulation: api/simulation.md
      - Model: api/model.md
      - Runway: api/runway.md
      - Comfort: api/comfort.md
      - Studies: api/studies.md
      - Nastran and results files: api/files.md
hooks:
  - docs/hooks/studies.py
plugins:
  - search
  - mkdocs-jupyter:
      execute: false
      include: ["*.ipynb"]
      include_source: true
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
