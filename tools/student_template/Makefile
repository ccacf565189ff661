# Student edition of the HMA HW2 workbook (the README says the same without make, for Windows).
# make student fills in the echo lines (make.* messages) from the message catalogue of the course's language (lib/given/messages/).
#   make lab      JupyterLab at the workbook's folder, notebook 01 open (creates .venv on first use)
#   make check    the public checks of every function (make check Rot2Ang: of one), with a diagnosis per failure
#   make submit   sync each notebook with its .py, check, run the four notebooks, pack build/hw2-<STUDENT_ID>.zip
#   make test     the unit tests of lib/ (pytest)
include env.mk
.DEFAULT_GOAL := help

.PHONY: help lab check submit test

help:
	@echo "{{ make.help_lab }}"
	@echo "{{ make.help_check }}"
	@echo "{{ make.help_submit }}"
	@echo "{{ make.help_test }}"

# JupyterLab at this folder (lib/, data/, notebooks/ in the file browser), notebook 01 open, and one link that
# works on this machine, in a container or over SSH (lib/given/lab.py); after the notebooks and their .py agree.
# as root (a container, a VM's only user) JupyterLab refuses to start without --allow-root: said, then allowed
ROOT_FLAG = $(if $(filter 0,$(shell id -u 2>/dev/null)),--allow-root)

lab: $(STAMP)
	@$(if $(ROOT_FLAG),echo "{{ make.root }}")
	@$(BIN)/python -m lib.given.lab $(ROOT_FLAG)

# make check Rot2Ang CoordThigh: the checks of those functions only (the names after check are not targets)
CHECKED := $(if $(filter check,$(firstword $(MAKECMDGOALS))),$(wordlist 2,$(words $(MAKECMDGOALS)),$(MAKECMDGOALS)))

check: $(CHECK_STAMP)
	@$(BIN)/python -m lib.given.pairs
	@$(BIN)/python -m lib.given.selfcheck $(CHECKED)

ifneq ($(CHECKED),)
$(CHECKED):
	@:
endif

submit: $(STAMP)
	@$(BIN)/python -m lib.given.submission

test: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider tests
