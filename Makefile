# Executable companion to Sinou (2022). `make figures` and `make test` create the
# environment (.venv, from environment.txt) themselves when it is missing or stale.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
KERNEL := airfoil-delay
STAMP  := $(VENV)/.installed
NOTEBOOKS := $(sort $(wildcard notebooks/[0-9]*.ipynb))
# Notebooks run at once by make figures / update-notebooks (each its own single-threaded kernel),
# and test workers of make test / test-fast (pytest-xdist, one test file or notebook per worker).
JOBS   ?= 2
PYTEST := MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -n $(JOBS) --dist loadfile

.PHONY: help venv figures update-notebooks test test-fast book explorer bench anchors errata clean distclean

help:
	@echo "make figures          run every notebook headlessly: figures/, data/computed/"
	@echo "make test             unit tests, regression of published numbers, nbval, the book and the explorer in a browser"
	@echo "make test-fast        unit tests, regression and doctests, no notebook executed"
	@echo "make book             the companion book from the stored notebooks -> build/book/index.html"
	@echo "make explorer         the explorer (notebook 40) as a web app on localhost (Voila)"
	@echo "make bench            benchmarks (timings printed, never asserted)"
	@echo "make anchors          install the pinned anchors bench compares with (benchmarks/anchors.txt)"
	@echo "make errata           what the errata would change (write: python -m airfoil_delay.paper.errata --write)"
	@echo "make update-notebooks refresh the stored notebook outputs that nbval compares"
	@echo "make clean            remove what make figures makes; distclean also .venv"

$(STAMP): environment.txt lib/pyproject.toml
	@command -v $(PYTHON) >/dev/null || { echo "$(PYTHON) not found: install Python >= 3.10"; exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	PYTHONWARNINGS="ignore:Editable installation" $(BIN)/python -m pip install --quiet -r environment.txt
	$(BIN)/python -m ipykernel install --sys-prefix --name $(KERNEL) --display-name "Python ($(KERNEL))"
	@touch $@

venv: $(STAMP)

figures: $(STAMP)
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python tools/run_notebooks.py --out build/notebooks --jobs $(JOBS) --report $(NOTEBOOKS)

update-notebooks: $(STAMP)
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python tools/run_notebooks.py --in-place --jobs $(JOBS) $(NOTEBOOKS)

test: $(STAMP)
	$(PYTEST)

test-fast: $(STAMP)
	$(PYTEST) -m "not notebook" tests lib/airfoil_delay

book: $(STAMP)
	$(BIN)/python tools/build_book.py

# Voila reads voila.json from the root: only the widgets' front-end extension is loaded.
explorer: $(STAMP)
	MPLBACKEND=Agg $(BIN)/voila notebooks/40_explorer.ipynb --Voila.ip=127.0.0.1

bench: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(BIN)/python benchmarks/run.py

anchors: $(STAMP)
	$(BIN)/python -m pip install --quiet -r benchmarks/anchors.txt

errata: $(STAMP)
	$(BIN)/python -m airfoil_delay.paper.errata

clean:
	rm -rf build figures/*.png figures/*.pdf data/computed/*.json data/computed/reproduction.md

distclean: clean
	rm -rf $(VENV)
