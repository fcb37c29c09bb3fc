# The user's manual: bash scripts/docs.sh builds it into site/ (strict: any warning fails).
site_name: tmsnets
site_description: (t,m,s)-nets in base 2 with maximized toroidal minimum distance — construct, analyse, search, render
docs_dir: docs
strict: true
use_directory_urls: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.suggest
  palette:
    - scheme: default
      primary: indigo

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guides:
      - Nets and their quality: guides/nets.md
      - Searches and what they prove: guides/searches.md
      - Progressive (0,2)-sequences: guides/sequences.md
      - Rendering with Mitsuba: guides/rendering.md
      - Exporting for renderers: guides/export.md
      - File formats: guides/formats.md
      - Conventions: conventions.md
  - Reference:
      - Command line: reference/cli.md
      - Python API:
          - reference/api/index.md
          - tmsnets: reference/api/tmsnets.md
          - tmsnets.catalog: reference/api/catalog.md
          - tmsnets.engine: reference/api/engine.md
          - tmsnets.randomize: reference/api/randomize.md
          - tmsnets.discrepancy: reference/api/discrepancy.md
          - tmsnets.sequence: reference/api/sequence.md
          - tmsnets.io: reference/api/io.md
          - tmsnets.search.driver: reference/api/search.md
          - tmsnets.mitsuba: reference/api/mitsuba.md
      - Rust crate: reference/rust.md
      - Architecture: architecture.md
  - Results:
      - Best known nets: results/records.md
      - Sequence bounds and proofs: results/sequences.md
      - Experiments: results/experiments.md
      - Path tracing: results/pathtracing.md
      - "Notes: Part II (GK08)": results/gk08.md
      - Benchmark history: results/benchmark-history.md
  - Benchmarks: benchmarks.md

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            allow_inspection: false      # static analysis (griffe): the build imports neither the core nor Mitsuba
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_if_no_docstring: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            heading_level: 2
            filters: ["!^_"]
            merge_init_into_class: true

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
  - mkdocs-click
