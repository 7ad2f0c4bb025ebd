site_name: optitraj
site_description: Trajectory-optimization methods from the robotics literature, posed as real optimization problems, verified exactly, compared with TOPP-RA and Ruckig.
repo_name: optitraj
docs_dir: docs
site_dir: build/site
strict: true
exclude_docs: |
  notebooks/*.py
  notebooks/jupytext.toml
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - User guide:
      - Specs, solving, certifying: guide.md
      - result.json fields: result-json.md
      - Field reference: reference/index.md   # one page per case kind, scripts/field_reference.py
      - Waypoints beyond the papers: waypoints.md
      - Path timing: path_timing.md
      - Robots from a URDF: robots.md
      - Benchmarks: benchmarks.md
      - End to end: end_to_end.md
  - Reproduction of the papers:
      - Overview: reproduction.md
      - "000 power-cable robot": reproduction/000.md
      - "000 mixing control": reproduction/000_mixing.md
      - "001 6-RSS parallel robot": reproduction/001.md
      - "001 blend sweep": reproduction/001_blend_sweep.md
      - "001 geometry scan": reproduction/001_geometry_scan.md
      - "001 readings of kappa_def": reproduction/001_kappa_readings.md
      - "002 PUMA560": reproduction/002.md
      - "003 SCARA lab": reproduction/003.md
      - "004 lightweight arm": reproduction/004.md
  - Notebooks (one per paper, and a robot study):
      - "000 power-cable robot": notebooks/000_power_cable_min_time.ipynb
      - "001 6-RSS parallel robot": notebooks/001_parallel_robot_bspline.ipynb
      - "002 PUMA560": notebooks/002_puma560_polynomial.ipynb
      - "003 SCARA lab": notebooks/003_scara_lab.ipynb
      - "004 lightweight arm": notebooks/004_lightweight_arm_bezier.ipynb
      - "Franka Panda and UR5 study": notebooks/005_franka_panda_study.ipynb
  - API reference: api.md
  - Architecture: architecture.md
  - Testing and mutation testing: testing.md
  - Development notes:
      - "Waypoints: development history": dev/waypoints_history.md
hooks:
  - scripts/field_reference.py   # generates reference/<kind>.md from the case models
plugins:
  - search
  # the paired .ipynb are rendered; executed (figures included) when OPTITRAJ_DOCS_EXECUTE=true,
  # as the published site is built; the strict build in the tests renders them without running
  - mkdocs-jupyter:
      include: ["notebooks/*.ipynb"]
      execute: !ENV [OPTITRAJ_DOCS_EXECUTE, false]
      include_source: false
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            show_signature_annotations: false
            merge_init_into_class: true
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.superfences
