# The waa documentation site: `make docs` builds it into site/ (strictly: a broken link, a missing page,
# an unknown `waa` flag in an example or a warning of any kind fails the build); tests/test_docs.py runs
# the same build in `make test`. Everything builds offline: no web fonts, no plugin that downloads.
site_name: waa — World Action Agent
site_description: A harness in which vision-language models pilot a simulated robot arm inside a visual action workspace.
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  README-front-door.md

theme:
  name: material
  font: false            # system fonts: nothing is fetched from Google Fonts
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.suggest
  palette:
    - scheme: default
      toggle: {icon: material/brightness-4, name: Dark mode}
    - scheme: slate
      toggle: {icon: material/brightness-7, name: Light mode}

plugins:
  - search               # the client-side index is built here and shipped with the site
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]      # this checkout's waa (read statically by griffe; nothing is imported)
          options:
            docstring_style: google
            docstring_options:      # the code's docstrings group related arguments ("minimum, maximum: ...")
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
            heading_level: 2

hooks:
  - scripts/docs/mkdocs_hooks.py   # generated pages (tools, CLI, paper configs, results); `waa` commands checked

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight:
      anchor_linenums: false
  - pymdownx.inlinehilite
  - pymdownx.snippets:   # include a shipped file verbatim (never a copy); a missing one fails the build
      base_path: [.]
      check_paths: true
  - pymdownx.tabbed:
      alternate_style: true

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Guide:
      - Piloting with your model: models.md
      - The workspace: workspace.md
      - Skills and evolution: skills.md
      - The Canvas-GUI: gui.md
      - Distillation: distillation.md
      - Demonstrations out (LeRobot, Rerun): export.md
  - Evaluation:
      - Running waa eval: evaluation.md
      - Reproducing the paper: reproducing/index.md
      - The paper's conditions: reproducing/configs.md
  - Data:
      - Episode folders: episode-format.md
      - Sharing traces safely: sharing.md
  - Results:
      - results/index.md
      - Scripted expert: results/scripted-expert.md
      - Speed and costs: results/speed-and-costs.md
  - Reference:
      - Architecture: architecture.md
      - Tools: reference/tools.md
      - Command line: reference/cli.md
      - API:
          - reference/api/index.md
          - waa.world.base: reference/api/world.md
          - waa.tools: reference/api/tools.md
          - waa.episode.config: reference/api/episode-config.md
          - waa.traces.reader: reference/api/traces-reader.md
          - waa.traces.recorded: reference/api/traces-recorded.md
