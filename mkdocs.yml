site_name: robodyn
site_description: "Robot dynamics for Python: ETH Zurich's Robot Dynamics course as fast, checked software."
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
  palette:
    primary: indigo
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Conventions: conventions.md
  - "Kinematics (L1-L4)":
      - "Rotations and transforms (L1-L2)": spatial.md
      - "Robot models": model.md
      - "Kinematics and Jacobians (L2-L3, exercise 1a-1b)": kinematics.md
      - "Kinematic control and IK (L4, exercise 1c)": control.md
  - "Dynamics (L5-L6)":
      - "Multi-body dynamics (L5, exercise 2a)": dynamics.md
      - "The lecture's routes": dynamics_routes.md
      - "Projected Newton-Euler": dynamics_projected_newton_euler.md
      - "Lagrange II": dynamics_lagrange.md
      - "Symbolic dynamics": dynamics_symbolic.md
      - "Simulation": sim.md
  - "Legged robots (L7)":
      - "Whole-body control (hierarchical QP)": wbc.md
  - "Rotorcraft (L8-L10, exercise 4)": rotorcraft.md
  - "Fixed-wing (L11-L13, exercise 5)": fixedwing.md
  - "Seeing it":
      - "Plots and 3D viewer": viewer.md
  - Benchmarks: benchmarks.md
  - Robustness: robustness.md
  - Architecture: architecture.md
  - "The joint interface": joints.md
  - "API reference":
      - api/index.md
      - api/spatial.md
      - api/model.md
      - api/kinematics.md
      - api/dynamics.md
      - api/control.md
      - api/sim.md
      - api/rotorcraft.md
      - api/fixedwing.md
      - api/viz.md
exclude_docs: |
  api/*.py
hooks:
  - docs/api/_hooks.py
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/api/_doctest_blocks.py:DoctestBlocks
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
