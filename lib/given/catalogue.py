"""The homework's checks: how a result is judged, and what a failure most likely means.

One catalogue serves three users: the ``check("Rot2Ang")`` cells of the notebooks
and ``make check`` (the *public* checks, :mod:`lib.given.selfcheck`), and the
instructor's grader (public + hidden checks).  What each check calls, with which
inputs and for how many points, is defined once, in the instructor's workbook
(``tools/check_cases.py``); the public part is stored here as data
(``checkdata/public.json`` + ``checkdata/public.npz``): the inputs, the expected
results, and the results of the usual mistakes.  No reference implementation is
needed to judge a result, so none ships with the student edition.

A check is a list of :class:`Call` s of one handout function.  A call's result
is first *normalised* (:func:`normalize`: a sympy matrix is evaluated at stored
points, a segment function's tuple gives its ``(R, V)``), then *judged*
(:func:`judge`) by one of the judges below.  A failure is *diagnosed* by testing
the result against transformed expected results (its transpose, its columns in
another order, degrees read as radians, ...) and against the stored results of
known mistakes; the first match names the mistake with a tag of :data:`TAGS`.
The expected answer itself is never printed.

Judges
------
``matrices``  ``[nframes, 3, 3]`` against the expected stack (NaN frames must stay NaN).
``angles``    Euler or fixed angles ``[nframes, 3]``; either valid solution passes.
              The difference is measured as the matrix it would rebuild (first
              order): ``max(|Δt2|, |Δ(t1 + s t3)|, c·max(|Δt1|, |Δt3|))`` in radians,
              where ``c`` is ``|cos t2|`` (Cardan) or ``|sin t2|`` (proper Euler)
              and ``s`` the sign for which ``t1 + s t3`` is defined at gimbal lock;
              so at and next to lock, where t1 and t3 alone are not determined,
              only what the matrix determines is compared.
``branch``    as ``angles``, but only the handout's solution 1 passes.
``formula``   a sympy matrix, evaluated at stored points (radians), symbols ``t1 .. tn``.
``frames``    a segment frame ``(R [nframes, 3, 3], V [nframes, 3])``.
``points``    coordinates ``[nframes, 3]`` (mm).
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lib.given import course
from lib.given.checks import rotation_defects

#: Largest accepted difference: matrix entries, or angles as the matrix they rebuild (radians).
ATOL = 1e-6
#: Largest accepted difference of coordinates (mm).
ATOL_MM = 1e-6
#: Frames with ``c`` (``|cos t2|`` or ``|sin t2|``) below this count as next to gimbal lock.
NEAR_LOCK = 1e-3

DATA_DIR = Path(__file__).resolve().parent / "checkdata"
PUBLIC = DATA_DIR / "public"

#: The handout's functions in the order of the homework, and the module that defines each.
FUNCTIONS = course.FUNCTIONS  # handout function -> its module (the spec, lib/given/course.py)

#: Each diagnosis: one zh-TW sentence saying what to look at; printed with its tag in brackets.
TAGS = {
    "not-implemented": "這個函式還是 `raise NotImplementedError`:先依照它的 docstring 完成它。",
    "radians": "角度單位不對:輸入與輸出預設都是「度」,而 `np.sin`、`np.cos`、`np.arctan2` 用的是弧度,"
               "檢查 `np.deg2rad` / `np.rad2deg` 是不是少做或多做了一次。",
    "transposed": "結果是正確答案的轉置 (Rᵀ):檢查矩陣的列與行(或 R(i,j) 的兩個索引)是不是對調了。",
    "fixed-vs-euler": "相乘的順序反了:尤拉角(繞移動軸)是 Ra·Rb·Rc 依序右乘,固定角是 Rc·Rb·Ra 依序左乘"
                      "(notebook 01 §2)。",
    "column-order": "角度(或符號 t1, t2, t3)的排列順序不對:第 k 欄要放第 k 次旋轉(依 `sequence` 的字母順序)的角度。",
    "matlab-layout": "陣列的維度排成了 MATLAB 的 `[3, 3, nframes]` 或 `[3, nframes]`:這份作業的第一個維度是時間,"
                     "`[nframes, 3, 3]` 與 `[nframes, 3]`。",
    "three-frames": "三幀的尤拉角(`[3, 3]`)被當成了一個旋轉矩陣:依講義,它們要轉成三個矩陣 `[3, 3, 3]`。",
    "nan-frames": "有缺漏 (NaN) 的幀,結果的那一幀也要是 NaN,而且不能報錯、不能影響其他幀"
                  "(對整個陣列做檢查或平均時,先排除 NaN 的幀)。",
    "gimbal-lock": "離萬向鎖遠的幀都對,t2 也都對,但在萬向鎖或它附近,t1 與 t3 重建出的矩陣誤差太大:"
                   "那裡只有 t1 ± t3 有意義(工作簿的約定見 notebook 01 §7)。",
    "solution-branch": "你回傳的是另一組合法的解(解 2):`solution=1` 要取講義式 (七)–(九) 的分支,"
                       "Cardan 順序 cos t2 > 0、經典尤拉順序 sin t2 > 0。",
    "offset-order": "Rc1 與 Rc2 對調了:`method=1` 是 `Rs.T @ Rd`,`method=2` 是 `Rd @ Rs.T`(講義式 (二十二)、(二十三))。",
    "left-right": "左右側的正負號用錯了:z 軸永遠指向受試者的右方,在右腿是外側、在左腿是內側,"
                  "所以公式裡的 ± 要隨 `side` 改變(見 `lib/segments.py` 開頭的表)。",
    "not-a-rotation": "結果不是旋轉矩陣(不正交,或行列式為 −1):檢查每個軸有沒有單位化、外積的順序,以及三個軸是否構成右手系。",
    "symbol-names": "符號的名稱不對:依旋轉順序用 `sympy.symbols('t1 t2 t3')`(任意長度就是 t1 … tn)。",
    "elemental-sign": "有一個基本旋轉矩陣的 sin 正負號放反了(等於轉了 −θ):對照講義式 (一)–(三)。",
    "origin": "旋轉的部分是對的,但原點或平移不對:檢查肢段的原點是哪一顆標記點,以及全局→局部要先減 `V` 再旋轉、"
              "局部→全局要先旋轉再加 `V`。",
    "quadrant": "有一個角落在錯的象限或正負號反了:用 `np.arctan(y / x)` 的角只會在 (−90°, 90°) 之內,"
                "要用 `np.arctan2(y, x)`(分子、分母各自的正負號決定象限);或是反推公式裡少了一個負號。"
                "逐一對照 t1、t2、t3 的公式與矩陣元素的正負號。",
    "skipped-frame": "有幾幀沒有算:那幾幀的結果還是全部為 0(陣列預先配置後,迴圈少跑了那幾幀),其他幀都對。",
    "frame-shift": "結果錯開了一幀:你的第 k 幀是正確答案的第 k ± 1 幀(迴圈或切片的索引差了 1)。",
    "euler-sign": "兩個角的正負號(或象限)同時不對:你的角度是正確答案經過 t → −t 或 t → 180° − t 之後的值,"
                  "像是把另一個旋轉順序的公式正負號原封不動套用到這個順序(每個順序的正負號不一定相同)。",
    "global-relative": "你的關節矩陣是在全局座標下表示的相對旋轉(R_g2d·R_g2pᵀ 或 R_g2p·R_g2dᵀ),"
                       "不是遠端肢段在近端肢段座標下的方向 R_p2d。",
    "segment-pair": "至少有一個關節的矩陣是另一對肢段之間的相對旋轉:那個關節的近端或遠端肢段不對。",
    "static-first-frame": "你的 Rs 只用了靜態試驗的一幀(第一個有效幀),沒有用到其他有效的幀。",
    "absolute-difference": "幀的位置是對的,但回傳的差是絕對值:差要帶正負號(after − before)。",
    "difference-sign": "幀的位置是對的,但差的正負號反了:你的差是 before − after。",
    "one-based": "差是對的,但幀號多了 1:你回傳的幀號是從 1 起算的(MATLAB 的習慣),這份作業的幀號是從 0 起算的陣列索引。",
    "window-index": "差是對的,但幀號是在 `within` 篩選之後的陣列裡的位置,不是整個試驗的幀號。",
    "outside-window": "你找到的幀在 `within` 之外:差最大的幀只能從 `within` 為 True 的幀裡找。",
    "missing-transpose": "Rs 少了轉置:扣除靜態姿勢要乘上它的反矩陣 Rsᵀ,你的結果是直接乘 Rs"
                         "(講義式 (二十二)、(二十三):`Rs.T`,不是 `Rs`)。",
}

#: Where one tag's sentence would not be true of a function's result, that function's own sentence.
SENTENCES = {
    ("Rot2Ang", "transposed"): "你的角度是轉置矩陣 Rᵀ 的角度:反推公式裡的 R(i,j) 讀成了 R(j,i)(列與行對調)。",
    ("RotAngConvert", "transposed"): "你的角度是轉置矩陣 Rᵀ 的角度:反推公式裡的 R(i,j) 讀成了 R(j,i)(列與行對調)。",
    ("Rot2Ang", "fixed-vs-euler"): "你算出的是固定角 (fixed angles),不是尤拉角:尤拉角 `'abc'` 是 R = Ra(t1)·Rb(t2)·Rc(t3)"
                                   "(繞移動軸、依序右乘,notebook 01 §2)。",
    ("RotAngConvert", "fixed-vs-euler"): "你算出的是固定角 (fixed angles),不是尤拉角:尤拉角 `'abc'` 是 "
                                         "R = Ra(t1)·Rb(t2)·Rc(t3)(繞移動軸、依序右乘,notebook 01 §2)。",
    ("RotAngConvFix", "fixed-vs-euler"): "你算出的是尤拉角,不是固定角:固定角 `'abc'` 是 R = Rc(t3)·Rb(t2)·Ra(t1)"
                                         "(每次都繞全局的固定軸、依序左乘,notebook 01 §2)。",
    ("RotAngConvFix", "column-order"): "三個固定角的欄位順序不對:你的第 k 欄不是繞 `sequence` 第 k 個字母"
                                       "(第 k 次、繞固定軸)的角度。",
    ("joint_rotations", "transposed"): "你的結果是 R_p2d 的轉置 R_d2p:近端與遠端肢段的角色對調了。",
    ("static_joint_rotations", "transposed"): "你的 Rs 是正確答案的轉置 R_d2p:近端與遠端肢段的角色對調了。",
    ("joint_rotations", "missing-transpose"): "你的關節矩陣是 R_g2p·R_g2d:近端的 R_g2p 少了轉置。",
    ("static_joint_rotations", "missing-transpose"): "你的 Rs 是 R_g2p·R_g2d:近端的 R_g2p 少了轉置。",
    ("static_joint_rotations", "not-a-rotation"): "你的 Rs 不是旋轉矩陣(不正交):幾個旋轉矩陣逐元素的平均,"
                                                  "本身不是旋轉矩陣。",
    ("CoordG2L", "transposed"): "旋轉矩陣用反了:全局→局部要乘 R 的轉置,P_local = Rᵀ·(P − V),不是 R·(P − V)。",
    ("CoordL2G", "transposed"): "旋轉矩陣用反了:局部→全局要乘 R 本身,P = R·P_local + V,不是 Rᵀ·P_local + V。",
}


def sentence(function: str, tag: str) -> str:
    """The diagnosis of ``tag`` for a result of ``function`` (its own sentence where the general one is not true)."""
    return SENTENCES.get((function, tag), TAGS[tag])


# --------------------------------------------------------------------------- the data


@dataclass(frozen=True)
class ResultOf:
    """An argument that is the (normalised) result of an earlier call of the same check."""

    call: int


@dataclass
class Call:
    """One call of a handout function and what its result is judged against.

    ``args`` / ``kwargs`` hold plain values, arrays, mappings of marker names to
    arrays, or :class:`ResultOf`.  ``data`` holds ``expected`` and the judge's
    extras; ``variants`` the results of known mistakes, by tag.  ``judge`` None:
    the result only feeds a later call.  ``error_tag``: the diagnosis when the
    call raises (e.g. a NaN frame that makes the function raise).
    """

    args: list
    kwargs: dict
    label: str
    judge: str | None
    output: str = "array"  # how the result is normalised: 'array', 'formula', 'frames', 'joint:<j>', 'static:<j>'
    data: dict = field(default_factory=dict)
    variants: dict = field(default_factory=dict)
    error_tag: str | None = None
    hidden: bool = False  # a hidden call: nothing the submission says about it reaches the student


@dataclass
class Check:
    """One graded (or, with 0 points, advisory) property of one handout function."""

    id: str
    function: str
    exercise: str
    points: float
    what: str
    calls: list


def _encode(value, key: str, arrays: dict):
    if isinstance(value, np.ndarray):
        for known, array in arrays.items():  # one copy of an input shared by several calls
            if array is value:
                return {"array": known}
        arrays[key] = value
        return {"array": key}
    if isinstance(value, ResultOf):
        return {"result_of": value.call}
    if isinstance(value, dict):
        return {"mapping": {name: _encode(v, f"{key}.{name}", arrays) for name, v in value.items()}}
    return value


def _decode(value, arrays):
    if isinstance(value, dict) and "array" in value:
        return arrays[value["array"]]
    if isinstance(value, dict) and "result_of" in value:
        return ResultOf(value["result_of"])
    if isinstance(value, dict) and "mapping" in value:
        return {name: _decode(v, arrays) for name, v in value["mapping"].items()}
    return value


def save_checks(checks: list[Check], stem: Path) -> None:
    """Write ``checks`` as ``<stem>.json`` (what is checked) and ``<stem>.npz`` (the arrays)."""
    arrays: dict[str, np.ndarray] = {}
    entries = []
    for check in checks:
        calls = []
        for k, call in enumerate(check.calls):
            prefix = f"{check.id}/{k}"
            calls.append({
                "label": call.label,
                "judge": call.judge,
                "output": call.output,
                "error_tag": call.error_tag,
                "args": [_encode(a, f"{prefix}/arg{i}", arrays) for i, a in enumerate(call.args)],
                "kwargs": {n: _encode(v, f"{prefix}/{n}", arrays) for n, v in call.kwargs.items()},
                "data": {n: _encode(v if isinstance(v, np.ndarray) else np.asarray(v), f"{prefix}/{n}", arrays)
                         for n, v in call.data.items()},
                "variants": {tag: [_encode(v, f"{prefix}/{tag}.{j}", arrays) for j, v in enumerate(vs)]
                             for tag, vs in call.variants.items()},
            })
        entries.append({"id": check.id, "function": check.function, "exercise": check.exercise,
                        "what": check.what, "calls": calls})  # points: course.toml's, when read
    stem.parent.mkdir(parents=True, exist_ok=True)
    stem.with_suffix(".json").write_text(json.dumps({"atol": ATOL, "checks": entries}, indent=1, ensure_ascii=False)
                                         + "\n", encoding="utf-8")
    np.savez_compressed(stem.with_suffix(".npz"), **arrays)


def load_checks(stem: Path = PUBLIC, spec: "course.Course | None" = None) -> list[Check]:
    """The checks stored by :func:`save_checks` (the public ones by default), with the course's points."""
    spec = spec or course.current()
    try:
        meta = json.loads(stem.with_suffix(".json").read_text(encoding="utf-8"))
        with np.load(stem.with_suffix(".npz"), allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError) as exc:
        raise ValueError(f"{stem}.json/.npz: the check data cannot be read ({exc})") from None
    checks = []
    for entry in meta["checks"]:
        calls = [Call(args=[_decode(a, arrays) for a in c["args"]],
                      kwargs={n: _decode(v, arrays) for n, v in c["kwargs"].items()},
                      label=c["label"], judge=c["judge"], output=c["output"], error_tag=c["error_tag"],
                      data={n: _decode(v, arrays) for n, v in c["data"].items()},
                      variants={t: [_decode(v, arrays) for v in vs] for t, vs in c["variants"].items()})
                 for c in entry["calls"]]
        checks.append(Check(entry["id"], entry["function"], entry["exercise"], spec.points_of(entry["id"]),
                            entry["what"], calls))
    return checks


# --------------------------------------------------------------------------- calling


def resolve(value, results: list):
    """An argument ready to pass: arrays copied (a function may write into its input), results filled in."""
    if isinstance(value, ResultOf):
        return np.array(results[value.call], dtype=float)
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, dict):
        return {name: resolve(v, results) for name, v in value.items()}
    return value


def formula_symbols(matrix) -> list:
    """Free symbols of a sympy matrix in the order t1, t2, ..., t10 (by name length, then name)."""
    return sorted(matrix.free_symbols, key=lambda s: (len(s.name), s.name))


def normalize(result, output: str, data: dict):
    """A call's result in the form its judge compares.

    ``'array'``: a float array.  ``'formula'``: ``{"symbols": [names], "shape": [3, 3],
    "values": [npoints, 3, 3]}``, the sympy matrix evaluated at ``data["points"]``
    (radians; ``t_k`` takes column ``k - 1``).  ``'frames'``: ``(R, V)`` from a
    segment function's ``(Rg2x, Vg2x, ...)``.  ``'joint:hip'``: the ``'hip'`` entry of a dict of
    joint matrices, a float array.  ``'static:hip'``: the same entry, one ``(3, 3)`` matrix, as a stack of one.

    Raises
    ------
    TypeError
        The result is not of the expected kind (the message says what arrived).
    """
    if output == "formula":
        import sympy as sp

        if not isinstance(result, sp.MatrixBase):
            raise TypeError(f"expected a sympy Matrix, got {type(result).__name__}")
        symbols = formula_symbols(result)
        names = [s.name for s in symbols]
        points = np.asarray(data["points"], dtype=float)
        index = {f"t{k + 1}": k for k in range(points.shape[1])}
        if set(names) <= set(index):
            # each point substituted as exact-enough Floats and evaluated (2-3 times faster than lambdify's
            # code generation, which was a third of a submission's grading; the same values to 1e-16)
            values = np.stack([np.array(result.xreplace({s: sp.Float(float(p[index[s.name]]), 30) for s in symbols})
                                        .evalf(17), dtype=float)
                               for p in points]) if result.shape == (3, 3) else np.zeros((0, 3, 3))
        else:
            values = np.zeros((0, 3, 3))
        return {"symbols": names, "shape": list(result.shape), "values": values}
    if output.startswith(("joint:", "static:")):
        kind, key = output.split(":", 1)
        if not isinstance(result, Mapping):
            raise TypeError(f"expected a dict of joint matrices ('hip', 'knee', 'ankle'), got {type(result).__name__}")
        if key not in result:
            raise TypeError(f"the dict has no {key!r} (its keys: {', '.join(map(repr, result)) or 'none'})")
        array = _as_array(result[key])
        if kind == "static":
            if array.shape != (3, 3):
                raise TypeError(f"{key!r}: expected one matrix of shape (3, 3), got shape {list(array.shape)}")
            array = array[np.newaxis]
        return array
    if output == "frames":
        if not isinstance(result, (tuple, list)) or len(result) < 2:
            raise TypeError(f"expected a tuple (Rg2x, Vg2x, ...), got {type(result).__name__}")
        return tuple(_as_array(part) for part in result[:2])
    return _as_array(result)


def _as_array(value) -> np.ndarray:
    array = np.asarray(value)
    if array.dtype.kind not in "biuf":
        raise TypeError(f"expected a numeric array, got {type(value).__name__} of {array.dtype}")
    return array.astype(float)


# --------------------------------------------------------------------------- judging


@dataclass
class Verdict:
    """The judgement of one call: passed, the worst difference, why, and the likely mistake."""

    passed: bool
    worst: float | None  # in ``unit``
    why: str
    tag: str | None = None
    unit: str = ""


def _wrap(deg):
    """Angles (degrees) folded into [-180, 180)."""
    return (np.asarray(deg) + 180.0) % 360.0 - 180.0


def _gap_rows(a: np.ndarray) -> np.ndarray:
    """Frames (first axis) that hold a NaN anywhere."""
    return np.isnan(a.reshape(a.shape[0], -1)).any(axis=1)


def _max_abs(got: np.ndarray, want: np.ndarray) -> float:
    """max |got - want| over the frames that are not gaps of ``want`` (inf if ``got`` has NaN there)."""
    keep = ~_gap_rows(want)
    if not keep.any():
        return 0.0
    diff = np.abs(got[keep] - want[keep])
    return float("inf") if np.isnan(diff).any() else float(diff.max(initial=0.0))


def _matches(got: np.ndarray, variant: np.ndarray, tol: float = ATOL) -> bool:
    """``got`` agrees with a stored mistake's result, which holds the first frames only."""
    return got.shape[1:] == variant.shape[1:] and _max_abs(got[:len(variant)], variant) <= tol


def _gaps_kept(got: np.ndarray, want: np.ndarray) -> bool:
    """Every gap frame of ``want`` is all-NaN in ``got``."""
    gaps = _gap_rows(want)
    return bool(np.isnan(got[gaps]).all()) if gaps.any() else True


def _angle_error(got: np.ndarray, want: np.ndarray, data: dict) -> np.ndarray:
    """Per frame: the difference of two angle triples as the matrix they rebuild (radians, first order)."""
    order = list(data.get("order", [0, 1, 2]))
    d = _wrap(got[:, order] - want[:, order])
    combined = _wrap(d[:, 0] + data["lock_sign"] * d[:, 2])
    far = np.asarray(data["cond"]) * np.maximum(np.abs(d[:, 0]), np.abs(d[:, 2]))
    return np.deg2rad(np.maximum.reduce([np.abs(d[:, 1]), np.abs(combined), far]))


def _angles_error(got: np.ndarray, data: dict, branch_only: bool) -> np.ndarray:
    """Per-frame error against solution 1 (and, unless ``branch_only``, the smaller one against solution 2)."""
    err = _angle_error(got, data["expected"], data)
    if not branch_only:
        err = np.minimum(err, _angle_error(got, data["sol2"], data))
    return err


def _frames_worst(err: np.ndarray, want: np.ndarray) -> float:
    keep = ~_gap_rows(want)
    if not keep.any():
        return 0.0
    e = err[keep]
    return float("inf") if np.isnan(e).any() else float(e.max(initial=0.0))


def _first_frame(bad: np.ndarray) -> str:
    """``; first at frame 3 (of 5 frames)`` for a per-frame bool array (0-based, as the arrays are)."""
    bad = np.asarray(bad, dtype=bool)
    if not bad.any():
        return ""
    k = int(np.flatnonzero(bad)[0])
    return f"; first at frame {k} ({int(bad.sum())} of {bad.size} frames wrong)"


def _frame_tag(got: np.ndarray, want: np.ndarray, bad: np.ndarray, rows_ok) -> str | None:
    """``skipped-frame`` when only a few frames are wrong and each of them is all zeros; ``frame-shift`` when
    the result is the expected one moved by one frame (``rows_ok(got_rows, want_rows)``: every frame right)."""
    n = len(want)
    if 0 < bad.sum() <= max(1, n // 10) and np.all(got[bad] == 0):
        return "skipped-frame"
    if n >= 3 and (rows_ok(slice(1, None), slice(None, -1)) or rows_ok(slice(None, -1), slice(1, None))):
        return "frame-shift"
    return None


#: Per column of three angles: unchanged, negated, or its supplement (180 - t); every pattern but the identity.
_SIGN_PATTERNS = [p for p in itertools.product((0, 1, 2), repeat=3) if any(p)]


def _signed(got: np.ndarray, pattern) -> np.ndarray:
    out = got.copy()
    for k, how in enumerate(pattern):
        if how == 1:
            out[:, k] = -out[:, k]
        elif how == 2:
            out[:, k] = 180.0 - out[:, k]
    return out


def _sliced(data: dict, rows: slice, n: int) -> dict:
    """The judge's per-frame data for some frames only (``expected``, ``sol2``, ``cond``, ``lock_sign``)."""
    return {k: (v[rows] if isinstance(v, np.ndarray) and v.ndim >= 1 and len(v) == n and k != "order" else v)
            for k, v in data.items()}


def _shape_note(got: np.ndarray, want: np.ndarray) -> str:
    return f"shape {list(got.shape)}, expected {list(want.shape)}"


def _is_rotation_stack(R: np.ndarray) -> bool:
    if R.ndim != 3 or R.shape[1:] != (3, 3):
        return False
    keep = ~_gap_rows(R)
    if not keep.any():
        return True
    err, det = rotation_defects(R[keep])
    return bool((err < 1e-6).all() and (det > 0).all())


_PERMUTATIONS = [list(p) for p in itertools.permutations(range(3)) if list(p) != [0, 1, 2]]
_TWO_AXES_FLIPPED = [np.diag(d) for d in ((-1.0, 1.0, -1.0), (1.0, -1.0, -1.0), (-1.0, -1.0, 1.0))]


#: How a difference is printed: every number says what it measures.
ENTRIES, MM, DEG = "(matrix entries)", "mm", "deg"


def _difference(worst: float, unit: str, tol: float | None = None) -> str:
    """``max difference 3.1e+00 mm > 1e-06 mm``; matrix entries have no unit and say so once, at the end."""
    if unit == ENTRIES:
        return f"max difference {worst:.1e}" + (f" > {tol:g}" if tol is not None else "") + f" {ENTRIES}"
    return f"max difference {worst:.1e} {unit}" + (f" > {tol:.1e} {unit}" if tol is not None else "")


def _compare(got: np.ndarray, want: np.ndarray, tol: float, unit: str = ENTRIES) -> tuple:
    """First look at a result of the expected shape: ``(verdict, worst, why)``.

    ``verdict`` is the final one when the gaps are wrong or the result is within
    ``tol``; else None, and ``why`` says by how much it misses (for the diagnoses).
    """
    worst = _max_abs(got, want)
    if not _gaps_kept(got, want):
        return Verdict(False, worst, "a NaN frame of the input did not give a NaN frame", "nan-frames"), worst, ""
    if worst <= tol:
        return Verdict(True, worst, _difference(worst, unit), unit=unit), worst, ""
    if np.isinf(worst) and _gap_rows(want).any():
        return Verdict(False, worst, "NaN in frames that have no gap", "nan-frames"), worst, ""
    return None, worst, _difference(worst, unit, tol)


def _judge_matrices(got, call: Call) -> Verdict:
    want = call.data["expected"]
    if got.shape != want.shape:
        if got.ndim == 3 and got.shape == want.shape[1:] + want.shape[:1]:
            moved = np.moveaxis(got, -1, 0)
            if _max_abs(moved, want) <= ATOL:
                return Verdict(False, None, _shape_note(got, want), "matlab-layout")
        return Verdict(False, None, _shape_note(got, want), call.error_tag if call.error_tag == "three-frames" else None)
    decided, worst, why = _compare(got, want, ATOL)
    if decided:
        return decided
    if call.error_tag == "nan-frames" and (_gap_rows(got) & ~_gap_rows(want)).any():  # an input's NaN frame
        return Verdict(False, worst, "NaN in the result: an input's NaN frame was not left out", "nan-frames")
    frame_err = np.abs(got - want).reshape(len(want), -1).max(axis=1)
    bad = ~(frame_err <= ATOL) & ~_gap_rows(want)
    why += _first_frame(bad)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        i, j = np.unravel_index(int(np.nanargmax(np.abs(got[k] - want[k]))), want.shape[1:])
        why += f", element ({i}, {j})"
    for tag, variants in call.variants.items():
        if any(_matches(got, v) for v in variants):
            return Verdict(False, worst, why, tag)
    if _max_abs(np.swapaxes(got, -1, -2), want) <= ATOL:
        return Verdict(False, worst, why, "transposed")
    tag = _frame_tag(got, want, bad, lambda g, w: _max_abs(got[g], want[w]) <= ATOL)
    if tag:
        return Verdict(False, worst, why, tag)
    if not _is_rotation_stack(got):
        return Verdict(False, worst, why, "not-a-rotation")
    return Verdict(False, worst, why)


def _judge_angles(got, call: Call, branch_only: bool = False) -> Verdict:
    data, want = call.data, call.data["expected"]
    if got.shape != want.shape:
        if got.shape == want.shape[::-1] and _frames_worst(_angles_error(got.T, data, branch_only), want) <= ATOL:
            return Verdict(False, None, _shape_note(got, want), "matlab-layout")
        return Verdict(False, None, _shape_note(got, want))
    err = _angles_error(got, data, branch_only)
    worst = _frames_worst(err, want)
    if not _gaps_kept(got, want):
        return Verdict(False, worst, "a NaN frame of the input did not give NaN angles", "nan-frames")
    shown = float(np.rad2deg(worst))  # printed in degrees: the rotation the angles rebuild, to first order
    if worst <= ATOL:
        return Verdict(True, shown, _difference(shown, DEG) + " (as the rotation they rebuild)", unit=DEG)
    why = _difference(shown, DEG, float(np.rad2deg(ATOL))) + " (as the rotation they rebuild)"
    if np.isinf(worst) and _gap_rows(want).any():
        return Verdict(False, worst, "NaN in frames that have no gap", "nan-frames")
    if branch_only and _frames_worst(_angle_error(got, data["sol2"], data), want) <= ATOL:
        return Verdict(False, worst, why, "solution-branch")

    def passes(candidate):
        return _frames_worst(_angles_error(candidate, data, branch_only), want) <= ATOL

    keep = ~_gap_rows(want)
    bad = ~(err <= ATOL) & keep
    why += _first_frame(bad)
    if passes(np.rad2deg(got)) or passes(np.deg2rad(got)):
        return Verdict(False, worst, why, "radians")
    if any(passes(got[:, p]) for p in _PERMUTATIONS):
        return Verdict(False, worst, why, "column-order")
    n = len(want)

    def rows_ok(g, w):
        return _frames_worst(_angles_error(got[g], _sliced(data, w, n), branch_only), want[w]) <= ATOL

    tag = _frame_tag(got, want, bad, rows_ok)
    if tag:
        return Verdict(False, worst, why, tag)
    def close(a, b):
        return np.nanmax(np.abs(_wrap(a - b)), initial=0.0) <= 1e-6

    for tag, variants in call.variants.items():
        # a mistake that leaves the first frames unchanged says nothing about them: it must differ there
        if any(close(got[:len(v)], v) and not close(want[:len(v)], v) for v in variants):
            return Verdict(False, worst, why, tag)
    for pattern in _SIGN_PATTERNS:  # two or more angles negated or supplemented: a sign pattern copied over
        if sum(1 for how in pattern if how) >= 2 and passes(_signed(got, pattern)):
            return Verdict(False, worst, why, "euler-sign")
    near = np.asarray(data["cond"]) < NEAR_LOCK
    order = list(data.get("order", [0, 1, 2]))
    t2_right = np.minimum(np.abs(_wrap(got[:, order[1]] - want[:, order[1]])),
                          np.abs(_wrap(got[:, order[1]] - data["sol2"][:, order[1]]))) <= np.rad2deg(ATOL)
    # proven only when every failing frame is next to lock, its t2 is right, and the frames away from lock pass
    if near.any() and (~near & keep).any() and np.nanmax(np.where(near, 0.0, err)) <= ATOL and \
            np.all(t2_right[bad]):
        return Verdict(False, worst, why + f"; the {int(np.count_nonzero(near & (err > ATOL)))} failing frame(s) "
                       "are next to gimbal lock", "gimbal-lock")
    return Verdict(False, worst, why)


def _judge_formula(got: dict, call: Call) -> Verdict:
    n = int(call.data["nsym"])
    names = [f"t{k + 1}" for k in range(n)]
    if got["shape"] != [3, 3]:
        return Verdict(False, None, f"a matrix of shape {got['shape']}, expected [3, 3]")
    if got["symbols"] != names:
        wrong = [s for s in got["symbols"] if not re.fullmatch(r"t\d+", s)]
        return Verdict(False, None, f"symbols {got['symbols']}, expected {names}", "symbol-names" if wrong else None)
    values, want = got["values"], call.data["expected"]
    worst = _max_abs(values, want)
    if worst <= ATOL:
        return Verdict(True, worst, _difference(worst, ENTRIES) + f" at {len(want)} points", unit=ENTRIES)
    why = _difference(worst, ENTRIES, ATOL) + f" at {len(want)} points"
    for tag, variants in call.variants.items():
        if any(_matches(values, v) for v in variants):
            return Verdict(False, worst, why, tag)
    if _max_abs(np.swapaxes(values, -1, -2), want) <= ATOL:
        return Verdict(False, worst, why, "transposed")
    return Verdict(False, worst, why)


def _judge_frames(got: tuple, call: Call) -> Verdict:
    R, V = got
    want_R, want_V = call.data["expected"], call.data["origin"]
    if R.shape != want_R.shape:
        if R.ndim == 3 and R.shape == (3, 3, want_R.shape[0]) and _max_abs(np.moveaxis(R, -1, 0), want_R) <= ATOL:
            return Verdict(False, None, "Rg2x " + _shape_note(R, want_R), "matlab-layout")
        return Verdict(False, None, "Rg2x " + _shape_note(R, want_R))
    worst = _max_abs(R, want_R)
    if not _gaps_kept(R, want_R):
        return Verdict(False, worst, "a frame with a missing marker did not give a NaN frame", "nan-frames")
    if worst > ATOL:
        why = "Rg2x: " + _difference(worst, ENTRIES, ATOL)
        if np.isinf(worst) and _gap_rows(want_R).any():
            return Verdict(False, worst, "Rg2x: NaN in frames where no marker is missing", "nan-frames")
        if _max_abs(np.swapaxes(R, -1, -2), want_R) <= ATOL:
            return Verdict(False, worst, why, "transposed")
        if any(_max_abs(R @ D, want_R) <= ATOL for D in _TWO_AXES_FLIPPED):
            return Verdict(False, worst, why, "left-right")
        if any(_max_abs(R[:, :, p], want_R) <= ATOL for p in _PERMUTATIONS):
            return Verdict(False, worst, why, "column-order")
        if not _is_rotation_stack(R):
            return Verdict(False, worst, why, "not-a-rotation")
        return Verdict(False, worst, why)
    if V.shape != want_V.shape:
        return Verdict(False, None, "Vg2x " + _shape_note(V, want_V), "origin")
    worst_V = _max_abs(V, want_V)
    if worst_V > ATOL_MM:
        return Verdict(False, worst_V, "Vg2x: " + _difference(worst_V, MM, ATOL_MM), "origin", unit=MM)
    return Verdict(True, worst, f"max difference {worst:.1e} (Rg2x entries), {worst_V:.1e} mm (Vg2x)", unit=ENTRIES)


def _judge_points(got, call: Call) -> Verdict:
    want = call.data["expected"]
    if got.shape != want.shape:
        if got.shape == want.shape[::-1] and _max_abs(got.T, want) <= ATOL_MM:
            return Verdict(False, None, _shape_note(got, want), "matlab-layout")
        return Verdict(False, None, _shape_note(got, want))
    decided, worst, why = _compare(got, want, ATOL_MM, MM)
    if decided:
        return decided
    for tag, variants in call.variants.items():
        if any(_matches(got, v, ATOL_MM) for v in variants):
            return Verdict(False, worst, why, tag)
    return Verdict(False, worst, why)


def _judge_largest(got, call: Call) -> Verdict:
    """``(frame, difference)`` of :func:`lib.joints.largest_difference`: the frame exactly, the difference to 1e-9."""
    want = call.data["expected"]
    if got.shape != (2,):
        return Verdict(False, None, f"a result of shape {list(got.shape)}, expected (frame, difference)")
    frame, diff = got
    if np.isnan(got).any():
        return Verdict(False, None, f"frame {frame:g}, difference {diff:g}: NaN frames must not count", "nan-frames")
    worst = abs(float(diff - want[1]))
    if frame == want[0] and worst <= 1e-9 * max(1.0, abs(want[1])):
        return Verdict(True, worst, _difference(worst, DEG) + " (difference), frame exact", unit=DEG)
    why = f"frame {frame:g} with difference {diff:+.6g} deg; expected frame {int(want[0])} with {want[1]:+.6g} deg"
    for tag, variants in call.variants.items():
        if any(v[0] == frame and abs(v[1] - diff) <= 1e-9 * max(1.0, abs(v[1])) for v in variants):
            return Verdict(False, worst, why, tag)
    return Verdict(False, worst, why)


JUDGES = {
    "matrices": _judge_matrices,
    "largest": _judge_largest,
    "angles": _judge_angles,
    "branch": lambda got, call: _judge_angles(got, call, branch_only=True),
    "formula": _judge_formula,
    "frames": _judge_frames,
    "points": _judge_points,
}


def judge(call: Call, got) -> Verdict:
    """Judge a normalised result (see :func:`normalize`) against ``call``'s expected result."""
    with np.errstate(invalid="ignore", over="ignore"):
        return JUDGES[call.judge](got, call)


def error_verdict(call: Call, kind: str, message: str) -> Verdict:
    """The verdict of a call that raised ``kind`` (an exception's class name) or, with ``kind=""``, whose
    result was unusable (then ``call.error_tag``, the diagnosis of a call that *raises*, does not apply)."""
    if kind == "NotImplementedError":
        return Verdict(False, None, "raised NotImplementedError", "not-implemented")
    return Verdict(False, None, f"raised {kind}: {message}" if kind else message, call.error_tag if kind else None)


# --------------------------------------------------------------------------- results


@dataclass
class Outcome:
    """The result of one check, the one record of it: a line of ``check()``, of a grade report, of the feedback."""

    id: str
    function: str
    exercise: str
    points: float
    what: str
    passed: bool
    why: str
    tag: str | None = None
    seconds: float = 0.0  # how long its calls took (the grader reports it)

    @property
    def hint(self) -> str | None:
        """The diagnosis: one zh-TW sentence and the tag in brackets (None when passed or unknown)."""
        return f"{sentence(self.function, self.tag)} [{self.tag}]" if self.tag else None

    @property
    def case(self) -> str:
        """What the check checks (:attr:`what`), as the grader's reports name it."""
        return self.what

    @property
    def earned(self) -> float:
        return self.points if self.passed else 0


class CheckRun:
    """One check being run, by whatever calls the function: the self-check in this process
    (:func:`run_check`) or the grader through its sandbox.  The caller makes each call of :meth:`calls` in
    order and hands over what came back (:meth:`took`, :meth:`raised`, :meth:`failed`); this judges it,
    says when to stop (the first failure decides) and gives the :class:`Outcome`."""

    def __init__(self, check: Check):
        self.check = check
        self.verdicts: list[tuple[Call, Verdict]] = []
        self.stopped = False
        self.seconds = 0.0

    def calls(self, hidden: bool | None = None):
        """``(index, call)`` of the calls still to make (``hidden``: only the hidden or only the public ones)."""
        return [(k, c) for k, c in enumerate(self.check.calls) if hidden is None or c.hidden == hidden]

    def took(self, call: Call, got) -> Verdict | None:
        """A call's normalised result: judged (None for a call that only feeds a later one)."""
        if call.judge is None:
            return None
        try:
            verdict = judge(call, got)
        except Exception as exc:  # noqa: BLE001 - a malformed result is a failed check
            verdict = Verdict(False, None, f"unusable result ({type(exc).__name__}: {str(exc)[:200]})")
        verdict = self.judged(call, verdict)
        return self.failed(call, verdict) if not verdict.passed else self._add(call, verdict)

    def judged(self, call: Call, verdict: Verdict) -> Verdict:
        """What is recorded of a judged call's verdict: the verdict itself (the grader redacts hidden ones)."""
        return verdict

    def raised(self, call: Call, kind: str, message: str) -> Verdict:
        """A call that raised ``kind`` (an exception's class name) with ``message``."""
        return self.failed(call, error_verdict(call, kind, message))

    def failed(self, call: Call, verdict: Verdict) -> Verdict:
        self.stopped = True
        return self._add(call, verdict)

    def _add(self, call: Call, verdict: Verdict) -> Verdict:
        self.verdicts.append((call, verdict))
        return verdict

    def outcome(self) -> Outcome:
        o = outcome(self.check, self.verdicts)
        o.seconds = round(self.seconds, 3)
        return o


def outcome(check: Check, verdicts: list[tuple[Call, Verdict]]) -> Outcome:
    """The outcome of a check from the verdicts of its judged calls (the first failure decides)."""
    for call, verdict in verdicts:
        if not verdict.passed:
            where = f"{call.label}: " if call.label else ""
            return Outcome(check.id, check.function, check.exercise, check.points, check.what, False,
                           where + verdict.why, verdict.tag)
    worst = max((v.worst for _, v in verdicts if v.worst is not None), default=0.0)
    unit = next((v.unit for _, v in verdicts if v.unit), ENTRIES)
    cases = f"{len(verdicts)} case{'s' if len(verdicts) != 1 else ''}"
    return Outcome(check.id, check.function, check.exercise, check.points, check.what, True,
                   f"{cases}, {_difference(worst, unit)}")


def run_check(check: Check, function) -> Outcome:
    """Run ``check`` by calling ``function`` in this process (the self-check's executor)."""
    import time
    import warnings

    run, results = CheckRun(check), []
    start = time.perf_counter()
    for _, call in run.calls():
        try:
            args = [resolve(a, results) for a in call.args]
            kwargs = {k: resolve(v, results) for k, v in call.kwargs.items()}
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                result = function(*args, **kwargs)
        except Exception as exc:  # noqa: BLE001 - anything the student's code raises is its failure
            run.raised(call, type(exc).__name__, str(exc))
            break
        try:
            got = normalize(result, call.output, call.data)
        except Exception as exc:  # noqa: BLE001 - a result of the wrong kind (the grader's worker says the same)
            run.raised(call, "", str(exc))
            break
        results.append(got)
        run.took(call, got)
        if run.stopped:
            break
    run.seconds = time.perf_counter() - start
    return run.outcome()
