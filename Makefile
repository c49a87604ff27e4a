# The two commands of the README:
#   make book   set everything up, execute every chapter, build the HTML
#   make test   set everything up, run the tests
# and, for readers who want other parameters:
#   make chapter NAME=mdp PARAMS="-p n_seeds 3"

PYTHON ?= python3
# One BLAS thread per process: the work is spread over processes (joblib), and
# nested BLAS threads oversubscribe the two cores.
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-stamp

.PHONY: book html test chapter benchmark clean help browser-check

help:
	@echo "make book      execute every chapter (papermill) and build _build/html"
	@echo "make book PROFILE=paper   the same with the paper-scale parameters of tools/profiles.yml"
	@echo "make test      run the test suite"
	@echo "make chapter NAME=mdp PARAMS=\"-p n_seeds 3\"   rerun one chapter with other parameters"
	@echo "make benchmark run the benchmarks (ratios against a peer, printed)"
	@echo "make browser-check  open every page of the built book in headless Chromium and check it"

# The environment is rebuilt when the pinned requirements or the package metadata change.
$(STAMP): requirements.txt pyproject.toml
	@$(PYTHON) -c 'import sys; v = sys.version_info; sys.exit(0 if v >= (3, 11) else "Python >= 3.11 is needed, found %d.%d" % v[:2])'
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

# PROFILE=paper: every chapter with the paper-scale parameters of tools/profiles.yml
book: $(STAMP)
	$(PY) tools/execute_chapters.py $(if $(PROFILE),--profile $(PROFILE))
	$(MAKE) html

# Render the executed notebooks in _build/src; warnings are errors.
RENDER := $(VENV)/bin/jupyter-book build _build/src --path-output . --all --warningiserror --keep-going
html: $(STAMP)
	$(RENDER)
	@echo "The book is at file://$(CURDIR)/_build/html/index.html"

# The tests keep their own numba cache: the learners are compiled for each domain's step
# function they are handed, and a cache index that names the tests' own step functions,
# shared with the chapters' processes, can fail when saved beside them ("underlying
# object has vanished", numba issues 2956 and 9348; seen when tests and a chapter ran at once).
test: $(STAMP)
	NUMBA_CACHE_DIR=$(CURDIR)/_build/numba-cache-tests $(PY) -m pytest

# One chapter, then the pages that combine every chapter's results (the summary
# and the preface), then the HTML. One plain command, so that make hands a
# SIGTERM straight to it (a shell in between would die and leave it running),
# and no $(MAKE) here: a line naming it runs even under `make -n`.
chapter: $(STAMP)
	@test -n "$(NAME)" || { echo 'usage: make chapter NAME=mdp PARAMS="-p n_seeds 3"'; exit 1; }
	$(PY) tools/execute_chapters.py --render $(NAME) $(PARAMS)

# Open every page of _build/html in headless Chromium (installed with apt-get when
# missing): raw TeX, images that do not load, nan/np.float64(/Traceback in outputs,
# broken internal links, requests outside the build. Screenshots in _build/screens.
browser-check: $(STAMP)
	$(PY) tools/browser_check.py

benchmark: $(STAMP)
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf _build
