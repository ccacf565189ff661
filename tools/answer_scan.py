"""The answer scan: no file of the student edition holds an answer of the homework (instructor's tool).

Usage: ``python tools/answer_scan.py FOLDER ...`` prints what it finds and exits 1 if anything;
``make student`` runs :func:`refuse_answers` on the edition before it is zipped or committed.

How it works
------------
:func:`handout_answers` computes, with the reference solution, every quantity the
handout asks for on the notebooks' trial (``course.toml [trial]``): the segment
frames (HW1), the six joint matrices and their ZXY angles (in the workbook's and
the clinical signs, in degrees and radians; handout (ii)'s ``yxz`` angles of the
transposes; (iii)'s angles of the global segment orientations), ``Rs`` and its
angles, ``Rc1``, ``Rc2`` and their angles, the extremes of every angle over the
gait cycle with their frame and %, the range of motion, the arrow of 習題三 (the
frame and value of the largest difference), and the numbers 問答題二、三 rest on
(the mean angles between the decomposition axes before and after the offset,
the largest ZXY difference of ``Rc1`` and ``Rc2``).

:func:`scan` reads every file of a folder -- arrays in ``.npz``/``.npy``, every
number of text and code, every string of a notebook (sources, outputs of any
kind, images' alt text; image bytes are skipped) -- and looks for

* a **run**: three or more consecutive numbers that equal consecutive values of
  an answer array (along a row, a column or one element over the frames) at the
  precision they are printed with, carrying at least :data:`RUN_DIGITS`
  significant digits between them (so ``[[1., 0., 0.], ...]`` is no answer, a
  printed matrix or angle row is);
* a **tuple**: consecutive numbers equal to a short answer (a peak and its %, the
  left and right peaks, the arrow's frame and value), with at least
  :data:`TUPLE_DIGITS` significant digits;
* **question 1's answers as numbers**: two angle triples of one cell or output that
  are each other's second solution (``(t1 + 180, 180 - t2, t3 + 180)``, or
  ``-t2`` for proper Euler sequences), and a printed value of ``t1 ± t3`` at lock;
* the **phrases** of the earlier reviews (:data:`PHRASES`): answers in words.

A number carries little information at a low precision (``34`` matches some
angle of the trial by chance), so single numbers are never a finding on their
own: the thresholds make a chance match on the current edition rare (see
``tests/test_answer_scan.py``, which also plants an answer in each kind of file).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: Least information (decimal digits, :func:`information`) of a run: three angles printed to 0.1 deg carry about 9
RUN_DIGITS = 9
#: Least information of a tuple: a peak to 0.1 deg and its % (to 1 %) carry 5.3
TUPLE_DIGITS = 5
#: Most information one printed number carries (more digits than this say nothing more about a match)
DIGITS_CAP = 5.0
#: How widely the numbers of a tuple vary: an angle (deg), a % of the gait cycle, a matrix entry
ANGLE, PERCENT, ENTRY = 180.0, 100.0, 2.0
#: A token with more candidate values than this is too common to start a run (it may continue one)
CANDIDATES = 4000
#: Files never read: the homework's own inputs and binary media
SKIPPED_SUFFIXES = {".c3d", ".png", ".jpg", ".jpeg", ".gif", ".ico", ".woff", ".woff2", ".ttf", ".eot", ".pyc",
                    ".zip", ".pdf"}
#: folders no edition holds when it is built and zipped: git's, Python's and Jupyter's own, and build/ (what the
#: student's commands write there: their zip, the notebooks' sync state; ignored by the edition's .gitignore)
SKIPPED_PARTS = {".git", "__pycache__", ".venv", ".ipynb_checkpoints", "build"}
#: Output keys whose strings are image bytes
BINARY_KEYS = {"image/png", "image/jpeg", "image/gif", "application/pdf"}

#: Phrases that answered a question before it was asked (reviews of earlier rounds), and names of helpers
#: that show a step the student does: none of them may be in the edition.
PHRASES = ["描述同一個矩陣", "有無限多組", "一整組不同的", "比值約掉", "A R_s)^{T} B", "columns reversed",
           "轉換兩次回到原矩陣", "'cba'", "_levi_civita", "gimbal_lock_mask", "RotFormula('zxy')[2, 1]",
           "def jcs_angles", "def leak", "\\sin^{-1}(\\sin\\theta", "atan2(e2·A e_y",
           "A\\,\\mathbf e_z", "B\\,\\mathbf e_y", "relative_rotation", "def joints_from_frames",
           "e1 = A e_z", "e3 = B e_y", "equal the ZXY Euler angles", "which equals the Euler panel",
           "def mean_rotation", "only t1 + t3", "only t1 ± t3 is determined"]

_NUMBER = re.compile(r"(?<![\w./])(?<!_\{)(?<!\^\{)[-+−]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+−]?\d+)?(?![\w/])")
_SEPARATORS = re.compile(r"[\s,;()\[\]]*")
_LOCK = re.compile(r"t_?\{?1\}?\s*(?:\+|-|−|±|\\pm)\s*t_?\{?3\}?\s*(?:=|≈)\s*[-−]?\d")


@dataclass
class Answers:
    """The homework's answers: dense arrays (matched as runs) and short tuples (matched whole)."""

    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    tuples: dict[str, tuple] = field(default_factory=dict)
    spreads: dict[str, tuple] = field(default_factory=dict)  # over what range each number of a tuple varies
    trial: str = ""

    def add_array(self, name: str, values) -> None:
        self.arrays[name] = np.asarray(values, dtype=float)

    def add_tuple(self, name: str, *values, spreads=None) -> None:
        """A short answer; ``spreads``: how widely each of its numbers could vary (default: 180 deg each)."""
        if all(np.isfinite(values)):
            self.tuples[name] = tuple(float(v) for v in values)
            self.spreads[name] = tuple(spreads or (ANGLE,) * len(values))


@dataclass(frozen=True)
class Finding:
    """One answer found in one file: where, which answer, and the text that holds it."""

    path: str
    where: str
    answer: str
    text: str

    def __str__(self) -> str:
        return f"{self.path}{' ' + self.where if self.where else ''}: {self.answer} (found: {self.text})"


# --------------------------------------------------------------------------- the answers


def handout_answers(params=None) -> Answers:
    """Every quantity the handout asks for, computed with the reference solution on the notebooks' trial.

    Parameters
    ----------
    params : lib.given.trials.TrialParameters, optional
        Default: ``course.toml [trial]`` (the environment's overrides are ignored: the edition is built for
        the course's trial).
    """
    from lib.given.anatomy import COURSE_NAMES, JOINTS, SEGMENTS, clinical_signs
    from lib.given.events import cycle_percent, first_cycle
    from lib.given.limbs import segment_frames, segment_rotations
    from lib.given.trials import NO_OFFSET, trial_parameters
    from lib.joints import joint_rotations, largest_difference, static_joint_rotations
    from lib.rotations import JointAngOffset, Rot2Ang

    params = params or trial_parameters(environ={})
    walk, static = params.load()
    answers = Answers(trial=params.describe())
    _, start, end = first_cycle(walk.markers)
    percent = cycle_percent(walk.n_frames, start, end)
    in_cycle = (percent >= 0) & (percent <= 100)
    extremes = {}  # (side, joint, column) -> {"max": ..., "min": ..., "range": ...} of the clinical angle

    def zxy(R):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return Rot2Ang(R, "zxy")

    def angle_versions(name, theta, joint, side):
        """ZXY angles in the workbook's signs, clinical signs and radians."""
        answers.add_array(f"{name} ZXY angles", theta)
        answers.add_array(f"{name} ZXY angles (radians)", np.deg2rad(theta))
        if joint:
            answers.add_array(f"{name} clinical angles", theta * clinical_signs(joint, side))

    for side in "LR":
        frames = segment_frames(walk.markers, side)
        Rg2 = {s: R for s, (R, _) in frames.items()}
        for segment in SEGMENTS:
            label = f"{side} {segment} Rg2{segment[0]} (HW1)"
            answers.add_array(label, Rg2[segment])
            angle_versions(label, zxy(Rg2[segment]), None, side)  # handout (iii): the angles of rRg2t
        Rd = joint_rotations(Rg2)
        # no standing posture (no static trial, no standing window): exercise 3 removes nothing, as the notebooks do
        Rs = static_joint_rotations(segment_rotations(static.markers, side)) if static is not None else NO_OFFSET
        for joint, (proximal, distal) in JOINTS.items():
            name = COURSE_NAMES[side, joint]
            signs = clinical_signs(joint, side)
            answers.add_array(name, Rd[joint])
            answers.add_array(f"{name} transposed", np.swapaxes(Rd[joint], -1, -2))
            theta = zxy(Rd[joint])
            angle_versions(name, theta, joint, side)
            # handout (ii): the yxz angles of the transpose are the zxy ones negated, in reverse order
            answers.add_array(f"{name} handout (ii): yxz angles of the transpose", -theta[:, ::-1])
            answers.add_array(f"Rs of {name}", Rs[joint][np.newaxis])
            angle_versions(f"Rs of {name}", zxy(Rs[joint][np.newaxis]), joint, side)
            rc = {m: JointAngOffset(Rs[joint], Rd[joint], method=m) for m in (1, 2)}
            for m, R in rc.items():
                answers.add_array(f"Rc{m} of {name}", R)
                angle_versions(f"Rc{m} of {name}", zxy(R), joint, side)
            clinical = theta * signs
            for k in range(3):
                extremes[side, joint, k] = _extremes(answers, f"{name} angle {k + 1}", clinical[:, k], theta[:, k],
                                                     percent, in_cycle)
                after = zxy(rc[1])[:, k]
                for label, before_, after_ in (("", theta[:, k], after), (" clinical", clinical[:, k],
                                                                          after * signs[k])):
                    try:
                        frame, diff = largest_difference(before_, after_, within=in_cycle)
                    except ValueError:
                        continue
                    arrow = f"{name} angle {k + 1}{label}: the arrow of 習題三"
                    answers.add_tuple(f"{arrow} (frame, difference)", frame, diff, spreads=(walk.n_frames, ANGLE))
                    answers.add_tuple(f"{arrow} (difference, %)", diff, percent[frame], spreads=(ANGLE, PERCENT))
                    answers.add_tuple(f"{arrow} (before, after)", before_[frame], after_[frame])
            dtheta = np.nanmax(np.abs(_wrap(zxy(rc[2]) - zxy(rc[1])))[in_cycle], axis=0)
            answers.add_array(f"{name}: the largest ZXY difference of Rc1 and Rc2 (問答題三)", dtheta[np.newaxis])
            answers.add_tuple(f"{name}: max |Rc1 - Rc2| (問答題三)", np.nanmax(np.abs(rc[1] - rc[2])[in_cycle]),
                              *dtheta[:1], spreads=(ENTRY, ANGLE))
            A, B = frames[proximal][0], frames[distal][0]
            before = _zxy_axes(A, B)
            for m, (A2, B2) in ((1, (A @ Rs[joint], B)), (2, (A, B @ Rs[joint].T))):
                mean = [np.nanmean(_angle_between(a, b)[in_cycle]) for a, b in zip(_zxy_axes(A2, B2), before)]
                answers.add_array(f"{name}: the axes' mean change with Rc{m} (問答題二)", np.array([mean]))
    for joint in JOINTS:  # the two sides' extremes side by side
        for k in range(3):
            for which in ("max", "min", "range"):
                left, right = (extremes[s, joint, k].get(which) for s in "LR")
                if left is not None and right is not None:
                    answers.add_tuple(f"{joint} angle {k + 1} {which}, left and right (clinical)", left, right)
    return answers


def _extremes(answers: Answers, label: str, clinical, theta, percent, in_cycle) -> dict:
    """The extremes of one angle over the cycle (value with its % and with its frame), in both signs; returns the
    clinical max, min and range."""
    values = {}
    for signs, curve in (("clinical", clinical), ("ZXY", theta)):
        for where, frames in (("in the cycle", in_cycle), ("in the trial", np.isfinite(curve))):
            if np.isfinite(curve[frames]).any():
                low, high = np.nanmin(curve[frames]), np.nanmax(curve[frames])
                answers.add_tuple(f"{label} {signs} range {where} (min, max)", low, high)
        inside = np.where(in_cycle, curve, np.nan)
        if not np.isfinite(inside).any():
            continue
        for which, k in (("max", int(np.nanargmax(inside))), ("min", int(np.nanargmin(inside)))):
            answers.add_tuple(f"{label} {signs} {which} (value, %)", inside[k], percent[k], spreads=(ANGLE, PERCENT))
            answers.add_tuple(f"{label} {signs} {which} (value, frame)", inside[k], k,
                              spreads=(ANGLE, len(curve)))
            if signs == "clinical":
                values[which] = inside[k]
        if signs == "clinical":
            values["range"] = np.nanmax(inside) - np.nanmin(inside)
    return values


def _wrap(deg):
    return (np.asarray(deg) + 180.0) % 360.0 - 180.0


def _zxy_axes(A, B):
    first, third = A[:, :, 2], B[:, :, 1]
    floating = np.cross(third, first)
    with np.errstate(invalid="ignore"):
        return first, floating / np.linalg.norm(floating, axis=1, keepdims=True), third


def _angle_between(u, v):
    return np.degrees(np.arccos(np.clip(np.einsum("ni,ni->n", u, v), -1.0, 1.0)))


# --------------------------------------------------------------------------- numbers in text


@dataclass
class Tokens:
    """The numbers of one text unit: values, half-widths of their printed precision (what each can stand for),
    whether each was printed with decimals, and where each is in the text."""

    values: np.ndarray
    half: np.ndarray
    decimal: np.ndarray
    digits: np.ndarray  # significant digits as printed, leading and trailing zeros not counted
    spans: list
    joined: np.ndarray = None  # joined[k]: only separators (spaces, commas, brackets) between numbers k and k + 1

    @classmethod
    def of_text(cls, text: str) -> Tokens:
        values, half, decimal, digits, spans = [], [], [], [], []
        for m in _NUMBER.finditer(text):
            s = m.group().replace("−", "-").replace("+", "")
            mantissa, _, exponent = s.lower().partition("e")
            decimals = len(mantissa.split(".")[1]) if "." in mantissa else 0
            try:
                value = float(s)
                d = decimals - (int(exponent) if exponent else 0)
            except ValueError:
                continue
            if not (np.isfinite(value) and -300 < d < 300):
                continue
            values.append(value)
            half.append(max(0.5 * 10.0 ** -d, 1e-9 * max(1.0, abs(value))) * (1 + 1e-9))
            decimal.append(d > 0)
            digits.append(_significant(mantissa))
            spans.append(m.span())
        joined = np.array([bool(_SEPARATORS.fullmatch(text[a[1]:b[0]])) for a, b in zip(spans, spans[1:])] + [False])
        return cls(np.array(values), np.array(half), np.array(decimal, dtype=bool), np.array(digits), spans,
                   joined)

    @classmethod
    def of_array(cls, array: np.ndarray) -> Tokens:
        values = np.asarray(array, dtype=float).ravel()
        values = values[np.isfinite(values)]
        digits = np.where(np.isin(values, (0.0, 1.0, -1.0)), 0, 15)
        return cls(values, 1e-9 * np.maximum(1.0, np.abs(values)), np.ones(values.size, dtype=bool), digits, [])

    def information(self, window: slice, spread) -> float:
        """How many decimal digits of information the numbers ``window`` carry about values spread over ``spread``
        (each: log10 of how many numbers of its precision fit in the spread, at most its own significant digits --
        ``0.0``, ``1`` or ``100`` say little whatever they match -- and at most :data:`DIGITS_CAP`)."""
        half = self.half[window]
        fit = np.log10(np.maximum(spread, 2 * half) / (2 * half))
        return float(np.minimum(np.minimum(fit, self.digits[window]), DIGITS_CAP).sum())


def _significant(mantissa: str) -> int:
    """Significant digits as printed: from the first non-zero digit to the last digit printed after the decimal
    point (``8.60`` has 3, ``0.05`` has 1, ``0.0`` none), an integer's trailing zeros not counted (``100`` has 1)."""
    body = mantissa.lstrip("-")
    whole, _, decimals = body.partition(".")
    digits = (whole + decimals).lstrip("0")
    return len(digits if decimals else digits.rstrip("0"))


class Index:
    """The answers' values, sorted, for finding which answer values a printed number can be."""

    #: above this many candidates for one token, :meth:`_survivors` tests them all at once with numpy first
    VECTOR_FROM = 32

    def __init__(self, answers: Answers):
        self.names, self.arrays, self.steps, self.spreads = [], [], [], []
        flat, owner, position = [], [], []
        for a, (name, array) in enumerate(answers.arrays.items()):
            values = array.reshape(array.shape[0], -1) if array.ndim > 1 else array[:, np.newaxis]
            self.names.append(name)
            self.arrays.append(values.ravel())
            width = values.shape[1]
            # a row (and on into the next frame), one element over the frames, a matrix's column
            self.steps.append(sorted({1, width} | ({3} if width == 9 else set())))
            finite = np.isfinite(values.ravel())
            self.spreads.append(max(float(np.ptp(values.ravel()[finite])) if finite.any() else 0.0, 1.0))
            flat.append(values.ravel()[finite])
            owner.append(np.full(finite.sum(), a))
            position.append(np.flatnonzero(finite))
        flat = np.concatenate(flat)
        order = np.argsort(flat)
        self.sorted, self.owner = flat[order], np.concatenate(owner)[order]
        self.position = np.concatenate(position)[order]
        # the same as Python lists: the run's walk below reads single elements (10x faster than numpy scalars)
        self.lists = [a.tolist() for a in self.arrays]
        self.owner_list, self.position_list = self.owner.tolist(), self.position.tolist()
        # for many candidates at once (_survivors): every array end to end, where each starts, its size and steps
        self.ends = np.concatenate([a.astype(float) for a in self.arrays] + [np.zeros(0)])
        sizes = [a.size for a in self.arrays]
        self.sizes = np.array(sizes, dtype=np.int64)
        self.offsets = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64) if sizes else np.zeros(0, int)
        self.step_values = sorted({step for steps in self.steps for step in steps})
        self.has_step = {step: np.array([step in steps for steps in self.steps]) for step in self.step_values}
        self.tuple_names = list(answers.tuples)
        self.tuples = [np.array(t) for t in answers.tuples.values()]
        self.tuple_spreads = [np.array(answers.spreads[name]) for name in self.tuple_names]
        firsts = np.array([t[0] for t in self.tuples]) if self.tuples else np.zeros(0)
        self.tuple_order = np.argsort(firsts)
        self.tuple_firsts = firsts[self.tuple_order]

    def runs(self, tokens: Tokens):
        """(first token, last token, answer name) of every run in ``tokens``."""
        n = len(tokens.values)
        if n < 3:
            return
        lo = np.searchsorted(self.sorted, tokens.values - tokens.half, side="left")
        hi = np.searchsorted(self.sorted, tokens.values + tokens.half, side="right")
        values, half = tokens.values.tolist(), tokens.half.tolist()
        # running sums of each number's most information (its digits, capped) and of the decimals: a run whose
        # bound is short of RUN_DIGITS cannot be one, and is not weighed (exact: information() is at most this)
        bound = np.concatenate([[0.0], np.cumsum(np.minimum(tokens.digits, DIGITS_CAP))])
        decimals = np.concatenate([[0], np.cumsum(tokens.decimal)])
        # the shortest run from each token that these sums allow (one less than found: never longer than exact)
        starts = np.arange(n)
        shortest = np.maximum.reduce([np.full(n, 3),
                                      np.searchsorted(bound, bound[:-1] + RUN_DIGITS - 1e-6) - starts - 1,
                                      np.searchsorted(decimals, decimals[:-1] + 2) - starts - 1]).tolist()
        sums = (bound.tolist(), decimals.tolist(), shortest)
        k = 0
        while k < n - 2:
            found = self._run_at(tokens, values, half, sums, k, lo[k], hi[k]) \
                if 0 < hi[k] - lo[k] <= CANDIDATES and k + shortest[k] <= n else None
            if found:
                yield found
                k = found[1] + 1
            else:
                k += 1

    def _run_at(self, tokens: Tokens, values: list, half: list, sums: tuple, k: int, lo: int, hi: int):
        n = len(values)
        bound, decimals, shortest = sums
        best, need = None, shortest[k]
        for c in (range(lo, hi) if hi - lo <= self.VECTOR_FROM else self._survivors(values, half, k, need, lo, hi)):
            a, i = self.owner_list[c], self.position_list[c]
            array = self.lists[a]
            size = len(array)
            for step in self.steps[a]:
                # a run kept here is at least `need` long: its last number needed is checked first
                last = i + (need - 1) * step
                if k + need > n or last >= size or abs(array[last] - values[k + need - 1]) > half[k + need - 1]:
                    continue
                length = 1
                while (k + length < n and i + length * step < size
                       and abs(array[i + length * step] - values[k + length]) <= half[k + length]):
                    length += 1
                if length < 3 or (best is not None and length <= best[1] - best[0] + 1):
                    continue
                if bound[k + length] - bound[k] < RUN_DIGITS - 1e-6 or decimals[k + length] - decimals[k] < 2:
                    continue
                run = slice(k, k + length)
                if tokens.information(run, self.spreads[a]) >= RUN_DIGITS - 1e-6 and \
                        tokens.decimal[run].sum() >= 2:
                    best = (k, k + length - 1, self.names[a])
                    need = max(need, length + 1)  # only a longer run replaces it
        return best

    def _survivors(self, values: list, half: list, k: int, need: int, lo: int, hi: int) -> list[int]:
        """The candidates ``lo..hi`` of token ``k`` whose array, along one of its steps, holds the ``need``-th number
        from ``k`` where a run from ``k`` would have it (:meth:`_run_at`'s first test, for all at once; :meth:`runs`
        calls it only where ``k + need`` is within the tokens)."""
        owner, position = self.owner[lo:hi], self.position[lo:hi]
        keep = np.zeros(hi - lo, dtype=bool)
        for step in self.step_values:
            at = position + (need - 1) * step
            inside = self.has_step[step][owner] & (at < self.sizes[owner])
            near = np.zeros_like(keep)
            near[inside] = np.abs(self.ends[self.offsets[owner[inside]] + at[inside]] - values[k + need - 1]) \
                <= half[k + need - 1]
            keep |= near
        return (lo + np.flatnonzero(keep)).tolist()

    def tuple_matches(self, tokens: Tokens):
        """(first token, last token, answer name) of every answer tuple printed as consecutive numbers."""
        n = len(tokens.values)
        if not self.tuples:
            return
        lo = np.searchsorted(self.tuple_firsts, tokens.values - tokens.half, side="left")
        hi = np.searchsorted(self.tuple_firsts, tokens.values + tokens.half, side="right")
        for k in range(n):
            for c in range(lo[k], hi[k]):
                t, spread = self.tuples[self.tuple_order[c]], self.tuple_spreads[self.tuple_order[c]]
                m = len(t)
                if k + m > n:
                    continue
                window = slice(k, k + m)
                if np.all(np.abs(tokens.values[window] - t) <= tokens.half[window]) and \
                        tokens.information(window, spread) >= TUPLE_DIGITS - 1e-6 and \
                        tokens.decimal[window].any():
                    yield k, k + m - 1, self.tuple_names[self.tuple_order[c]]
                    break


def second_solutions(tokens: Tokens, window: int = 60):
    """(first token, last token) pairs of triples (three numbers printed together) that are each other's other
    Euler solution."""
    v, h, d = tokens.values, tokens.half, tokens.decimal
    n = len(v)
    triples = [k for k in range(n - 2) if d[k:k + 3].any() and tokens.joined[k:k + 2].all()
               and np.all(np.abs(v[k:k + 3]) <= 360.0)
               and not np.all(np.isclose(np.mod(v[k:k + 3], 90.0), 0.0))]
    for a_pos, k in enumerate(triples):
        t = v[k:k + 3]
        for j in triples[a_pos + 1:]:
            if j - k > window:
                break
            if j < k + 3:
                continue
            u, tol = v[j:j + 3], h[k:k + 3] + h[j:j + 3] + 1e-9
            for middle in (180.0 - t[1], -t[1]):  # Cardan, proper Euler
                other = np.array([t[0] + 180.0, middle, t[2] + 180.0])
                if np.all(np.abs(_wrap(other - u)) <= tol) and not np.all(np.abs(_wrap(t - u)) <= tol):
                    yield k, j + 2
                    break


# --------------------------------------------------------------------------- files


def _units(path: Path):
    """(where, text) of each unit of a text file: a notebook's cells and outputs, or the whole file."""
    if path.suffix == ".ipynb":
        nb = json.loads(path.read_text(encoding="utf-8"))
        for k, cell in enumerate(nb.get("cells", [])):
            yield f"cell {k + 1} source", _join(cell.get("source", ""))
            for o, output in enumerate(cell.get("outputs", [])):
                yield f"cell {k + 1} output {o + 1}", "\n".join(_strings(output))
        return
    yield "", path.read_text(encoding="utf-8", errors="replace")


def _join(source) -> str:
    return "".join(source) if isinstance(source, list) else str(source)


def _strings(value, key: str = ""):
    """Every string inside a notebook output (its metadata too: the alt text), image bytes excepted."""
    if key in BINARY_KEYS and isinstance(value, (str, list)):  # the picture itself; its metadata is read
        return
    if isinstance(value, str):
        yield value
    elif isinstance(value, list):
        if value and all(isinstance(v, str) for v in value):
            yield "".join(value)
        else:
            for v in value:
                yield from _strings(v)
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _strings(v, k)


def _snippet(text: str, tokens: Tokens, first: int, last: int) -> str:
    start, end = tokens.spans[first][0], tokens.spans[last][1]
    shown = " ".join(text[max(0, start - 20):end + 10].split())
    return shown[:160]


def scan_text(text: str, index: Index, path: str, where: str) -> list[Finding]:
    findings = []
    tokens = Tokens.of_text(text)
    for first, last, name in index.runs(tokens):
        findings.append(Finding(path, where, name, _snippet(text, tokens, first, last)))
    for first, last, name in index.tuple_matches(tokens):
        findings.append(Finding(path, where, name, _snippet(text, tokens, first, last)))
    for first, last in second_solutions(tokens):
        findings.append(Finding(path, where, "問答題一: a second Euler solution beside the first",
                                _snippet(text, tokens, first, last)))
    for m in _LOCK.finditer(text):
        findings.append(Finding(path, where, "問答題一: the value of t1 ± t3 at gimbal lock",
                                " ".join(text[max(0, m.start() - 20):m.end() + 10].split())))
    for phrase in PHRASES:
        if phrase in text:
            findings.append(Finding(path, where, "a phrase that answers a question", repr(phrase)))
    return findings


def scan_arrays(arrays: dict, index: Index, path: str) -> list[Finding]:
    findings = []
    for key, array in arrays.items():
        if array.dtype.kind not in "biuf" or array.size < 3:
            continue
        tokens = Tokens.of_array(array)
        for first, last, name in index.runs(tokens):
            findings.append(Finding(path, f"array {key!r}", name, f"values {first}..{last} of the array"))
    return findings


def _files(root: Path):
    for path in sorted(root.rglob("*")):
        if path.is_file() and not (set(path.relative_to(root).parts) & SKIPPED_PARTS) \
                and path.suffix.lower() not in SKIPPED_SUFFIXES:
            yield path


def scan(root: Path, answers: Answers) -> tuple[list[Finding], int]:
    """Every answer found under ``root``, and how many files were read."""
    index = Index(answers)
    findings, count = [], 0
    for path in _files(root):
        rel = path.relative_to(root).as_posix()
        count += 1
        if path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as npz:
                findings += scan_arrays({k: npz[k] for k in npz.files}, index, rel)
            continue
        if path.suffix == ".npy":
            findings += scan_arrays({"": np.load(path, allow_pickle=False)}, index, rel)
            continue
        try:
            units = list(_units(path))
        except (UnicodeDecodeError, json.JSONDecodeError):
            units = [("", path.read_bytes().decode("latin-1"))]
        for where, text in units:
            findings += scan_text(text, index, rel, where)
    return findings, count


def refuse_answers(root: Path, answers: Answers | None = None) -> int:
    """``make student``'s step: raise SystemExit naming each answer found under ``root``; else the files read."""
    answers = answers or handout_answers()
    findings, count = scan(root, answers)
    if findings:
        shown = "\n".join(f"  {f}" for f in findings[:40])
        more = f"\n  ... and {len(findings) - 40} more" if len(findings) > 40 else ""
        raise SystemExit(f"answer scan: {len(findings)} answer(s) of the homework in {root} "
                         f"({answers.trial}); the edition is not handed out:\n{shown}{more}")
    return count


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", type=Path)
    args = parser.parse_args(argv)
    answers = handout_answers()
    status = 0
    for folder in args.folders:
        findings, count = scan(folder, answers)
        for f in findings:
            print(f)
        print(f"answer scan: {folder}: {count} files, {len(findings)} answer(s) found")
        status |= bool(findings)
    return status


if __name__ == "__main__":
    sys.exit(main())
