# Jupyter Book 1 configuration. The book is built from _build/src, where
# tools/execute_chapters.py has placed every chapter already executed by
# papermill; Jupyter Book itself never executes anything.
title: "HIRL, reproduced"
author: "The HIRL reproduction team"
copyright: "2026"
only_build_toc_files: true

execute:
  execute_notebooks: "off"

bibtex_bibfiles:
  - references.bib

html:
  home_page_in_navbar: true
  use_download_button: true

sphinx:
  # tools/hirl_sphinx.py: MathJax served from the build (no CDN), plumbing code
  # folded, figures numbered as in the paper, the front page's build time. The
  # path is relative to this file's copy in _build/src.
  local_extensions:
    hirl_sphinx: ../../tools
  config:
    bibtex_reference_style: author_year
    nb_merge_streams: true
    nb_output_stderr: remove   # progress bars and kernel chatter go to the build log, not the page
    html_show_copyright: false
    suppress_warnings: ["mystnb.unknown_mime_type"]
    myst_enable_extensions: ["dollarmath", "amsmath", "colon_fence", "deflist"]
