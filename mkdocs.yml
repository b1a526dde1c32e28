# The documentation site: `mkdocs build` (into site/) or `mkdocs serve`. strict: a link to a
# missing page or file fails the build (test cli:docs-site). Pages: docs/index.md lists them.
site_name: calidem
site_description: Calibration of DEM contact parameters (EEPA) of cohesive bulk solids against lab tests
docs_dir: docs
site_dir: site
strict: true
theme:
  name: readthedocs
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
nav:
  - Home: index.md
  - Physics: physics.md
  - Virtual lab tests: lab-tests.md
  - Calibration: calibration.md
  - Cluster: cluster.md
  - Results: results.md
  - Results index: results-index.md
  - Figures: figures.md
  - File formats: file-formats.md
  - Performance: performance.md
  - Reliability: reliability.md
  - Commands: commands.md
