# The documentation site: `mkdocs build --strict -d /tmp/site` (Debian's mkdocs 1.4).
# Every page of docs/ is listed in nav; scripts/check-links.py checks that and every link's
# file and #anchor (mkdocs 1.4 checks page links only).
site_name: dilatancy
site_description: A 2D discrete-element engine and sweep service for the dilatancy of frictional granular materials under oscillatory shear
docs_dir: docs
theme:
  name: mkdocs
markdown_extensions:
  - toc:
      permalink: false
  - tables
  - fenced_code
nav:
  - Home: index.md
  - Architecture: architecture.md
  - The model and its conventions: model.md
  - Running the engine (dilatancy-run): running.md
  - The sweep service: service.md
  - Clusters and offline nodes: clusters.md
  - The web page: page.md
  - The Python client: python.md
  - The REST API: api.md
  - Reproducing the paper: reproducing.md
  - Adaptive sweeps: adaptive.md
  - Presets and what accuracy costs: presets.md
  - Performance and benchmarks: performance.md
  - Performance log: performance-log.md
  - Testing: testing.md
  - Extending: extending.md
