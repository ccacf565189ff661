# The student's environment (.venv): what make check needs first (numpy, sympy: seconds to install), then the
# rest for make lab, make submit and make test (JupyterLab, the notebooks' packages, pytest).  The workbook itself
# is not installed: Python finds lib/ from this folder, and notebooks/lib/ points there from the notebooks (no
# *.egg-info in the file browser, no build of a package on the first run).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
CHECK_STAMP := $(VENV)/.check-installed
STAMP  := $(VENV)/.installed
PIP    := $(BIN)/python -m pip --disable-pip-version-check

.PHONY: env
env: $(STAMP)

$(CHECK_STAMP): requirements-check.txt constraints.txt pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	@echo "{{ make.install_check }}"
	$(PIP) install --quiet -r requirements-check.txt -c constraints.txt
	@touch $@

$(STAMP): requirements.txt constraints.txt pyproject.toml $(CHECK_STAMP)
	@echo "{{ make.install_all }}"
	$(PIP) install --quiet -r requirements.txt -c constraints.txt
	@echo "{{ make.installed }}"
	@touch $@
