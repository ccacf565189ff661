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
# pip compiles every module here (no --no-compile): the grader's sandboxes read this environment read-only and
# would compile each module again in every process they start.
$(STAMP): requirements.txt constraints.txt pyproject.toml env.mk
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet -r requirements.txt -c constraints.txt
	$(PIP) uninstall --quiet --yes rfc3987-syntax lark
	$(PIP) install --quiet --no-deps -e .
	@touch $@
