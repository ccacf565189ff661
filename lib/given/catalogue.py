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
(:func:`judge`) by one of the judges below.  A failure is *diagnosed* only by a
reproduction (:mod:`lib.given.mistakes`): the instructor's error model computes
what the function returns with each realistic mistake (alone and in pairs) on
each call, and a mistake is named when it gives exactly the student's result on
every failing call of the check and leaves its passing calls right.  Besides
those, a few *observations* are facts measured on the result itself
(:data:`OBSERVED`: a NaN frame handled wrongly, a result that is not a rotation).
Where nothing reproduces the result, the failure names its first failing case.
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

import json
import re
import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lib.given import course, mistakes
from lib.given.checks import rotation_defects
from lib.given.messages import label as case_label, say, t
from lib.given.mistakes import Digests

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

#: Each diagnosis: one zh-TW sentence saying what is wrong (never the fix); printed with its tag in brackets.
#: A mistake's tag (the error model's, tools/error_model.py) is given only when the mistake reproduces the
#: result; the observations (OBSERVED) are facts measured on the result itself.
TAGS = {
    # observations
    "not-implemented": "這個函式還是 `raise NotImplementedError`:它的 docstring 說明要做什麼。",
    "nan-frames": "有缺漏 (NaN) 的幀處理錯了:結果的那一幀不是 NaN、函式報錯,或 NaN 影響了其他幀。",
    "not-a-rotation": "結果不是旋轉矩陣(不正交,或行列式為 −1)。",
    "symbol-names": "符號的名稱不是 t1、t2、…(依旋轉順序)。",
    "origin-only": "旋轉的部分是對的,但原點 (Vg2x) 不對。",
    "three-frames": "三幀的尤拉角(`[3, 3]`)被當成了一個旋轉矩陣。",
    # units and options
    "radians": "角度的單位錯了:該是度的地方用了弧度(或反過來)。",
    "t2-radians": "t1、t3 是度,t2 卻是弧度:只有 t2 少了一次換算。",
    "degrees-ignored": "`degrees=False` 被忽略了:角度仍被當成度。",
    "degrees-twice": "角度換算了兩次:度與弧度之間的換算做了兩遍。",
    "degrees-inverted": "度與弧度的換算方向反了:該乘 π/180 的地方乘了 180/π(或反過來)。",
    "t1-radians": "t2、t3 是度,t1 卻是弧度:只有 t1 少了一次換算。",
    "t3-radians": "t1、t2 是度,t3 卻是弧度:只有 t3 少了一次換算。",
    "solution-branch-proper": "經典尤拉 (proper Euler) 順序的兩組解對調了:`solution=1` 給的是 sin t2 < 0 的解"
                              "(`solution=2` 給的是解 1);Cardan 順序的都對。",
    "solution-branch-cardan": "Cardan 順序的兩組解對調了:`solution=1` 給的是 cos t2 < 0 的解"
                              "(`solution=2` 給的是解 1);經典尤拉順序的都對。",
    "solution2-t2-only": "`solution=2` 只有 t2 換成了另一組解,t1 與 t3 還是解 1 的。",
    "solution2-t2-kept": "Cardan 順序的 `solution=2`:t1、t3 是解 2 的,t2 卻還是解 1 的(arcsin 只給得出解 1 的 t2)。",
    "solution2-t2-kept-proper": "經典尤拉順序的 `solution=2`:t1、t3 是解 2 的,t2 卻還是解 1 的(t2 的正負號沒有隨解改變)。",
    "solution2-t1-kept": "`solution=2` 的 t1 還是解 1 的(t2、t3 是解 2 的)。",
    "solution2-t3-kept": "`solution=2` 的 t3 還是解 1 的(t1、t2 是解 2 的)。",
    "solution-branch": "兩組解對調了:`solution=1` 回傳的是解 2(或 `solution=2` 回傳的是解 1)。",
    "solution-ignored": "`solution=2` 被忽略了:回傳的還是解 1。",
    "method-ignored": "`method=2` 被忽略了:回傳的是 Rc1。",
    # layout and shape
    "transposed": "結果是正確答案的轉置 (Rᵀ)。",
    "output-transposed": "結果是正確答案的轉置 (Rᵀ)。",
    "matlab-layout": "陣列排成了 MATLAB 的 `[3, 3, nframes]`:第一個維度不是時間。",
    "squeeze": "只有一幀時,結果的「幀」那一維不見了(例如 `[1, 3, 3]` 變成 `[3, 3]`)。",
    "keeps-stack": "一組輸入(`[3]` 或一個 `[3, 3]`)給出了 `[1, …]` 的堆疊,不是一組結果。",
    "column-order": "三個角(或符號)的欄位順序反了:第 k 欄放的是第 4 − k 次旋轉的角度。",
    "stacked-first": "結果的形狀是 `[3, nframes, 3]`:三個軸疊在第一個維度(`np.stack` 預設的 axis=0),"
                     "第一個維度不是時間。",
    # products and signs
    "fixed-vs-euler": "基本矩陣相乘的順序反了:算出的是 Rc·Rb·Ra(固定角),不是 Ra·Rb·Rc(尤拉角)。",
    "elemental-sign-1": "第 1 個基本旋轉矩陣的 sin 正負號放反了(等於轉了 −t1)。",
    "elemental-sign-2": "第 2 個基本旋轉矩陣的 sin 正負號放反了(等於轉了 −t2)。",
    "elemental-sign-3": "第 3 個基本旋轉矩陣的 sin 正負號放反了(等於轉了 −t3)。",
    "elemental-sign-y": "R_y 的 sin 正負號放反了:每個旋轉順序裡的 R_y 都是(其他軸的都對)。",
    "elemental-sign-all": "每一個基本旋轉矩陣的 sin 正負號都放反了(等於每個角都轉了 −t)。",
    "repeated-angle-2": "第 2 個基本旋轉矩陣用的是 t1,不是 t2:同一個角用了兩次。",
    "repeated-angle-3": "第 3 個基本旋轉矩陣用的是 t2,不是 t3:同一個角用了兩次。",
    "degrees-inside": "公式裡的符號被當成了度(多了 π/180):RotFormula 的 t1、t2、… 是弧度。",
    # inverse formulas
    "quadrant-t1": "t1 都落在 (−90°, 90°) 之內:它失去了象限,像是 arctan(y/x) 算出來的。",
    "quadrant-t3": "t3 都落在 (−90°, 90°) 之內:它失去了象限,像是 arctan(y/x) 算出來的。",
    "atan2-swapped-t1": "t1 的 atan2 兩個引數的順序對調了:算出的是 90° − t1。",
    "atan2-swapped-t3": "t3 的 atan2 兩個引數的順序對調了:算出的是 90° − t3。",
    "transposed-t1": "t1 的公式裡的元素讀成了 R(j,i)(列與行對調);t2、t3 的公式是對的。",
    "transposed-t2": "t2 的公式裡的元素讀成了 R(j,i)(列與行對調);t1、t3 的公式是對的。",
    "transposed-t3": "t3 的公式裡的元素讀成了 R(j,i)(列與行對調);t1、t2 的公式是對的。",
    "lost-sign-1": "t1 的正負號反了:它的公式多了(或少了)一個負號。",
    "lost-sign-2": "t2 的正負號反了:它的公式多了(或少了)一個負號。",
    "lost-sign-3": "t3 的正負號反了:它的公式多了(或少了)一個負號。",
    "epsilon-of-example": "在軸的排列方向和講義例子 zxy 相反的 Cardan 順序上,三個角的正負號都反了:"
                          "zxy 的正負號被用在每一個 Cardan 順序上。",
    "epsilon-of-example-proper": "在軸的排列方向和講義例子 yxy 相反的經典尤拉順序上,t1 與 t3 差了 180°:"
                                 "yxy 的正負號被用在每一個經典尤拉順序上。",
    "epsilon-of-example-t1": "在軸的排列方向和講義例子 zxy 相反的 Cardan 順序上,t1 的正負號反了:"
                             "t1 的公式用了 zxy 的正負號(t2、t3 的是對的)。",
    "epsilon-of-example-t2": "在軸的排列方向和講義例子 zxy 相反的 Cardan 順序上,t2 的正負號反了:"
                             "t2 的公式用了 zxy 的正負號(t1、t3 的是對的)。",
    "epsilon-of-example-t3": "在軸的排列方向和講義例子 zxy 相反的 Cardan 順序上,t3 的正負號反了:"
                             "t3 的公式用了 zxy 的正負號(t1、t2 的是對的)。",
    "epsilon-of-example-proper-t1": "在軸的排列方向和講義例子 yxy 相反的經典尤拉順序上,t1 差了 180°:"
                                    "t1 的公式用了 yxy 的正負號(t3 的是對的)。",
    "epsilon-of-example-proper-t3": "在軸的排列方向和講義例子 yxy 相反的經典尤拉順序上,t3 差了 180°:"
                                    "t3 的公式用了 yxy 的正負號(t1 的是對的)。",
    "element-of-example": "t2 在 zxy 以外的 Cardan 順序上不對:它是由講義例子 zxy 的元素 R(3,2) 算出來的,"
                          "不是這個順序只含 t2 的那個元素。",
    "element-of-example-proper": "t2 在 yxy 以外的經典尤拉順序上不對:它是由講義例子 yxy 的元素 R(2,2) 算出來的,"
                                 "不是這個順序只含 t2 的那個元素。",
    "no-lock-convention": "在萬向鎖上的幀(分子分母都是 0),t1 與 t3 是由 atan2(0, 0) 算出來的:重建出的矩陣不對,"
                          "其他幀都對。",
    "lock-sign-t1": "在萬向鎖 (gimbal lock) 的幀上,t1 的正負號反了(那裡 t3 = 0,繞鎖住軸的整個旋轉在 t1 裡);"
                    "其他幀都對。",
    "lock-sign-t1-case1": "在 t2 = +90°(經典尤拉:t2 = 0°)的萬向鎖幀上,t1 的正負號反了;"
                          "另一種鎖住的幀與其他幀都對。",
    "lock-sign-t1-case2": "在 t2 = −90°(經典尤拉:t2 = 180°)的萬向鎖幀上,t1 的正負號反了;"
                          "另一種鎖住的幀與其他幀都對。",
    "lock-cos-sign": "在萬向鎖的幀上,t1 成了 180° − t1:鎖住時算 t1 的 atan2 裡,cos 那一項的正負號反了;其他幀都對。",
    "lock-t3-sign": "在萬向鎖的幀上,繞鎖住軸的旋轉放進了 t3(t1 = 0),但 t3 的正負號反了;其他幀都對。",
    "lock-t3-case1": "在萬向鎖的幀上,繞鎖住軸的旋轉放進了 t3(t1 = 0),但在 t2 = +90°(經典尤拉:0°)"
                     "的那些幀上 t3 的正負號反了。",
    "lock-t3-case2": "在萬向鎖的幀上,繞鎖住軸的旋轉放進了 t3(t1 = 0),但在 t2 = −90°(經典尤拉:180°)"
                     "的那些幀上 t3 的正負號反了。",
    # loops
    "skipped-frame": "最後一幀沒有算(還是 0),其他幀都對:迴圈少跑了最後一次。",
    "skipped-first-frame": "第一幀沒有算(還是 0),其他幀都對:迴圈從 1 開始。",
    "frame-shift": "結果錯開了一幀:你的第 k 幀是正確答案的第 k + 1 幀。",
    "frame-shift-wrap": "結果錯開了一幀:你的第 k 幀是正確答案的第 k + 1 幀,最後一幀是第 0 幀的。",
    "frame-shift-back": "結果錯開了一幀:你的第 k 幀是正確答案的第 k − 1 幀(第 0 幀是最後一幀的)。",
    # conversions
    "columns-not-reversed": "固定角:旋轉順序倒過來了,角度的欄位卻沒有倒過來。",
    "sequence-not-reversed": "固定角:角度的欄位倒過來了,旋轉順序卻沒有倒過來。",
    "frames-reversed": "固定角:倒過來的是幀的順序(第一個維度),不是三個角的欄位。",
    # the offset
    "offset-order": "Rc1 與 Rc2 對調了:`method=1` 算成了 Rd·Rsᵀ(或 `method=2` 算成了 Rsᵀ·Rd)。",
    "missing-transpose": "少了一個轉置:乘的是 Rs,不是 Rsᵀ。",
    "rd-transposed": "Rd 被轉置了:你的結果用的是 Rdᵀ。",
    "similarity": "Rs 扣了兩次:你的結果是 Rsᵀ·Rd·Rs。",
    # joints
    "global-relative": "你的關節矩陣是 R_g2d·R_g2pᵀ:在全局座標下表示的相對旋轉,不是遠端在近端座標下的方向。",
    "global-relative-2": "你的關節矩陣是 R_g2p·R_g2dᵀ:在全局座標下表示的相對旋轉(方向也反了)。",
    "both-transposed": "你的關節矩陣是 R_g2pᵀ·R_g2dᵀ:遠端的 R_g2d 多了一個轉置。",
    "product-transposed": "你的關節矩陣是 R_g2dᵀ·R_g2pᵀ,也就是 (R_g2p·R_g2d)ᵀ。",
    # static
    "first-frame": "Rs 只用了第一個有效幀,沒有用到其他有效的幀。",
    "last-frame": "Rs 只用了最後一個有效幀,沒有用到其他有效的幀。",
    "mean-of-angles": "Rs 是各幀 ZXY 角度的平均再換回矩陣,不是各幀矩陣的平均。",
    "no-projection": "Rs 是各幀矩陣逐元素的平均,本身不是旋轉矩陣(不正交)。",
    "qr-projection": "平均後的矩陣用 `np.linalg.qr` 的 Q 正交化:Q 的行可能變號,而且它不是最接近平均的旋轉矩陣。",
    "gram-schmidt": "平均後的矩陣用 Gram–Schmidt(QR)正交化:結果是旋轉矩陣,但不是最接近平均的那一個。",
    "column-normalised": "平均後的矩陣只把每一行 (column) 縮放成長度 1:三行彼此不正交,不是旋轉矩陣。",
    "nan-included": "有 NaN 的幀也被平均進去了。",
    # the largest difference
    "absolute-difference": "幀是對的,但回傳的差是絕對值:差沒有帶正負號(after − before)。",
    "difference-sign": "幀是對的,但差的正負號反了:你的差是 before − after。",
    "one-based": "差是對的,但幀號多了 1:幀號是從 1 起算的。",
    "window-index": "差是對的,但幀號是 `within` 篩選之後的陣列裡的位置,不是整個試驗的幀號。",
    "outside-window": "你找到的幀在 `within` 之外:`within` 沒有用上。",
    "magnitudes": "你找的是 |after| − |before| 最大的幀,不是 |after − before| 最大的幀。",
    "magnitudes-value": "你找的是 |after| − |before| 最大的幀,回傳的也是 |after| − |before|,不是帶正負號的 after − before。",
    "window-inverted": "你找的是 `within` 之外的幀:`within` 的 True 與 False 用反了。",
    "window-index-both": "幀號是 `within` 篩選之後的陣列裡的位置,差也是在整個試驗的那個幀號上取的。",
    "argmax-nan": "你的幀是第一個 NaN 的位置:`np.argmax` 遇到 NaN(缺漏的幀,或被設成 NaN 的 `within` 之外的幀)"
                  "就回傳它。",
    "outputs-swapped": "回傳的兩個值順序反了:先是差,再是幀號。",
    "max-not-abs": "你找的是 after − before 最大(最正)的幀,不是 |after − before| 最大的幀。",
    # segments
    "side-sign": "右側對、左側錯:公式裡隨 `side` 改變的正負號,在左側沒有改變。",
    "side-sign-reversed": "兩側都錯、而且錯得一樣:隨 `side` 改變的正負號兩側都反了(右側用了 −、左側用了 +)。",
    "cross-swapped-x": "算 x 軸的外積,兩個向量的順序對調了:x 軸指向反方向。",
    "cross-swapped-y": "算 y 軸的外積,兩個向量的順序對調了:y 軸指向反方向。",
    "cross-swapped-z": "算 z 軸的外積,兩個向量的順序對調了:z 軸指向反方向。",
    "no-unit-x": "x 軸沒有單位化(長度不是 1)。",
    "no-unit-y": "y 軸沒有單位化(長度不是 1)。",
    "no-unit-z": "z 軸沒有單位化(長度不是 1)。",
    "norm-of-stack": "單位化時除的是整個堆疊的長度(`np.linalg.norm` 沒有指定 axis):每一幀的軸長度都不是 1。",
    "norm-over-frames": "單位化時的長度是沿著幀 (axis=0) 算的,不是每一幀各自的向量長度:軸的長度不是 1。",
    "midpoint-precedence": "中點的運算優先順序錯了:只有第二個點被除以 2。",
    "midpoint-precedence-2": "中點的運算優先順序錯了:算成了 a − (p + q / 2),只有第二個點被除以 2。",
    "midpoint-no-half": "「中點」少了除以 2:用的是兩個點的和。",
    "lma-for-midpoint": "z 軸的外積用了 LMA,不是 LMA 與 MMA 的中點。",
    "mma-for-midpoint": "z 軸的外積用了 MMA,不是 LMA 與 MMA 的中點。",
    "foo-for-midpoint": "x 軸指向 FOO,不是 FOO 與 TOE 的中點。",
    "origin-wrong": "原點不是這個肢段定義的那一顆標記點。",
    "other-side-marker": "用到了另一側的標記點。",
    "medial-for-lateral": "x 軸的外積用了內側 (MFC) 的上髁,不是外側 (LFC) 的。",
    "toe-for-midpoint": "x 軸指向 TOE,不是 FOO 與 TOE 的中點。",
    "origin": "旋轉的部分是對的,但平移不對:先減 V 再旋轉(全局→局部)、先旋轉再加 V(局部→全局)的順序錯了。",
    "origin-2": "旋轉的部分是對的,但 V 的正負號錯了。",
    "no-origin": "旋轉的部分是對的,但平移不見了:V 沒有用上。",
}

#: The diagnoses that are observations of the result itself, not reproductions of a mistake
OBSERVED = ("not-implemented", "nan-frames", "not-a-rotation", "symbol-names", "origin-only", "three-frames")

#: Where one tag's sentence would not be true of a function's result, that function's own sentence.
SENTENCES = {
    ("Rot2Ang", "transposed"): "你的角度是轉置矩陣 Rᵀ 的角度:反推公式裡的 R(i,j) 讀成了 R(j,i)(列與行對調)。",
    ("Rot2Ang", "fixed-vs-euler"): "你算出的是固定角 (fixed angles),不是尤拉角:算出的角度給的是 Rc·Rb·Ra,"
                                   "不是 Ra(t1)·Rb(t2)·Rc(t3)。",
    ("Rot2Ang", "radians"): "輸出的角度是弧度,不是度。",
    ("Ang2Rot", "radians"): "輸入的角度(度)被直接當成弧度用了。",
    ("RotAngConvFix", "fixed-vs-euler"): "你算出的是尤拉角,不是固定角:`'abc'` 的固定角是 R = Rc(t3)·Rb(t2)·Ra(t1)"
                                         "(每次都繞全局的固定軸)。",
    ("joint_rotations", "transposed"): "你的結果是 R_p2d 的轉置 R_d2p:近端與遠端肢段的角色對調了。",
    ("joint_rotations", "missing-transpose"): "你的關節矩陣是 R_g2p·R_g2d:近端的 R_g2p 少了轉置。",
    ("CoordPelvis", "transposed"): "Rg2x 是轉置:三個軸放成了列 (rows),不是行 (columns)。",
    ("CoordThigh", "transposed"): "Rg2x 是轉置:三個軸放成了列 (rows),不是行 (columns)。",
    ("CoordShank", "transposed"): "Rg2x 是轉置:三個軸放成了列 (rows),不是行 (columns)。",
    ("CoordFoot", "transposed"): "Rg2x 是轉置:三個軸放成了列 (rows),不是行 (columns)。",
    ("CoordPelvis", "column-order"): "x 軸與 z 軸放錯了行:Rg2x 的第 1 行是 z、第 3 行是 x。",
    ("CoordThigh", "column-order"): "x 軸與 z 軸放錯了行:Rg2x 的第 1 行是 z、第 3 行是 x。",
    ("CoordShank", "column-order"): "x 軸與 z 軸放錯了行:Rg2x 的第 1 行是 z、第 3 行是 x。",
    ("CoordFoot", "column-order"): "x 軸與 z 軸放錯了行:Rg2x 的第 1 行是 z、第 3 行是 x。",
    ("CoordPelvis", "side-sign-reversed"): "z 軸指向受試者的左方:RASI 與 LASI 對調了。",
    ("CoordG2L", "transposed"): "旋轉矩陣用反了:你的結果是 R·(P − V),全局→局部的 P_local 是 Rᵀ·(P − V)。",
    ("CoordL2G", "transposed"): "旋轉矩陣用反了:你的結果是 Rᵀ·P_local + V,局部→全局的 P 是 R·P_local + V。",
    ("CoordG2L", "origin"): "旋轉的部分是對的,但平移不對:你的結果是 Rᵀ·P − V(先旋轉再減 V)。",
    ("CoordG2L", "origin-2"): "旋轉的部分是對的,但平移不對:你的結果是 Rᵀ·(P + V)。",
    ("CoordL2G", "origin"): "旋轉的部分是對的,但平移不對:你的結果是 R·(P + V)(先加 V 再旋轉)。",
    ("CoordL2G", "origin-2"): "旋轉的部分是對的,但平移不對:你的結果是 R·P − V。",
    ("RotAngConvert", "squeeze"): "只有一幀時,結果的「幀」那一維不見了(`[1, 3, 3]` 給出 `[3]`、`[1, 3]` 給出 `[3, 3]`)。",
    ("RotAngConvert", "degrees-ignored"): "`degrees=False` 被忽略了:它用到的 Rot2Ang / Ang2Rot 收到的還是度。",
    ("RotAngConvFix", "degrees-ignored"): "`degrees=False` 被忽略了:它用到的 Rot2Ang / Ang2Rot 收到的還是度。",
    ("CoordShank", "midpoint-precedence"): "z 軸外積裡的中點運算優先順序錯了:算成了 STT − SLMA + SMMA / 2,"
                                           "只有 SMMA 被除以 2。",
    ("CoordShank", "midpoint-precedence-2"): "z 軸外積裡的中點運算優先順序錯了:算成了 STT − (SLMA + SMMA / 2),"
                                             "只有 SMMA 被除以 2。",
    ("CoordFoot", "midpoint-precedence"): "x 軸的中點運算優先順序錯了:算成了 SFOO + STOE / 2 − SHEE,只有 STOE 被除以 2。",
    ("RotAngConvFix", "squeeze"): "只有一幀時,結果的「幀」那一維不見了(`[1, 3, 3]` 給出 `[3]`、`[1, 3]` 給出 `[3, 3]`)。",
}

#: The segments of the joints' matrices, in zh-TW
SEGMENT_NAMES = {"pelvis": "骨盆", "thigh": "大腿", "shank": "小腿", "foot": "足部"}
JOINT_NAMES = {"hip": "髖", "knee": "膝", "ankle": "踝"}


def sentence(function: str, tag: str) -> str:
    """The diagnosis of ``tag`` for a result of ``function`` (its own sentence where the general one is not true).

    ``a+b``: two mistakes at once; ``Ang2Rot:radians``: a mistake of the function it calls (``RotAngConvert``
    calls ``Ang2Rot``); ``pair:knee:pelvis-shank``: a joint's matrix between another pair of segments."""
    if "+" in tag:
        return " 同時,".join(sentence(function, part) for part in tag.split("+"))
    if tag.partition(":")[0] in FUNCTIONS:
        callee, inner = tag.split(":", 1)
        return f"你的結果就是 {callee} 有這個錯時的結果:{sentence(callee, inner)}"
    if tag.startswith("pair:"):
        _, joint, pair = tag.split(":")
        a, b = pair.split("-")
        return (f"{JOINT_NAMES[joint]}關節的矩陣是{SEGMENT_NAMES[a]}與{SEGMENT_NAMES[b]}之間的相對旋轉:"
                "那個關節的近端或遠端肢段不對。")
    return SENTENCES.get((function, tag), TAGS[tag])


def known_tag(tag: str) -> bool:
    """A tag :func:`sentence` can say (a combination, a callee's or a segment pair included)."""
    for part in tag.split("+"):
        head, _, rest = part.partition(":")
        if head in FUNCTIONS:  # a mistake of a function it calls
            part = rest
        if not (part.startswith("pair:") or part in TAGS):
            return False
    return True


# --------------------------------------------------------------------------- the data


_MODEL_LOCK = threading.Lock()  # the grader's threads share the checks: each call's model runs once


@dataclass(frozen=True)
class ResultOf:
    """An argument that is the (normalised) result of an earlier call of the same check."""

    call: int


@dataclass
class Call:
    """One call of a handout function and what its result is judged against.

    ``args`` / ``kwargs`` hold plain values, arrays, mappings of marker names to
    arrays, or :class:`ResultOf`.  ``data`` holds ``expected`` and the judge's
    extras; ``mistakes`` what is kept of the modelled mistakes' results on this call
    (:class:`lib.given.mistakes.Digests`; a freshly built call computes them when
    first needed, through ``model``: :meth:`digests`).  ``judge`` None: the result only feeds a later
    call.  ``error_tag``: the diagnosis when the call raises (e.g. a NaN frame that
    makes the function raise).
    """

    args: list
    kwargs: dict
    label: str
    judge: str | None
    output: str = "array"  # how the result is normalised: 'array', 'formula', 'frames', 'joint:<j>', 'static:<j>'
    data: dict = field(default_factory=dict)
    mistakes: Digests | None = None
    error_tag: str | None = None
    hidden: bool = False  # a hidden call: nothing the submission says about it reaches the student
    model: object = field(default=None, repr=False, compare=False)  # () -> Digests | None, until first needed

    def digests(self) -> Digests | None:
        """The modelled mistakes of this call (computed once, when first needed: a call that failed, or saving;
        once per process, however many threads ask at once)."""
        if self.model is not None:
            with _MODEL_LOCK:
                if self.mistakes is None and self.model is not None:
                    self.mistakes, self.model = self.model(), None
        return self.mistakes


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


def _encode_digests(d: Digests | None, prefix: str, arrays: dict, names: dict):
    """A call's digests as one string of tags (their numbers in ``names``, ``|`` within an entry, ``;`` between
    entries), one of shapes, and two arrays."""
    if d is None:
        return None
    arrays[f"{prefix}/mask"], arrays[f"{prefix}/proj"] = d.mask, d.proj
    tags = ";".join("|".join(str(names.setdefault(t, len(names))) for t in group.split("|")) for group in d.tags)
    return {"tags": tags, "shapes": ";".join(",".join(map(str, shape)) for shape in d.shapes),
            "seed": d.seed, "mask": {"array": f"{prefix}/mask"}, "proj": {"array": f"{prefix}/proj"}}


def _decode_digests(value, arrays, names: list) -> Digests | None:
    if value is None:
        return None
    shapes = [[int(n) for n in shape.split(",") if n] for shape in value["shapes"].split(";")]
    tags = ["|".join(names[int(k)] for k in group.split("|")) for group in value["tags"].split(";")]
    return Digests(tags, shapes, arrays[value["mask"]["array"]], arrays[value["proj"]["array"]], int(value["seed"]))


def save_checks(checks: list[Check], stem: Path) -> None:
    """Write ``checks`` as ``<stem>.json`` (what is checked) and ``<stem>.npz`` (the arrays)."""
    arrays: dict[str, np.ndarray] = {}
    names: dict[str, int] = {}  # every mistake tag once, by its number in the data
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
                "mistakes": _encode_digests(call.digests(), prefix, arrays, names),
            })
        entries.append({"id": check.id, "function": check.function, "exercise": check.exercise,
                        "what": t(f"check.{check.id}", "en", check.what), "calls": calls})  # points: course.toml's
    stem.parent.mkdir(parents=True, exist_ok=True)
    meta = {"atol": ATOL, "mistakes": list(names), "checks": entries}
    stem.with_suffix(".json").write_text(json.dumps(meta, indent=1, ensure_ascii=False)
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
                      mistakes=_decode_digests(c["mistakes"], arrays, meta["mistakes"]))
                 for c in entry["calls"]]
        checks.append(Check(entry["id"], entry["function"], entry["exercise"], spec.points_of(entry["id"]),
                            t(f"check.{entry['id']}", default=entry["what"]), calls))  # in the edition's language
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
            raise TypeError(say("normalize.sympy", kind=type(result).__name__))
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
            raise TypeError(say("normalize.joints", kind=type(result).__name__))
        if key not in result:
            raise TypeError(say("normalize.no_key", key=repr(key), keys=", ".join(map(repr, result)) or t("normalize.no_keys")))
        array = _as_array(result[key])
        if kind == "static":
            if array.shape != (3, 3):
                raise TypeError(say("normalize.static_shape", key=repr(key), shape=list(array.shape)))
            array = array[np.newaxis]
        return array
    if output == "frames":
        if not isinstance(result, (tuple, list)) or len(result) < 2:
            raise TypeError(say("normalize.frames", kind=type(result).__name__))
        return tuple(_as_array(part) for part in result[:2])
    return _as_array(result)


def _as_array(value) -> np.ndarray:
    array = np.asarray(value)
    if array.dtype.kind not in "biuf":
        raise TypeError(say("normalize.numeric", kind=type(value).__name__, dtype=array.dtype))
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


def _angles_error(got: np.ndarray, data: dict, branch: str = "") -> np.ndarray:
    """Per-frame error against either solution (``branch`` '': the smaller one; 'branch': solution 1 only;
    'branch2': solution 2 only)."""
    if branch == "branch2":
        return _angle_error(got, data["sol2"], data)
    err = _angle_error(got, data["expected"], data)
    if not branch:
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
    return say("judge.first_frame", frame=k, wrong=int(bad.sum()), frames=bad.size)


def _shape_note(got: np.ndarray, want: np.ndarray) -> str:
    return say("judge.shape", got=list(got.shape), want=list(want.shape))


def _is_rotation_stack(R: np.ndarray) -> bool:
    if R.ndim != 3 or R.shape[1:] != (3, 3):
        return False
    keep = ~_gap_rows(R)
    if not keep.any():
        return True
    err, det = rotation_defects(R[keep])
    return bool((err < 1e-6).all() and (det > 0).all())


#: How a difference is printed: every number says what it measures.
ENTRIES, MM, DEG = "(matrix entries)", "mm", "deg"
UNITS = {MM: "unit.mm", DEG: "unit.deg"}  # as printed, in the edition's language (lib/given/messages)


def _difference(worst: float, unit: str, tol: float | None = None) -> str:
    """``max difference 3.1e+00 mm > 1e-06 mm``; matrix entries have no unit and say so once, at the end."""
    over = "" if tol is None else "_over"
    if unit == ENTRIES:
        return say("judge.difference_entries" + over, worst=worst, tol=tol)
    if unit == DEG and tol is not None:  # the docstrings state angle tolerances in radians: said in both
        return say("judge.difference_over_deg", worst=worst, tol=tol, rad=float(np.deg2rad(tol)))
    return say("judge.difference" + over, worst=worst, tol=tol, unit=t(UNITS.get(unit, unit), default=unit))


def _compare(got: np.ndarray, want: np.ndarray, tol: float, unit: str = ENTRIES) -> tuple:
    """First look at a result of the expected shape: ``(verdict, worst, why)``.

    ``verdict`` is the final one when the gaps are wrong or the result is within
    ``tol``; else None, and ``why`` says by how much it misses (for the diagnoses).
    """
    worst = _max_abs(got, want)
    if not _gaps_kept(got, want):
        return Verdict(False, worst, say("judge.nan_frame"), "nan-frames"), worst, ""
    if worst <= tol:
        return Verdict(True, worst, _difference(worst, unit), unit=unit), worst, ""
    if np.isinf(worst) and _gap_rows(want).any():
        return Verdict(False, worst, say("judge.nan_elsewhere"), "nan-frames"), worst, ""
    return None, worst, _difference(worst, unit, tol)


def _judge_matrices(got, call: Call) -> Verdict:
    want = call.data["expected"]
    if got.shape != want.shape:
        return Verdict(False, None, _shape_note(got, want))
    decided, worst, why = _compare(got, want, ATOL)
    if decided:
        return decided
    if call.error_tag == "nan-frames" and (_gap_rows(got) & ~_gap_rows(want)).any():  # an input's NaN frame
        return Verdict(False, worst, say("judge.nan_not_left_out"), "nan-frames")
    bad = _matrix_errors(got, want)
    why += _first_frame(bad)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        i, j = np.unravel_index(int(np.nanargmax(np.abs(got[k] - want[k]))), want.shape[1:])
        why += say("judge.element", i=i, j=j)
    if got.ndim == 3 and got.shape[1:] == (3, 3) and not _is_rotation_stack(got):
        return Verdict(False, worst, why, "not-a-rotation")
    return Verdict(False, worst, why)


def _matrix_errors(got, want, tol: float = ATOL) -> np.ndarray:
    """Per frame: wrong (beyond ``tol``, NaN where ``want`` has none), gap frames of ``want`` never."""
    diff = np.abs(np.asarray(got, dtype=float) - want).reshape(len(want), -1)
    return ~(np.nan_to_num(diff, nan=np.inf).max(axis=1, initial=0.0) <= tol) & ~_gap_rows(want)


def _angles_in_degrees(got, call: Call):
    """A result of a ``degrees=False`` call in degrees, as the judge compares it (the data are in degrees)."""
    return np.rad2deg(got) if call.data.get("unit") == "rad" else got


def _angle_errors(got, call: Call, branch: str = "") -> np.ndarray:
    data = call.data
    err = _angles_error(_angles_in_degrees(got, call), data, branch)
    return ~(err <= ATOL) & ~_gap_rows(data["expected"])


def _judge_angles(got, call: Call, branch: str = "") -> Verdict:
    """Euler or fixed angles; ``branch``: '' either solution passes, 'branch' only solution 1, 'branch2' only 2."""
    data, want = call.data, call.data["expected"]
    if got.shape != want.shape:
        return Verdict(False, None, _shape_note(got, want))
    got = _angles_in_degrees(got, call)
    err = _angles_error(got, data, branch)
    worst = _frames_worst(err, want)
    if not _gaps_kept(got, want):
        return Verdict(False, worst, say("judge.nan_angles"), "nan-frames")
    shown = float(np.rad2deg(worst))  # printed in degrees: the rotation the angles rebuild, to first order
    if worst <= ATOL:
        return Verdict(True, shown, _difference(shown, DEG) + say("judge.as_rotation"), unit=DEG)
    why = _difference(shown, DEG, float(np.rad2deg(ATOL))) + say("judge.as_rotation")
    if np.isinf(worst) and _gap_rows(want).any():
        return Verdict(False, worst, say("judge.nan_elsewhere"), "nan-frames")
    return Verdict(False, worst, why + _first_frame(~(err <= ATOL) & ~_gap_rows(want)))


def _judge_formula(got: dict, call: Call) -> Verdict:
    n = int(call.data["nsym"])
    names = [f"t{k + 1}" for k in range(n)]
    if got["shape"] != [3, 3]:
        return Verdict(False, None, say("judge.formula_shape", got=got["shape"]))
    if got["symbols"] != names:
        wrong = [s for s in got["symbols"] if not re.fullmatch(r"t\d+", s)]
        return Verdict(False, None, say("judge.symbols", got=got["symbols"], want=names), "symbol-names" if wrong else None)
    values, want = got["values"], call.data["expected"]
    worst = _max_abs(values, want)
    if worst <= ATOL:
        return Verdict(True, worst, _difference(worst, ENTRIES) + say("judge.at_points", n=len(want)), unit=ENTRIES)
    return Verdict(False, worst, _difference(worst, ENTRIES, ATOL) + say("judge.at_points", n=len(want)))


def _frame_errors(got: tuple, call: Call) -> np.ndarray:
    R, V = got
    want_R, want_V = call.data["expected"], call.data["origin"]
    return _matrix_errors(R, want_R) | _matrix_errors(V, want_V, ATOL_MM)


def _judge_frames(got: tuple, call: Call) -> Verdict:
    R, V = got
    want_R, want_V = call.data["expected"], call.data["origin"]
    if R.shape != want_R.shape:
        return Verdict(False, None, "Rg2x " + _shape_note(R, want_R))
    worst = _max_abs(R, want_R)
    if not _gaps_kept(R, want_R):
        return Verdict(False, worst, say("judge.marker_nan"), "nan-frames")
    if worst > ATOL:
        why = "Rg2x: " + _difference(worst, ENTRIES, ATOL) + _first_frame(_matrix_errors(R, want_R))
        if np.isinf(worst) and _gap_rows(want_R).any():
            return Verdict(False, worst, say("judge.marker_elsewhere"), "nan-frames")
        if not _is_rotation_stack(R):
            return Verdict(False, worst, why, "not-a-rotation")
        return Verdict(False, worst, why)
    if V.shape != want_V.shape:
        return Verdict(False, None, "Vg2x " + _shape_note(V, want_V), "origin-only")
    worst_V = _max_abs(V, want_V)
    if worst_V > ATOL_MM:
        return Verdict(False, worst_V, "Vg2x: " + _difference(worst_V, MM, ATOL_MM), "origin-only", unit=MM)
    return Verdict(True, worst, say("judge.frames_pass", rot=worst, origin=worst_V), unit=ENTRIES)


def _judge_points(got, call: Call) -> Verdict:
    want = call.data["expected"]
    if got.shape != want.shape:
        return Verdict(False, None, _shape_note(got, want))
    decided, worst, why = _compare(got, want, ATOL_MM, MM)
    if decided:
        return decided
    return Verdict(False, worst, why + _first_frame(_matrix_errors(got, want, ATOL_MM)))


def _largest_errors(got, call: Call) -> np.ndarray:
    want = call.data["expected"]
    return np.array([not (got[0] == want[0] and abs(got[1] - want[1]) <= 1e-9 * max(1.0, abs(want[1])))])


def _judge_largest(got, call: Call) -> Verdict:
    """``(frame, difference)`` of :func:`lib.joints.largest_difference`: the frame exactly, the difference to 1e-9."""
    want = call.data["expected"]
    if got.shape != (2,):
        return Verdict(False, None, say("judge.largest_shape", got=list(got.shape)))
    frame, diff = got
    if np.isnan(got).any():
        return Verdict(False, None, say("judge.largest_nan", frame=frame, diff=diff), "nan-frames")
    worst = abs(float(diff - want[1]))
    if not _largest_errors(got, call)[0]:
        return Verdict(True, worst, _difference(worst, DEG) + say("judge.largest_pass"), unit=DEG)
    return Verdict(False, worst, say("judge.largest_wrong", frame=frame, diff=diff, want_frame=int(want[0]),
                                     want_diff=want[1]))


JUDGES = {
    "matrices": _judge_matrices,
    "largest": _judge_largest,
    "angles": _judge_angles,
    "branch": lambda got, call: _judge_angles(got, call, branch="branch"),
    "branch2": lambda got, call: _judge_angles(got, call, branch="branch2"),
    "formula": _judge_formula,
    "frames": _judge_frames,
    "points": _judge_points,
}

#: Per judge: which frames of a result of the expected shape are wrong (bool ``[nframes]``): what a
#: mistake's result must share with the student's to reproduce it (:mod:`lib.given.mistakes`).
WRONG_FRAMES = {
    "matrices": lambda got, call: _matrix_errors(got, call.data["expected"]),
    "points": lambda got, call: _matrix_errors(got, call.data["expected"], ATOL_MM),
    "angles": lambda got, call: _angle_errors(got, call),
    "branch": lambda got, call: _angle_errors(got, call, "branch"),
    "branch2": lambda got, call: _angle_errors(got, call, "branch2"),
    "formula": lambda got, call: _matrix_errors(got["values"], call.data["expected"]),
    "frames": _frame_errors,
    "largest": _largest_errors,
}


def expected_shape(call: Call) -> tuple:
    """The shape of a right result of ``call`` (its first part for a segment frame)."""
    return tuple(np.shape(call.data["expected"]))


def _stacked(call: Call, got):
    """A call of one frame's input (``data["single"]``: a ``[3]`` triple or one ``[3, 3]`` matrix) and its result,
    as a stack of one frame, which the judges compare (the result's shape is checked first)."""
    if not bool(call.data.get("single", False)) or np.shape(got) != expected_shape(call):
        return call, got
    data = {k: np.asarray(v)[np.newaxis] if k in ("expected", "sol2") else v for k, v in call.data.items()}
    return Call(call.args, call.kwargs, call.label, call.judge, call.output, data), np.asarray(got)[np.newaxis]


def wrong_frames(call: Call, got) -> np.ndarray | None:
    """The wrong frames of a normalised result of the expected shape (None for another shape)."""
    shape = tuple(np.shape(got[0] if call.judge == "frames" else got["values"] if call.judge == "formula" else got))
    if shape != expected_shape(call):
        return None
    call, got = _stacked(call, got)
    with np.errstate(invalid="ignore", over="ignore"):
        return WRONG_FRAMES[call.judge](got, call)


def judge(call: Call, got) -> Verdict:
    """Judge a normalised result (see :func:`normalize`) against ``call``'s expected result."""
    if bool(call.data.get("single", False)) and np.shape(got) != expected_shape(call):
        return Verdict(False, None, _shape_note(np.asarray(got), call.data["expected"]))
    call, got = _stacked(call, got)
    with np.errstate(invalid="ignore", over="ignore"):
        return JUDGES[call.judge](got, call)


def error_verdict(call: Call, kind: str, message: str) -> Verdict:
    """The verdict of a call that raised ``kind`` (an exception's class name) or, with ``kind=""``, whose
    result was unusable (then ``call.error_tag``, the diagnosis of a call that *raises*, does not apply)."""
    if kind == "NotImplementedError":
        return Verdict(False, None, say("judge.not_implemented"), "not-implemented")
    return Verdict(False, None, say("judge.raised", kind=kind, error=message) if kind else message,
                   call.error_tag if kind else None)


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
    tags: list = field(default_factory=list)  # every diagnosis that explains the failure (``tag`` is the first)
    reproduced: str = ""  # the case on which a modelled mistake reproduced the result
    upstream: dict = field(default_factory=dict)  # a graded function it may call -> how many of its checks fail
    sound: tuple = ()  # the graded functions it may call that pass all of their own checks

    @property
    def hint(self) -> str | None:
        """The diagnosis: one zh-TW sentence per mistake that reproduces the result (two at most, the first ones),
        each with its tag in brackets, and the case it was reproduced on (None when passed or unknown)."""
        tags = self.tags or ([self.tag] if self.tag else [])
        first = "".join(f"它可能用到你的 {callee}:{callee} 有 {n} 個檢查沒有通過,先修好它(它的錯會出現在這裡)。"
                        for callee, n in self.upstream.items())
        if not tags:
            return first or None
        said = ";或是:".join(f"{sentence(self.function, t)} [{t}]" for t in tags[:2])
        named = {part.split(":", 1)[0] for t in tags[:2] for part in t.split("+") if ":" in part}
        sound = "".join(f"({callee} 自己的檢查都通過了:錯在 {self.function} 怎麼用它,不在 {callee} 裡。)"
                        for callee in self.sound if callee in named)
        return first + said + (f"(在「{case_label(self.reproduced)}」上重現了你的結果)" if self.reproduced else "") + sound

    @property
    def case(self) -> str:
        """What the check checks (:attr:`what`), as the grader's reports name it."""
        return self.what

    @property
    def earned(self) -> float:
        return self.points if self.passed else 0


def _independent(call: Call) -> bool:
    """A call whose inputs do not come from an earlier call's result (the model knows its inputs)."""
    return not any(isinstance(a, ResultOf) for a in [*call.args, *call.kwargs.values()])


class CheckRun:
    """One check being run, by whatever calls the function: the self-check in this process
    (:func:`run_check`) or the grader through its sandbox.  The caller makes each call of :meth:`calls` in
    order and hands over what came back (:meth:`took`, :meth:`raised`, :meth:`failed`); this judges it,
    says when to stop and gives the :class:`Outcome`.

    The first failing call decides the check.  The calls after it in the same part (public or hidden) are
    still made and judged, for the diagnosis only: a mistake is named when it reproduces every failing call
    and leaves every passing one right.  A call that raises (or returns nothing usable) stops the check; a
    check that failed in its public part makes none of its hidden calls."""

    def __init__(self, check: Check):
        self.check = check
        self.verdicts: list[tuple[Call, Verdict]] = []
        self.observed: list[tuple[Call, object]] = []  # (call, its result if it failed, else None)
        self.stopped = False
        self.seconds = 0.0

    def _failed_in(self) -> bool | None:
        """Whether the first failure was a hidden call (None: nothing failed yet)."""
        return next((call.hidden for call, v in self.verdicts if not v.passed), None)

    def calls(self, hidden: bool | None = None):
        """``(index, call)`` of the calls still to make (``hidden``: only the hidden or only the public ones)."""
        failed = self._failed_in()
        if hidden is not None and failed is not None and failed != hidden:
            return []  # failed in the other part: nothing more to learn here
        return [(k, c) for k, c in enumerate(self.check.calls) if hidden is None or c.hidden == hidden]

    def took(self, call: Call, got) -> Verdict | None:
        """A call's normalised result: judged (None for a call that only feeds a later one)."""
        if call.judge is None:
            return None
        try:
            verdict = judge(call, got)
        except Exception as exc:  # noqa: BLE001 - a malformed result is a failed check
            verdict = Verdict(False, None, say("judge.unusable", kind=type(exc).__name__, error=str(exc)[:200]))
        if _independent(call):
            self.observed.append((call, None if verdict.passed else got))
        return self._add(call, self.judged(call, verdict))

    def judged(self, call: Call, verdict: Verdict) -> Verdict:
        """What is recorded of a judged call's verdict: the verdict itself (the grader redacts hidden ones)."""
        return verdict

    def raised(self, call: Call, kind: str, message: str) -> Verdict:
        """A call that raised ``kind`` (an exception's class name) with ``message``."""
        return self.failed(call, error_verdict(call, kind, message))

    def failed(self, call: Call, verdict: Verdict) -> Verdict:
        """A call that gave nothing to judge (it raised, timed out, returned no array): the check stops here."""
        self.stopped = True
        return self._add(call, verdict)

    def _add(self, call: Call, verdict: Verdict) -> Verdict:
        self.verdicts.append((call, verdict))
        return verdict

    def evidence(self) -> list[tuple]:
        """Per independent judged call: its digests and the mistakes that reproduce its result (None: it passed)."""
        if getattr(self, "_evidence", None) is not None:
            return self._evidence
        observed = []
        for call, got in self.observed:
            digests = call.digests()
            if got is None:
                observed.append((digests, None))
                continue
            try:
                found = mistakes.reproducing(digests, got, expected_shape(call), wrong_frames(call, got), call.judge,
                                             bool(call.data.get("single", False)))
            except Exception:  # noqa: BLE001 - a result the model cannot read is reproduced by no mistake
                found = set()
            observed.append((digests, found))
        self._evidence = observed
        return observed

    def diagnosis(self) -> list[str]:
        """The modelled mistakes that reproduce every failing call and leave every passing call right."""
        return mistakes.consistent(self.evidence())

    def outcome(self) -> Outcome:
        o = outcome(self.check, self.verdicts, self.diagnosis() if any(not v.passed for _, v in self.verdicts)
                    else [])
        o.seconds = round(self.seconds, 3)
        return o


def note_upstream(outcomes: list[Outcome], failing: dict) -> None:
    """Each failing outcome of a function that may call another graded function (``course.CALLS``) says how many
    of that function's checks fail (``failing``: function -> that number), so that it is fixed first.

    A diagnosis in a callee's terms (``Ang2Rot:transposed``: the result is what that mistake in Ang2Rot would
    give) where that callee passes all of its own checks says so (:attr:`Outcome.sound`): the mistake is then in
    how this function uses it, not in the callee."""
    for o in outcomes:
        if not o.passed:
            callees = course.CALLS.get(o.function, ())
            o.upstream = {callee: failing[callee] for callee in callees if failing.get(callee)}
            o.sound = tuple(callee for callee in callees if callee in failing and not failing[callee])


def diagnose_together(runs: list[CheckRun]) -> list[Outcome]:
    """The outcomes of one function's checks, diagnosed together.

    Where one modelled mistake (or pair) reproduces every failing call of all of the function's checks and
    leaves every passing call right, each check that failed on a value names it: more calls, fewer mistakes
    that explain them all.  Otherwise each check keeps its own diagnosis."""
    outcomes = [run.outcome() for run in runs]
    if all(o.passed for o in outcomes):  # nothing to explain: no modelled mistake is computed
        return outcomes
    together = mistakes.consistent([e for run in runs for e in run.evidence()])
    if together:
        for run, o in zip(runs, outcomes):
            if not o.passed and any(found is not None for _, found in run.evidence()):
                first = next(call for call, v in run.verdicts if not v.passed)
                o.tags, o.tag, o.reproduced = list(together), together[0], first.label
    return outcomes


def outcome(check: Check, verdicts: list[tuple[Call, Verdict]], diagnosis: list | None = None) -> Outcome:
    """The outcome of a check from the verdicts of its judged calls (the first failure decides) and the
    mistakes that reproduce it (:meth:`CheckRun.diagnosis`); without one, the first failure's observation."""
    for call, verdict in verdicts:
        if not verdict.passed:
            where = say("judge.where", label=case_label(call.label)) if call.label else ""
            tags = list(diagnosis or []) or ([verdict.tag] if verdict.tag else [])
            return Outcome(check.id, check.function, check.exercise, check.points, check.what, False,
                           where + verdict.why, tags[0] if tags else None, tags=tags,
                           reproduced=call.label if diagnosis else "")
    worst = max((v.worst for _, v in verdicts if v.worst is not None), default=0.0)
    unit = next((v.unit for _, v in verdicts if v.unit), ENTRIES)
    cases = say("judge.one_case" if len(verdicts) == 1 else "judge.cases", n=len(verdicts),
                difference=_difference(worst, unit))
    return Outcome(check.id, check.function, check.exercise, check.points, check.what, True, cases)


def run_check(check: Check, function) -> Outcome:
    """Run ``check`` by calling ``function`` in this process (the self-check's executor)."""
    return running(check, function).outcome()


def running(check: Check, function) -> CheckRun:
    """:class:`CheckRun` of ``check`` after calling ``function`` in this process on each of its calls."""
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
    return run
