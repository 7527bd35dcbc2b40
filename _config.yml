# Jupyter Book 1.x configuration. The book's root is the repository root.
title: "Quadcopter dynamics from Arnold's operator"
author: The quadlib authors
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [_build, .venv, .pytest_cache, .hypothesis, "**.ipynb_checkpoints", README.md, CHANGELOG.md, tests, benchmarks, derivations, quadlib, tools, grading]

execute:
  execute_notebooks: cache
  raise_on_error: true
  timeout: 600
  stderr_output: show

parse:
  myst_enable_extensions:
    - amsmath
    - dollarmath
    - colon_fence
    - deflist
    - substitution

bibtex_bibfiles:
  - references.bib

html:
  use_repository_button: false
  home_page_in_navbar: true

repository:
  url: ""
  path_to_book: ""

latex:
  latex_engine: xelatex  # Unicode in the prose (°, →, Greek) and FreeSerif (Debian's fonts-freefont-otf)
  latex_documents:
    targetname: book.tex

sphinx:
  recursive_update: true
  extra_extensions:
    - sphinx_exercise
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  local_extensions:
    paper_eqno: book/_ext
    offline_mathjax: book/_ext
    notebook_download: book/_ext
    script_dedupe: book/_ext
    lab_links: book/_ext
    pdf_edition: book/_ext
    student_edition: book/_ext  # make student: the book without solutions (off here)
    book_version: book/_ext
  config:
    math_numfig: false
    myst_heading_anchors: 3  # links to sections, such as [the design](lqr.md#the-design)
    bibtex_reference_style: author_year
    nb_merge_streams: true
    nb_render_markdown_format: myst  # Markdown outputs (display.prose) get $math$, as in JupyterLab
    nb_ipywidgets_js: {}  # widget cells are for Jupyter; the static book loads no widget JS from a CDN
    html_static_path: [book/_ext/static]
    html_css_files: [quadbook.css]  # code cells wrap long lines rather than clip them
    html_context:
      default_mode: light  # an empty default makes the theme log a console error
    napoleon_numpy_docstring: true
    napoleon_google_docstring: false
    napoleon_use_param: false
    napoleon_use_rtype: false
    napoleon_preprocess_types: false
    autodoc_member_order: bysource
    autodoc_typehints: none
    # numpydoc types ("ndarray, shape (N, 12)") are descriptions, not cross-references
    nitpick_ignore_regex:
      - [py:class, ".*"]
      - [py:obj, ".*"]
    suppress_warnings: []
    # The PDF edition (make pdf): Debian's TeX Live only, makeindex rather than xindy.
    latex_use_xindy: false
    latex_additional_files: [book/_ext/latex/bbm.sty, book/_ext/latex/quadbook.sty]
    latex_show_urls: "no"
    latex_elements:
      papersize: a4paper
      pointsize: 10pt
      extraclassoptions: openany,oneside  # read on screens and tablets: no blank pages before chapters
      fncychap: ""
      preamble: \usepackage{quadbook}
