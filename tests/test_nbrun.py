"""Several notebooks in one kernel (lib/given/nbrun.py execute_each): each runs as if in a fresh kernel, and a
notebook that runs out of time or kills its kernel leaves the next one a new kernel."""

from __future__ import annotations

import nbformat

from lib.given.nbrun import execute_each


def _nb(*sources: str) -> nbformat.NotebookNode:
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(s) for s in sources]
    return nb


def _text(nb, k: int) -> str:
    return "".join(o.get("text", "") for o in nb.cells[k].outputs if o.get("output_type") == "stream")


def test_each_notebook_starts_as_in_a_fresh_kernel(tmp_path, runs_notebooks):
    (tmp_path / "sub").mkdir()
    dirty = _nb("import os, sys, warnings\nimport numpy as np\nprint(os.getpid())",
                "%load_ext autoreload\n%autoreload 2",
                "secret = 42\nos.chdir('sub')\nsys.path.insert(0, 'nowhere')\nos.environ['HMA_LEFT'] = '1'\n"
                "warnings.simplefilter('error')\nnp.seterr(all='raise')\nnp.set_printoptions(precision=2)\n"
                "import matplotlib\nmatplotlib.use('agg')\nimport matplotlib.pyplot as plt\nplt.figure()")
    probe = _nb("import os, sys, warnings\nimport numpy as np\nprint(os.getpid())",
                "print('secret' in dir(), os.path.basename(os.getcwd()), 'nowhere' in sys.path,"
                " 'HMA_LEFT' in os.environ)\n"
                "print(warnings.filters[:1] != [('error', None, Warning, None, 0)], np.geterr()['divide'],"
                " np.get_printoptions()['precision'])\n"
                "import matplotlib.pyplot as plt\nprint(len(plt.get_fignums()))",
                "%load_ext autoreload")
    runs = list(execute_each([dirty, probe], tmp_path, allow_errors=True))
    assert [(k, stopped) for k, _, stopped in runs] == [(0, None), (1, None)]
    assert _text(dirty, 0) == _text(probe, 0), "the second notebook ran in another kernel"
    assert _text(probe, 1).split() == ["False", tmp_path.name, "False", "False", "True", "warn", "8", "0"]
    assert probe.cells[2].outputs == []  # autoreload loads anew: no "already loaded"
    assert [c.execution_count for c in probe.cells] == [1, 2, 3]


def test_a_notebook_that_runs_out_of_time_or_kills_its_kernel_leaves_the_next_a_new_one(tmp_path, runs_notebooks):
    looping = _nb("import os\nprint(os.getpid())", "while True:\n    pass")
    killer = _nb("import os\nprint(os.getpid())", "os.kill(os.getpid(), 9)")
    after = [_nb("import os\nprint(os.getpid())") for _ in range(2)]
    runs = list(execute_each([looping, after[0], killer, after[1]], tmp_path, allow_errors=True, limit=5))
    assert [k for k, _, _ in runs] == [0, 1, 2, 3]
    assert type(runs[0][2]).__name__ == "CellTimeoutError" and type(runs[2][2]).__name__ == "DeadKernelError"
    assert runs[1][2] is None and runs[3][2] is None
    pids = [_text(nb, 0) for nb in (looping, after[0], killer, after[1])]
    assert pids[0] != pids[1] == pids[2] != pids[3] and all(pids)


def test_a_draft_run_draws_every_figure_and_keeps_only_the_answers_pictures(tmp_path, runs_notebooks):
    from lib.given.plots import DRAFT
    from lib.given.submission import EXERCISE_TAG, answer_cells
    from lib.given import nbrun

    assert nbrun.DRAFT == DRAFT
    figure = ("import matplotlib\nmatplotlib.use('agg')\nimport matplotlib.pyplot as plt\n"
              "from lib.given.plots import show\nfig, ax = plt.subplots()\nax.plot([0, 1], [0, {y}])\nshow(fig)")
    nb = _nb(figure.format(y=1), figure.format(y=2), figure.format(y=3),
             # a figure that cannot be drawn still fails in a draft run
             "from matplotlib.artist import Artist\nclass Broken(Artist):\n    def draw(self, renderer):\n"
             "        raise ValueError('cannot be drawn')\nfig, ax = plt.subplots()\nax.add_artist(Broken())\nshow(fig)")
    nb.cells[1].metadata["tags"] = [EXERCISE_TAG]
    [(_, ran, stopped)] = execute_each([nb], tmp_path, allow_errors=True, full_figures=answer_cells)
    pictures = [sum("image/png" in o.get("data", {}) for o in c.outputs) for c in ran.cells]
    assert stopped is None and pictures == [0, 1, 0, 0]
    assert [o["output_type"] for o in ran.cells[3].outputs] == ["error"]
    [(_, full, _)] = execute_each([_nb(figure.format(y=1))], tmp_path, allow_errors=True)
    assert sum("image/png" in o.get("data", {}) for o in full.cells[0].outputs) == 1
