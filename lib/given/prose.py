"""Prose that follows the trial: sentences a notebook formats from its own results (given).

A notebook's Markdown cells hold what is true of any trial; a sentence that states a number of the
data is written in a code cell tagged ``prose`` (its input hidden: ``remove-input`` on the site,
``source_hidden`` in JupyterLab) that formats it from the notebook's variables and shows it with
:func:`say`.  Run on another lab's trial, the sentence states that trial's numbers.
``tests/test_other_trials.py`` checks that no number the prose states is contradicted by the outputs.
"""

from __future__ import annotations

from lib.given import course

#: zh-TW names of the sides
SIDE_ZH = {"L": "左", "R": "右"}
#: zh-TW names of the joints
JOINT_ZH = {"hip": "髖", "knee": "膝", "ankle": "踝"}


def say(text: str) -> None:
    """Show ``text`` (Markdown) as the notebook's prose (printed outside IPython)."""
    try:
        from IPython.display import Markdown, display
    except ImportError:  # pragma: no cover - IPython comes with every kernel
        print(text)
        return
    display(Markdown(text))


def course_header() -> None:
    """The course's name, assignment and term (``course.toml [course]``), as a notebook's first line."""
    say(f"*{course.current().header()}*")


def listing(items) -> str:
    """Items joined the zh-TW way: ``a、b、c``."""
    return "、".join(str(i) for i in items)
