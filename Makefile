# One-command set-up: every target builds .venv from requirements.lock first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: help venv python-version student autograder grade grade-all test book lab codegen check-codegen bench notebooks browser latex pdf readme-screenshot lock clean format-chapters mutate

help:
	@echo "make test      create .venv from requirements.lock and run the whole test suite"
	@echo "make book      create .venv and build the HTML book into _build/html (warnings fail)"
	@echo "make lab       open JupyterLab; chapters in book/ open as notebooks (jupytext)"
	@echo "make notebooks build the book and copy the executed chapters to _build/notebooks/*.ipynb"
	@echo "make format-chapters  rewrite the chapters in the layout a JupyterLab save writes"
	@echo "make mutate    apply deliberate mistakes to a copy of the code and report which tests catch each"
	@echo "make pdf       build the whole book as one PDF, _build/latex/book.pdf (as root it installs Debian's TeX Live)"
	@echo "make codegen   regenerate quadlib/_generated.py from derivations/"
	@echo "make bench     run the benchmark scripts in benchmarks/"
	@echo "make readme-screenshot  docs/book-home.png from the rendered-book test's screenshot (after make test)"
	@echo "make student   the student edition: _build/student/{html,book.pdf,notebooks} (no solutions)"
	@echo "make autograder  one Gradescope autograder per graded chapter, _build/autograder/ (Otter-Grader)"
	@echo "make grade SUBMISSION=path/to/<chapter>.ipynb  grade a notebook locally (no Docker)"
	@echo "make grade-all grade the instructor's, untouched and planted-wrong notebooks of every graded chapter"
	@echo "make lock      re-resolve requirements.lock from pyproject.toml (needs the network)"

venv: $(STAMP)

# quadlib and the book need Python 3.11 or newer (tested: 3.11).
python-version:
	@$(PYTHON) -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null || { \
	  echo "Python 3.11 or newer is needed; $(PYTHON) is $$($(PYTHON) -V 2>&1). Run make PYTHON=python3.11 (or newer)."; exit 1; }

$(STAMP): requirements.lock pyproject.toml | python-version
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -r requirements.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	$(BIN)/python -c "import matplotlib.pyplot"  # Matplotlib's font cache: paid once here, not in a timed test
	touch $(STAMP)

# JupyterLab opens the MyST chapters as notebooks (jupytext) with MyST rendering (jupyterlab-myst);
# the settings live in lab/overrides.json. tests/test_lab.py starts the server with this same line.
LAB_FLAGS := --LabApp.app_settings_dir=$(CURDIR)/lab --config=$(CURDIR)/lab/jupyter_server_config.py $(if $(filter 0,$(shell id -u)),--allow-root)

test: $(STAMP) browser latex
	$(BIN)/python -m pytest -n 2 --dist loadgroup --durations=25

# The chapters missing from the execution cache run two at a time first; the build then reads them.
book: $(STAMP)
	$(BIN)/python tools/execute_chapters.py --jobs 2
	$(BIN)/jupyter-book build . -W -n --keep-going

lab: $(STAMP)
	$(BIN)/jupyter lab $(LAB_FLAGS) book/

format-chapters: $(STAMP)
	$(BIN)/python -m tests.test_jupytext_roundtrip --fix

codegen: $(STAMP)
	$(BIN)/python -m derivations.codegen

check-codegen: $(STAMP)
	$(BIN)/python -m derivations.codegen --check

notebooks: book
	mkdir -p _build/notebooks
	cp _build/html/_sources/book/*.ipynb _build/notebooks/
	@echo "executed notebooks in _build/notebooks/ (also linked from each page's download menu)"

browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	  else echo "chromium is missing: install Debian's chromium to run the rendered-book test"; fi; }

# The student edition, from the execution cache of the instructor's book (tools/student.py).
student: $(STAMP) latex
	$(BIN)/python tools/execute_chapters.py --jobs 2
	$(BIN)/python -m tools.student

autograder: $(STAMP)
	$(BIN)/python -m tools.grading autograder

grade: $(STAMP)
	@test -n "$(SUBMISSION)" || { echo "usage: make grade SUBMISSION=path/to/<chapter>.ipynb (after make autograder)"; exit 1; }
	$(BIN)/python -m tools.grading grade $(SUBMISSION)

grade-all: $(STAMP)
	GRADE_ALL=1 $(BIN)/python -m pytest -q tests/test_grading.py

mutate: $(STAMP)
	$(BIN)/python benchmarks/mutations.py

# The PDF edition: Debian's TeX Live (xelatex, FreeSerif), installed as root like chromium.
LATEX_DEBS := texlive-latex-recommended texlive-latex-extra texlive-fonts-recommended texlive-xetex \
              texlive-plain-generic latexmk fonts-freefont-otf tex-gyre lmodern poppler-utils
latex:
	@command -v xelatex >/dev/null 2>&1 && command -v latexmk >/dev/null 2>&1 && command -v pdftotext >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(LATEX_DEBS) >/dev/null; \
	  else echo "the LaTeX toolchain is missing: install Debian's $(LATEX_DEBS) for the PDF edition"; fi; }

# Executes nothing when the HTML book was built first (same execution cache); then the HTML
# pages link the PDF from their download menu.
pdf: $(STAMP) latex
	@command -v xelatex >/dev/null 2>&1 || { echo "make pdf needs xelatex (see above)"; exit 1; }
	$(BIN)/python tools/execute_chapters.py --jobs 2
	$(BIN)/jupyter-book build . --builder pdflatex
	@if [ -d _build/html ]; then $(BIN)/jupyter-book build . >/dev/null && echo "_build/html/book.pdf: linked from every page"; fi
	@echo "the PDF edition: _build/latex/book.pdf"

# The README's picture: the top of the home page as the rendered-book test saw it.
SHOT := _build/screenshots/book__intro.png
readme-screenshot:
	@test -f $(SHOT) || { echo "$(SHOT) is missing: run make test first (tests/test_book.py writes it)"; exit 1; }
	$(BIN)/python tools/readme_screenshot.py $(SHOT) docs/book-home.png

bench: $(STAMP)
	@for f in benchmarks/bench_*.py; do echo "== $$f"; $(BIN)/python $$f || exit 1; done

lock:
	rm -rf .lockenv
	$(PYTHON) -m venv .lockenv
	.lockenv/bin/python -m pip install --quiet -e ".[book,test]"
	.lockenv/bin/python -m pip freeze --exclude-editable > requirements.lock
	rm -rf .lockenv

clean:
	rm -rf _build .pytest_cache .hypothesis
