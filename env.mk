# The pinned environment (.venv), shared by the workbook's Makefile and the student edition's.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
PIP    := $(BIN)/python -m pip --disable-pip-version-check

.PHONY: env
env: $(STAMP)

# rfc3987-syntax (an extra of jsonschema that jupyter-events asks for) compiles 38 lark grammars whenever
# jsonschema is imported: 1.4 s in every process that imports nbformat (each notebook run, jupytext, the
# grader).  Nothing here validates IRI formats, so the two are removed after the install.
# --no-compile: pip would compile every module of every package (about 40 % of the install's time); Python
# compiles what is imported, once, on first use.
$(STAMP): requirements.txt constraints.txt pyproject.toml env.mk
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --no-compile -r requirements.txt -c constraints.txt
	$(PIP) uninstall --quiet --yes rfc3987-syntax lark
	$(PIP) install --quiet --no-deps -e .
	@touch $@
