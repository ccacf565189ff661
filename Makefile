# Course workbook for HMA HW2. The two commands of the README:
#   make book   execute every notebook and render the HTML book into build/html/
#   make test   unit tests + strict nbval over every notebook
# Both create the environment (.venv, pinned) first when it is missing.

NBVAL  := --nbval --nbval-current-env --nbval-sanitize-with tests/nbval_sanitize.cfg

include env.mk
.DEFAULT_GOAL := help

.PHONY: help test test-fast unit nbval book lab check check-data readme readme-twin bench notebooks student hub grade grade-all lock clean

help:
	@echo "make book       execute the notebooks and build the course site in build/html/ (main job)"
	@echo "make test       unit tests + strict nbval over every notebook"
	@echo "make test-fast  the edit loop: the tests that execute no notebook and start no browser, sandbox or hub"
	@echo "make lab        open the workbook in JupyterLab (root: this folder, notebook 01 open)"
	@echo "make check      run the public checks of the homework's functions (as students do)"
	@echo "make check-data rewrite lib/given/checkdata/ (the public checks) from tools/check_cases.py"
	@echo "make readme     refresh README.md's course blocks (title, points) after an edit of course.toml"
	@echo "make notebooks  re-execute notebooks from their .py sources and store the outputs"
	@echo "make student    the student edition: build/student/ (a git repository), build/student.zip, its site build/student-site/"
	@echo "make hub        a class on JupyterHub on this machine: students log in, an nbgitpuller link gives each a copy"
	@echo "make grade SUBMISSION=hw2-ID.zip  grade one submission: a make-submit zip, a folder or one .py"
	@echo "make grade-all DIR=folder [ROSTER= MARKS= EXTENSIONS=]  grade a class (a folder, a Canvas or Moodle download):"
	@echo "                                  reports, feedback, summary.csv, canvas.csv, moodle.csv, answers.html, marking.html"
	@echo "make bench      speed: Rot2Ang/Ang2Rot against scipy, slider steps, the self-check, grading"
	@echo "make readme-twin run the README's commands without make (both editions) on a fresh clone"
	@echo "make lock       regenerate constraints.txt from requirements.txt and requirements-hub.txt"

# both cores; --dist loadfile keeps a file's tests (a notebook's cells, a module's fixtures) on one worker
XDIST  := -n 2 --dist loadfile

test: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider --durations=12 $(XDIST) tests notebooks $(NBVAL)

# the fast tier (tests/tiers.py): the tests marked notebooks, browser, sandbox, hub or grader left out, and any
# test that still executes a notebook or starts Chromium, bubblewrap, jupyter, a hub or the grader fails, naming
# the fixture it needs
test-fast: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider --durations=12 $(XDIST) --fast tests

unit: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider tests

nbval: $(STAMP)
	$(BIN)/python -m pytest -p no:cacheprovider notebooks $(NBVAL)

book: $(STAMP)
	$(BIN)/python tools/build_book.py --out build/html notebooks/*.ipynb

# JupyterLab at this folder (lib/, data/, notebooks/ in the file browser), notebook 01 open, and one link that
# works on this machine, in a container or over SSH (lib/given/lab.py); after the notebooks and their .py agree.
# as root (a container, a VM's only user) JupyterLab refuses to start without --allow-root: said, then allowed
ROOT_FLAG = $(if $(filter 0,$(shell id -u 2>/dev/null)),--allow-root)

lab: $(STAMP)
	@$(if $(ROOT_FLAG),echo "make lab: running as root (a container?): JupyterLab starts with --allow-root")
	@$(BIN)/python -m lib.given.lab $(ROOT_FLAG)

check: $(STAMP)
	@$(BIN)/python -m lib.given.selfcheck

check-data: $(STAMP)
	$(BIN)/python tools/check_cases.py

# README.md's course blocks (title, points) from course.toml; tests/test_course_docs.py fails until it is run
readme: $(STAMP)
	$(BIN)/python tools/course_docs.py --write README.md

readme-twin: $(STAMP)
	$(BIN)/python -m tests.readme_twin

notebooks: $(STAMP)
	$(BIN)/python tools/execute_notebooks.py notebooks/*.py

# everything it writes is under build/ (the workbook's README.md is make readme's)
student: $(STAMP)
	$(BIN)/python tools/make_student.py --out build/student
	$(BIN)/python tools/build_book.py --out build/student-site --no-execute --edition student build/student/notebooks/*.ipynb

# JupyterHub at http://127.0.0.1:8000 (PORT=...) serving build/student (made first if missing) through nbgitpuller;
# tools/hub.py installs its environment and proxy in build/hub/ the first time
hub: $(STAMP)
	@test -d build/student/.git || $(BIN)/python tools/make_student.py --out build/student
	$(BIN)/python tools/hub.py $(if $(PORT),--port $(PORT))

grade: $(STAMP)
	@test -n "$(SUBMISSION)" || { echo "usage: make grade SUBMISSION=path/to/hw2-ID.zip (or a folder, or one .py)"; exit 2; }
	$(BIN)/python tools/grade.py "$(SUBMISSION)"

grade-all: $(STAMP)
	@test -n "$(DIR)" || { echo "usage: make grade-all DIR=folder-or-LMS-download [ROSTER=roster.csv] [MARKS=marks.csv] [EXTENSIONS=extensions.csv]"; exit 2; }
	$(BIN)/python tools/grade.py --all "$(DIR)" $(if $(ROSTER),--roster "$(ROSTER)") $(if $(MARKS),--marks "$(MARKS)") $(if $(EXTENSIONS),--extensions "$(EXTENSIONS)") $(if $(GRADED_AT),--graded-at "$(GRADED_AT)")

bench: $(STAMP)
	$(BIN)/python bench/bench_rotations.py
	$(BIN)/python bench/bench_views.py
	$(BIN)/python bench/bench_checks.py
	$(BIN)/python bench/bench_grading.py
	$(BIN)/python bench/bench_student_env.py
	$(BIN)/python bench/bench_hub.py

lock:
	rm -rf build/lockvenv && $(PYTHON) -m venv build/lockvenv
	build/lockvenv/bin/python -m pip install --quiet -r requirements.txt -r requirements-hub.txt
	{ echo "# Full pinned set (transitive dependencies) of requirements.txt, from 'pip freeze'"; \
	  echo "# in a fresh Python 3.11 venv; regenerate with 'make lock'."; \
	  build/lockvenv/bin/python -m pip freeze --exclude-editable; } > constraints.txt
	rm -rf build/lockvenv

clean:
	rm -rf build
