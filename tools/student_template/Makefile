# Student edition of the HMA HW2 workbook.
#   make lab    open the notebooks in JupyterLab (creates .venv on first use)
#   make test   check your functions against the tests
include env.mk
.DEFAULT_GOAL := help

.PHONY: help lab test

help:
	@echo "make lab    open the notebooks in JupyterLab"
	@echo "make test   check your functions against the tests"

lab: $(STAMP)
	$(BIN)/jupyter lab notebooks

test: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider tests
