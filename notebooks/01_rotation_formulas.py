# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
from lib.given.prose import course_header

course_header()

# %% [markdown]
# # 習題一:12 種旋轉順序的旋轉矩陣公式
#
# 以 sympy 推導尤拉角 (Euler angles) 12 種旋轉順序所對應的旋轉矩陣代數式,並由公式反推出旋轉角。
#
# **你將學到**
#
# 1. 三個基本旋轉矩陣 (elemental rotation matrices) $R_x, R_y, R_z$ 與它們的性質;
# 2. 為什麼「繞著移動後的軸旋轉」(尤拉角,rotating axes) 是把矩陣**由右邊**乘上去,而「繞固定軸旋轉」(fixed angles) 是**由左邊**乘上去;
# 3. 用 `RotFormula` 產生 12 種旋轉順序(以及任意長度的 xyz 字串)的公式,並與講義核對;
# 4. 如何由矩陣元素反推三個角度(講義的兩個範例 `zxy` 與 `yxy`);
# 5. 什麼是萬向鎖 (gimbal lock),以及 `Rot2Ang` 在那裡該怎麼做。
#
# **本書的約定**(整個工作簿都一樣,寫在 `lib/rotations.py` 的開頭):主動旋轉 (active rotation)、右手定則、
# 矩陣乘在向量左邊 ($\mathbf{v}' = R\,\mathbf{v}$);角度預設為「度」;多幀資料的第一個維度是時間
# (`[nframes, 3, 3]`、`[nframes, 3]`)。講義的「Fix angle」本書稱為**固定角** (fixed angles);
# 矩陣的「列」是 row、「行」是 column(有些大陸教材的用法正好相反),$R(i,j)$ 是第 $i$ 列、第 $j$ 行。
#
# **這本筆記本的作業**(✏️ 標記的是你的作答區,💡 是可以展開的提示):
#
# * 習題 1.1:在 `lib/rotations.py` 完成 `RotFormula`;
# * 習題 1.2、1.3:用手推導講義兩個例子 `zxy`、`yxy` 的反推公式(兩組解),再用 sympy 驗證;
# * 習題 2.1、2.2:完成 `Ang2Rot` 與 `Rot2Ang`(習題二的另外兩個函式與作業一的座標系統在 notebook 02)。
#
# **評分時,除了講義的要求還會檢查**(`check(...)` 與 `make check` 的公開檢查也包含這些):`Rot2Ang` 在萬向鎖上與它附近
# 仍能重建矩陣(鎖定時取 $t_3 = 0$,第 7 節);`Rot2Ang(..., solution=2)` 回傳另一組解;`JointAngOffset(..., method=2)`;
# 作業一的六個 `Coord*` 函式;`degrees=False` 時改用弧度。標示「0 分」的檢查是工作簿的慣例(例如含 NaN 的幀結果也是 NaN、
# 預設 `solution=1` 是講義的分支),會列出但不計分。

# %% tags=["hide-input"]
# %load_ext autoreload
# %autoreload 2
import warnings

import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from IPython.display import Math, display

from lib.given.interactive import euler_fixed_explorer, euler_fixed_player, gimbal_explorer, gimbal_player
from lib.given.catalogue import ATOL as GRADING_TOL  # the checks' tolerance for a rebuilt matrix
from lib.given.plots import show
from lib.given.rotation_tools import CARDAN_SEQUENCES, LOCK_TOL, SEQUENCES, GimbalLockWarning
from lib.given.selfcheck import check
from lib.given.views3d import draw_euler_vs_fixed, draw_gimbal
from lib.rotations import Ang2Rot, Rot2Ang, RotFormula

rng = np.random.default_rng(2026)
t1, t2, t3 = sp.symbols("t1 t2 t3")


def is_zero(M):
    """True when every entry of the sympy matrix M is exactly 0.

    Each entry is rewritten in complex exponentials (sin x = (e^ix - e^-ix) / 2i, ...) and expanded: an identity
    of sines and cosines then cancels term by term (8 times faster than sp.simplify here, and exact: both steps
    are identities); an entry that does not cancel so is given to sp.simplify."""
    return all(sp.expand(sp.expand_trig(e).rewrite(sp.exp)) == 0 or sp.simplify(e) == 0 for e in M)


# %% [markdown]
# ## 1. 基本旋轉矩陣
#
# 講義式 (一)–(三):把一個向量繞 $x$、$y$、$z$ 軸旋轉 $\theta$ 角(逆時針為正,右手定則)的矩陣為
#
# $$
# R_x(\theta)=\begin{bmatrix}1&0&0\\0&\cos\theta&-\sin\theta\\0&\sin\theta&\cos\theta\end{bmatrix},\quad
# R_y(\theta)=\begin{bmatrix}\cos\theta&0&\sin\theta\\0&1&0\\-\sin\theta&0&\cos\theta\end{bmatrix},\quad
# R_z(\theta)=\begin{bmatrix}\cos\theta&-\sin\theta&0\\\sin\theta&\cos\theta&0\\0&0&1\end{bmatrix}.
# $$
#
# 三者其實是同一個規則:繞軸 $a$ 旋轉時,$a$ 軸不動,另外兩軸 $(u, v)$(依 $x\to y\to z\to x$ 的循環順序)
# 在它們的平面內轉 $\theta$:$\mathbf{e}_u \mapsto \cos\theta\,\mathbf{e}_u + \sin\theta\,\mathbf{e}_v$。
# 注意 $R_y$ 的 $\sin$ 正負號看起來「相反」,正是因為 $y$ 的循環順序是 $(z, x)$ 而不是 $(x, z)$。
#
# `RotFormula` 接受只有一個字母的字串,正好拿來看基本矩陣(符號是 `t1`):

# %%
for axis in "xyz":
    R = RotFormula(axis)
    display(Math(rf"R_{axis}(t_1) = " + sp.latex(R)))
    # rotation matrices are orthogonal with determinant +1
    assert is_zero(R.T * R - sp.eye(3)) and sp.simplify(R.det()) == 1

# %% [markdown]
# ## 2. 組合旋轉:繞移動軸(尤拉角)與繞固定軸(fixed angles)
#
# **尤拉角**(旋轉順序 `'abc'`):先繞 $a$ 轉 $t_1$,再繞「轉過之後的」新 $b$ 軸轉 $t_2$,再繞「兩次之後的」新 $c$ 軸轉 $t_3$。
# 第一次旋轉後,新的 $b$ 軸在全局座標中是 $\mathbf{n} = R_a(t_1)\,\mathbf{e}_b$。繞任意單位軸 $\mathbf{n}$ 旋轉的矩陣
# (Rodrigues 公式)是
#
# $$ R_{\mathbf n}(\theta) = \cos\theta\, I + \sin\theta\,[\mathbf n]_\times + (1-\cos\theta)\,\mathbf n\mathbf n^{T}, $$
#
# 而且 $R_{\mathbf n}(t_2) = R_a(t_1)\,R_b(t_2)\,R_a(t_1)^{T}$(先把 $\mathbf n$ 轉回 $\mathbf e_b$、繞 $\mathbf e_b$ 轉、再轉回去)。所以
#
# $$ R_{\mathbf n}(t_2)\,R_a(t_1) = R_a(t_1)\,R_b(t_2), $$
#
# 繞移動軸的下一次旋轉,等於把基本矩陣**乘在右邊**。三次之後:
#
# $$ R_{abc} = R_a(t_1)\,R_b(t_2)\,R_c(t_3) \qquad\text{(尤拉角,rotating axes)} $$
#
# **固定角**(fixed angles,講義的 Fix angle;旋轉順序 `'abc'`):三次都繞全局的固定軸,每次新的旋轉都作用在前一次的結果上,
# 所以**乘在左邊**:
#
# $$ R^{\text{fix}}_{abc} = R_c(t_3)\,R_b(t_2)\,R_a(t_1) \qquad\text{(固定角,fixed axes)} $$
#
# 下面用 sympy 驗證第一件事:繞移動軸的下一次旋轉,等於右乘。(兩式之間有什麼關係,是習題二比較 (iii) 要你回答的。)

# %%
def rodrigues(n, theta):
    """Symbolic rotation by theta about the unit axis n (a 3x1 sympy matrix)."""
    cross = sp.Matrix([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    return sp.cos(theta) * sp.eye(3) + sp.sin(theta) * cross + (1 - sp.cos(theta)) * n * n.T


Rz1 = RotFormula("z")                       # R_z(t1)
Rx2 = RotFormula("x").subs(t1, t2)          # R_x(t2)
new_x_axis = Rz1 * sp.Matrix([1, 0, 0])     # the x axis after the first rotation
assert is_zero(rodrigues(new_x_axis, t2) * Rz1 - Rz1 * Rx2)
print("rotating about the moved axis = multiplying on the right: checked")

# %% [markdown] tags=["instructor-only"]
# 比較兩式可知:**尤拉角 `'abc'` 的 $(t_1, t_2, t_3)$ 與固定角 `'cba'` 的 $(t_3, t_2, t_1)$ 描述同一個矩陣**——這就是習題二第三個比較
# (`zxy` 尤拉角 vs. `yxz` 固定角)背後的道理。

# %% tags=["instructor-only"]
# fixed 'yxz' with angles (u1, u2, u3) is Rz(u3) Rx(u2) Ry(u1): the same as Euler 'zxy' with (u3, u2, u1)
u1, u2, u3 = sp.symbols("u1 u2 u3")
fixed_yxz = RotFormula("z").subs(t1, u3) * RotFormula("x").subs(t1, u2) * RotFormula("y").subs(t1, u1)
assert is_zero(fixed_yxz - RotFormula("zxy").subs({t1: u3, t2: u2, t3: u1}, simultaneous=True))
print("fixed 'yxz' (u1, u2, u3) = Euler 'zxy' (u3, u2, u1): checked")

# %% [markdown]
# 用圖看同一組角度 $(30^\circ, 40^\circ, 20^\circ)$ 的兩種讀法。左:尤拉角 `zxy`(每次繞**轉過之後**的軸);右:固定角 `zxy`(每次繞**全局**的軸)。
# 虛線是第一次、第二次旋轉之後的座標系。

# %% tags=["illustration"]
show(draw_euler_vs_fixed("zxy", 30, 40, 20, show_equivalence=False))

# %% [markdown] tags=["instructor-only"]
# 加上第三張圖:固定角 `yxz`、角度反序——與尤拉角 `zxy` 完全相同(比較 (iii) 的答案)。

# %% tags=["instructor-only"]
show(draw_euler_vs_fixed("zxy", 30, 40, 20, show_equivalence=True))

# %% [markdown]
# **自己動手**(在 JupyterLab 執行):選旋轉順序、拖動三個角度,看兩種讀法在哪裡分開。

# %% tags=["nbval-ignore-output"]
euler_fixed_explorer("zxy", 30, 40, 20)

# %% [markdown]
# 不需要 Python kernel 的版本(網頁上也能播放):三次旋轉一次一個地加上去,尤拉角與固定角並排。

# %% tags=["illustration"]
euler_fixed_player("zxy", 30, 40, 20)

# %% [markdown]
# ## 3. 12 種旋轉順序的公式
#
# 三個角、相鄰兩軸不可相同(相同時兩次旋轉會合併成一次),共有 $3\times2\times2 = 12$ 種順序:
#
# * **Cardan 角**(Tait–Bryan,三軸皆不同):`xyz xzy yxz yzx zxy zyx`;
# * **經典尤拉角**(proper Euler angles,第一與第三軸相同):`xyx xzx yxy yzy zxz zyz`。

# %% [markdown] tags=["prompt", "ex-rotformula", "in-lib"]
# **✏️ 習題 1.1 `RotFormula`**:在 `lib/rotations.py` 完成 `RotFormula(sequence)`,回傳 sympy 的 $3\times3$ 矩陣。
#
# * 依 `sequence` 的字母依序把基本矩陣**右乘**(尤拉角,繞移動軸):一個通用的迴圈,不是 12 個分支;
# * 符號依序命名為 `t1, t2, …`(`sp.symbols("t1 t2 t3")`);任意長度的 xyz 字串都要能用(`'x'`、`'zz'`、`'xyzx'`);
# * 其他字元或空字串要 `raise ValueError`,並說明預期什麼、收到了什麼。
#
# 完成後執行下面兩格:第一格顯示你的 12 個公式(講義要求「顯示 12 種公式」),第二格執行公開檢查。

# %%
formulas = {seq: RotFormula(seq) for seq in SEQUENCES}
for seq, R in formulas.items():
    display(Math(rf"R_{{{seq}}} = " + sp.latex(R)))

# %% [markdown]
# **自我檢查**:`check("RotFormula")` 執行這個函式的公開檢查 (public checks),每個檢查一行;失敗時,下一行指出最可能的錯誤與它的標籤(例如 `[transposed]`)。
# 在 JupyterLab 改好 `lib/` 裡的函式、存檔之後,再執行一次這一格即可(筆記本已載入 `autoreload`,不必重新啟動 kernel)。

# %%
check("RotFormula")

# %% [markdown]
# ## 4. 與講義核對
#
# 講義式 (六) 與式 (十五) 印出了展開後的 $R_{zxy}$ 與 $R_{yxy}$(式 (五) 是相乘前的三個矩陣,其中 $R_y$ 的第三列誤植為 $\theta_2$)。
# 把它們逐項打進來,要求與你的 `RotFormula` 的結果**相減化簡後為零**:

# %%
c, s = sp.cos, sp.sin
handout_zxy = sp.Matrix([
    [c(t1) * c(t3) - s(t1) * s(t2) * s(t3), -c(t2) * s(t1), c(t1) * s(t3) + c(t3) * s(t1) * s(t2)],
    [c(t3) * s(t1) + c(t1) * s(t2) * s(t3), c(t1) * c(t2), s(t1) * s(t3) - c(t1) * c(t3) * s(t2)],
    [-c(t2) * s(t3), s(t2), c(t2) * c(t3)],
])
handout_yxy = sp.Matrix([
    [c(t1) * c(t3) - c(t2) * s(t1) * s(t3), s(t1) * s(t2), c(t1) * s(t3) + c(t2) * c(t3) * s(t1)],
    [s(t2) * s(t3), c(t2), -c(t3) * s(t2)],
    [-c(t3) * s(t1) - c(t1) * c(t2) * s(t3), c(t1) * s(t2), c(t1) * c(t2) * c(t3) - s(t1) * s(t3)],
])
assert is_zero(formulas["zxy"] - handout_zxy)
assert is_zero(formulas["yxy"] - handout_yxy)
print("R_zxy and R_yxy equal the handout's matrices")

# %% [markdown] tags=["prompt", "ex-ang2rot", "in-lib"]
# **✏️ 習題 2.1 `Ang2Rot`**:在 `lib/rotations.py` 完成 `Ang2Rot(theta, sequence)`:`theta` 是 `[nframes, 3]`(或一組 `[3]`)
# 的尤拉角,預設單位為度(`degrees=False` 為弧度),第 k 欄是第 k 次旋轉的角度;回傳 `[nframes, 3, 3]`。
# 12 種順序共用同一段程式,一次處理所有幀(numpy 向量化,不要逐幀迴圈);含 NaN 的幀結果也是 NaN。
#
# 下面先把隨機角度代入你的 sympy 公式,與你的 `Ang2Rot` 比較,接著是公開檢查 `check("Ang2Rot")`。

# %% [markdown]
# 符號公式也要與數值計算一致:對每一種順序,把隨機角度代入 sympy 公式,與 `Ang2Rot`(數值、向量化)比較。

# %%
angles_deg = rng.uniform(-180, 180, size=(100, 3))
worst = 0.0
for seq, R in formulas.items():
    numeric_formula = sp.lambdify((t1, t2, t3), R, "numpy")
    from_formula = np.stack([numeric_formula(*np.deg2rad(a)) for a in angles_deg]).astype(float)
    diff = np.abs(from_formula - Ang2Rot(angles_deg, seq)).max()
    assert np.allclose(from_formula, Ang2Rot(angles_deg, seq), atol=1e-14, rtol=0), \
        f"'{seq}':RotFormula 的公式與 Ang2Rot 的數值差 {diff:.1e}(兩者至少有一個錯了;下面的 check 會說是哪裡)"
    worst = max(worst, diff)
print(f"sympy formulas vs Ang2Rot, 12 sequences x 100 random angle triples: max |difference| = {worst:.1e}")

# %% [markdown]
# 數值的 `Ang2Rot` 也檢查一次:

# %%
check("Ang2Rot")

# %% [markdown]
# ## 5. 反推公式:由旋轉矩陣求尤拉角
#
# `Rot2Ang` 要做的是反過來:給定矩陣 $R$,求 $(t_1, t_2, t_3)$。講義以 `zxy`(Cardan)與 `yxy`(經典尤拉角)為例,
# 給了式 (七)–(二十一);這一節先自己把它們推導一次。索引沿用講義的 1 起算 $R(\text{列},\text{行})$;
# sympy 與 numpy 的索引從 0 起算,講義的 $R(3,2)$ 是程式裡的 `R[2, 1]`。

# %% [markdown] tags=["prompt", "ex-inverse-zxy"]
# **✏️ 習題 1.2 `zxy` 的反推公式**:由第 3 節你的 $R_{zxy}$(講義式 (六)),用手推導:
#
# * (a) 哪一個元素只含 $t_2$?由它寫出 $t_2$ 的兩個解,以及講義式 (十) 選 $\pi - \sin^{-1}$ 或 $-\pi - \sin^{-1}$ 的規則;
# * (b) 哪兩個元素的比值是 $\tan t_1$?哪兩個是 $\tan t_3$?比值裡約掉的是哪一個因子?
# * (c) 約掉的因子的**正負號**為什麼仍然決定 $t_1$、$t_3$ 落在哪個象限?寫出 $\cos t_2 > 0$(解 1)與 $\cos t_2 < 0$(解 2)
#   的 $t_1$、$t_3$ 公式,並說明為什麼要用 `atan2(y, x)`,而不是 $\tan^{-1}(y/x)$。
#
# 推導寫在答案格;再在下一格用 sympy 驗證你在 (a)、(b) 找到的三個關係(相減化簡後為 0)。

# %% [markdown] tags=["hint"]
# 把 $R_{zxy}$ 的九個元素逐一看過:只有一個元素是單一的 $\sin$ 或 $\cos$;它所在的列與行上的另外兩個元素,
# 各自是 $\cos t_2$ 乘上 $t_1$ 或 $t_3$ 的 $\sin$、$\cos$。`sp.simplify(expr - sp.tan(t1)) == 0` 可以驗證一個比值。

# %% [markdown] tags=["solution"]
# 由 $R_{zxy}$ 的元素:
#
# * (a) $R(3,2) = \sin t_2$,所以 $t_2 = \sin^{-1} R(3,2)$(解 1,$\cos t_2 > 0$),或 $\cos t_2 < 0$ 的另一個解:
#   $\sin^{-1}R(3,2) > 0$ 時 $t_2 = \pi - \sin^{-1} R(3,2)$,$\sin^{-1}R(3,2) < 0$ 時 $t_2 = -\pi - \sin^{-1} R(3,2)$
#   (講義式 (十),兩者都落在 $(-\pi, \pi]$);
# * (b) $-R(1,2) / R(2,2) = \dfrac{\cos t_2 \sin t_1}{\cos t_1 \cos t_2} = \tan t_1$,$-R(3,1) / R(3,3) = \tan t_3$:約掉的是 $\cos t_2$;
# * (c) $\tan$ 只決定角度到 $\pm 180^\circ$ 以內,象限要看分子、分母各自的正負號——而它們都乘著 $\cos t_2$。
#   所以 $\cos t_2 < 0$ 時分子分母同時變號,角度差 $180^\circ$:
#
# | 角度 | $\cos t_2 > 0$(解 1,講義式 (七)–(九)) | $\cos t_2 < 0$(解 2,講義式 (十)–(十二)) |
# |---|---|---|
# | $t_2$ | $\sin^{-1} R(3,2)$ | $\pi - \sin^{-1} R(3,2)$ 或 $-\pi - \sin^{-1} R(3,2)$(規則見 (a)) |
# | $t_1$ | $\operatorname{atan2}(-R(1,2),\ R(2,2))$ | $\operatorname{atan2}(R(1,2),\ -R(2,2))$ |
# | $t_3$ | $\operatorname{atan2}(-R(3,1),\ R(3,3))$ | $\operatorname{atan2}(R(3,1),\ -R(3,3))$ |
#
# $\operatorname{atan2}(y, x)$ 有兩個引數、結果在 $(-\pi, \pi]$:它保留了分子、分母各自的正負號;$\tan^{-1}(y/x)$ 只給出
# $(-\pi/2, \pi/2)$,一半的姿勢會差 $180^\circ$。

# %%
R = formulas["zxy"]
# BEGIN SOLUTION
# starter: assert ...  # 例如 sp.simplify(<元素的比值> - sp.tan(t1)) == 0
assert R[2, 1] == sp.sin(t2)
assert sp.simplify(-R[0, 1] / R[1, 1] - sp.tan(t1)) == 0
assert sp.simplify(-R[2, 0] / R[2, 2] - sp.tan(t3)) == 0
print("zxy: R(3,2) = sin t2,  -R(1,2)/R(2,2) = tan t1,  -R(3,1)/R(3,3) = tan t3")
# END SOLUTION

# %% [markdown] tags=["prompt", "ex-inverse-yxy"]
# **✏️ 習題 1.3 `yxy` 的反推公式**:同樣由你的 $R_{yxy}$(講義式 (十五))推導:哪一個元素只含 $t_2$、它給出哪兩個解
# (講義式 (十六)、(十九));$\tan t_1$ 與 $\tan t_3$ 各是哪兩個元素的比值、這次約掉的是哪一個因子;
# 解 1($\sin t_2 > 0$)與解 2($\sin t_2 < 0$)的 $t_1$、$t_3$ 公式有什麼不同。和 `zxy` 比較:為什麼經典尤拉角的兩組解由
# $\sin t_2$ 而不是 $\cos t_2$ 的正負號區分?推導寫在答案格,下一格用 sympy 驗證。

# %% [markdown] tags=["solution"]
# * $R(2,2) = \cos t_2$:解 1 取 $\sin t_2 > 0$,$t_2 = \cos^{-1} R(2,2) \in [0, \pi]$(講義式 (十六));解 2 取 $\sin t_2 < 0$,
#   $t_2 = -\cos^{-1} R(2,2)$(講義式 (十九))。
# * $R(1,2) / R(3,2) = \dfrac{\sin t_1 \sin t_2}{\cos t_1 \sin t_2} = \tan t_1$,$R(2,1) / (-R(2,3)) = \tan t_3$:這次約掉的是 $\sin t_2$。
# * 解 1:$t_1 = \operatorname{atan2}(R(1,2), R(3,2))$,$t_3 = \operatorname{atan2}(R(2,1), -R(2,3))$;解 2 的分子分母同時變號
#   (講義式 (二十)、(二十一))。
#
# 經典尤拉角的 $t_2$ 由 $\cos^{-1}$ 求得,$\cos$ 在 $t_2$ 與 $-t_2$ 相同,所以兩組解以 $\sin t_2$ 的正負號區分;
# Cardan 的 $t_2$ 由 $\sin^{-1}$ 求得,$\sin$ 在 $t_2$ 與 $\pi - t_2$ 相同,兩組解以 $\cos t_2$ 的正負號區分。

# %%
R = formulas["yxy"]
# BEGIN SOLUTION
# starter: assert ...
assert R[1, 1] == sp.cos(t2)
assert sp.simplify(R[0, 1] / R[2, 1] - sp.tan(t1)) == 0
assert sp.simplify(R[1, 0] / -R[1, 2] - sp.tan(t3)) == 0
print("yxy: R(2,2) = cos t2,  R(1,2)/R(3,2) = tan t1,  R(2,1)/(-R(2,3)) = tan t3")
# END SOLUTION

# %% [markdown] tags=["instructor-only"]
# ### 12 種順序共通的規律
#
# 把軸寫成索引 $x=1, y=2, z=3$。設順序為 $(i, j, k)$,$\varepsilon = \varepsilon_{ijk}$ 是 Levi-Civita 符號
# ($ijk$ 為 $xyz$ 的循環排列時 $+1$,否則 $-1$)。
#
# * **Cardan** $(i, j, k)$ 三軸皆不同:
#   $\sin t_2 = \varepsilon R(i,k)$,$\tan t_1 = -\varepsilon R(j,k)/R(k,k)$,$\tan t_3 = -\varepsilon R(i,j)/R(i,i)$。
# * **經典尤拉** $(i, j, i)$,令 $k$ 為第三個軸、$\varepsilon = \varepsilon_{ijk}$:
#   $\cos t_2 = R(i,i)$,$\tan t_1 = R(j,i)/(-\varepsilon R(k,i))$,$\tan t_3 = R(i,j)/(\varepsilon R(i,k))$。
#
# 代入 `zxy`:$(i,j,k) = (3,1,2)$、$\varepsilon = +1$,正是上面的三式;代入 `yxy`:$(i,j,k)=(2,1,3)$、$\varepsilon=-1$。
# 下面讓 sympy 對 12 種順序逐一檢查這個規律(程式裡的索引從 0 起算):

# %% tags=["instructor-only"]
def levi_civita(a, b, c):
    return (a - b) * (b - c) * (c - a) // 2


def element(sign, row, col):
    """An element of R in the handout's 1-based notation, e.g. '-R(1,2)'."""
    return f"{'+' if sign > 0 else '-'}R({row + 1},{col + 1})"


rows = []
for seq, R in formulas.items():
    i, j, last = ("xyz".index(ch) for ch in seq)
    if seq in CARDAN_SEQUENCES:
        k = last
        eps = levi_civita(i, j, k)
        checks = [
            (eps * R[i, k], sp.sin(t2), f"sin t2 = {element(eps, i, k)}"),
            (-eps * R[j, k] / R[k, k], sp.tan(t1), f"tan t1 = {element(-eps, j, k)} / R({k + 1},{k + 1})"),
            (-eps * R[i, j] / R[i, i], sp.tan(t3), f"tan t3 = {element(-eps, i, j)} / R({i + 1},{i + 1})"),
        ]
    else:
        k = 3 - i - j
        eps = levi_civita(i, j, k)
        checks = [
            (R[i, i], sp.cos(t2), f"cos t2 = R({i + 1},{i + 1})"),
            (R[j, i] / (-eps * R[k, i]), sp.tan(t1), f"tan t1 = R({j + 1},{i + 1}) / {element(-eps, k, i)}"),
            (R[i, j] / (eps * R[i, k]), sp.tan(t3), f"tan t3 = R({i + 1},{j + 1}) / {element(eps, i, k)}"),
        ]
    assert all(sp.simplify(expr - target) == 0 for expr, target, _ in checks)
    rows.append(f"{seq}  eps={eps:+d}   " + "   ".join(label for _, _, label in checks))
print("\n".join(rows))

# %% [markdown] tags=["instructor-only"]
# ### 函式庫的做法:一個演算法、三個互相一致的角度
#
# `Rot2Ang` 用上述的 $t_1$ 公式(以正負號因子 $\sigma=\pm1$ 選解 1 或解 2),但 $t_2$ 與 $t_3$ 不直接由 $R$ 的元素求,
# 而是先「退掉」第一次旋轉:$M = R_i(t_1)^{T} R = R_j(t_2)\,R_c(t_3)$,再以 atan2 由 $M$ 的第 $j$ 列讀 $t_3$、由第 $c$ 行讀 $t_2$。
# $M$ 的這些元素都是大小約為 1 的量,所以三個角度永遠能把矩陣重建到捨入誤差,即使在萬向鎖附近——那裡 $R$ 中 $t_1$、$t_3$
# 的分子分母都趨近 0,各自取 atan2 會彼此不一致;講義的 $\sin^{-1}$ 在 $\pm 1$ 附近也會失去精度。

# %% [markdown] tags=["prompt", "ex-rot2ang", "in-lib"]
# **✏️ 習題 2.2 `Rot2Ang`**:在 `lib/rotations.py` 完成 `Rot2Ang(Rot, sequence)`:`Rot` 是 `[nframes, 3, 3]`(或一個 `[3, 3]`),
# 回傳 `[nframes, 3]` 的尤拉角(度),第 k 欄是第 k 次旋轉的角度。
#
# * 12 種順序用**同一個**演算法:把習題 1.2、1.3 的做法寫成「由軸的字母算出元素的索引與正負號」,而不是 12 個 `if`;
# * 預設 `solution=1` 是講義的分支(Cardan:$\cos t_2 > 0$;經典尤拉:$\sin t_2 > 0$),`solution=2` 回傳另一組解;
# * **萬向鎖**(Cardan $t_2 = \pm 90^\circ$、經典尤拉 $t_2 = 0^\circ$ 或 $180^\circ$)時 $t_1$、$t_3$ 的分子分母都是 0:
#   約定取 $t_3 = 0$,把整個繞鎖定軸的旋轉放進 $t_1$,並用 `warnings.warn` 說明有幾幀(第 7 節);
# * 評分看重建出的矩陣:`Ang2Rot(Rot2Ang(R, seq), seq)` 與 `R` 的差要小於 $10^{-6}$,鎖定的幀與它附近的幀也一樣;
# * 輸入不是 `[..., 3, 3]` 或不是旋轉矩陣(不正交、行列式為 −1)時 `raise ValueError`,說明預期什麼、收到什麼。
#
# 下面量一量:讓 $t_2$ 從 $90^\circ$ 偏離 $\delta$,比較講義公式直接套用與你的 `Rot2Ang` 重建矩陣的最大誤差,接著是公開檢查 `check("Rot2Ang")`。

# %%
def naive_zxy(R):
    """The handout's solution-1 formulas for 'zxy' (your exercise 1.2) applied literally, in degrees:
    asin for t2 and an independent atan2 for each of t1 and t3; R is [nframes, 3, 3], the result [nframes, 3]."""
    # BEGIN SOLUTION
    # starter: return np.full((len(R), 3), np.nan)  # ✏️ 用習題 1.2 的公式(解 1)寫出三個角
    return np.rad2deg(np.column_stack([
        np.arctan2(-R[:, 0, 1], R[:, 1, 1]),
        np.arcsin(np.clip(R[:, 2, 1], -1.0, 1.0)),
        np.arctan2(-R[:, 2, 0], R[:, 2, 2]),
    ]))
    # END SOLUTION


deltas = 10.0 ** np.arange(-12, 2)
naive_err, library_err = [], []
for delta in deltas:
    angles = np.column_stack([rng.uniform(-180, 180, 500), np.full(500, 90.0 - delta), rng.uniform(-180, 180, 500)])
    R = Ang2Rot(angles, "zxy")
    with warnings.catch_warnings():
        # the closest frames are within LOCK_TOL of the lock; here we only measure
        warnings.simplefilter("ignore", GimbalLockWarning)
        theta = Rot2Ang(R, "zxy")
    naive_err.append(np.abs(Ang2Rot(naive_zxy(R), "zxy") - R).max())
    library_err.append(np.abs(Ang2Rot(theta, "zxy") - R).max())
    print(f"delta = {delta:7.0e} deg   naive: {naive_err[-1]:8.1e}   Rot2Ang: {library_err[-1]:8.1e}")
assert max(library_err) < GRADING_TOL
if np.isfinite(naive_err).all():  # once naive_zxy holds your formulas: they are good enough for this homework
    assert max(naive_err) < GRADING_TOL

fig, ax = plt.subplots(figsize=(6, 3.5))
ax.loglog(deltas, naive_err, "o-", label="handout formulas (asin + atan2)")
ax.loglog(deltas, np.maximum(library_err, 1e-17), "s-", label="Rot2Ang")
ax.axhline(GRADING_TOL, color="gray", ls=":", label="grading tolerance 1e-6")
ax.axvspan(deltas[0] / 2, np.rad2deg(LOCK_TOL), color="0.9", label="|cos t2| <= LOCK_TOL (t3 = 0)")
ax.set_xlabel("distance of t2 from 90 deg (deg)")
ax.set_ylabel("max |rebuilt R - R|")
ax.set_title("zxy: rebuilding the matrix from its angles")
ax.set_ylim(1e-16, 1e-4)
ax.legend(loc="upper right", fontsize="small")
fig.tight_layout()
show(fig, alt=f"Log-log plot of the largest error of the rebuilt zxy matrix against the distance of t2 from 90 deg "
     f"(1e-12 to 10 deg): the handout formulas (circles) peak at {max(naive_err):.0e} near "
     f"{deltas[int(np.argmax(naive_err))]:.0e} deg, Rot2Ang (squares) stays at or below {max(library_err):.0e}; "
     "both are below the grading tolerance 1e-6 (dotted line).")

# %% [markdown]
# 講義的公式(你的 `naive_zxy`)在 $t_2$ 離 $90^\circ$ 很遠時誤差在捨入等級;越靠近,$\sin^{-1}$ 在 1 附近的斜率趨於無窮,誤差變大,
# 在 $\delta \approx 10^{-6}$ 度附近最大(約 $3\times10^{-9}$),之後又隨 $\delta$ 變小($t_1$、$t_3$ 的誤差在矩陣中乘著趨近 0 的
# $\cos t_2$)。最大的誤差也遠小於評分的容許誤差 $10^{-6}$:**講義的公式對這份作業是夠用的**;只有正好在鎖定點上
# (分子分母都正好是 0,`atan2(0, 0)` 給出 0)需要第 7 節的約定。工作簿自己的 `Rot2Ang` 在 $|\cos t_2| > 10^{-12}$
# (`LOCK_TOL`)的每個距離都維持在捨入誤差的等級(約 $10^{-15}$);在那以內(上一格的 $\delta \le 10^{-11}$ 度)它改用萬向鎖的約定
# $t_3 = 0$,誤差就是被捨去的 $|\cos t_2|$ 那麼大,與講義的公式相同。

# %% [markdown]
# `Rot2Ang` 的公開檢查包括萬向鎖上與它附近的矩陣:

# %%
check("Rot2Ang")

# %% [markdown]
# ## 6. 任意長度的旋轉順序
#
# 講義提到:計算法則不變,`RotFormula` 不必限定 12 種順序,任意長度的 xyz 字串都可以。例如 `'xyzx'` 有四個角 `t1 … t4`:

# %%
R4 = RotFormula("xyzx")
display(Math(r"R_{xyzx} = " + sp.latex(R4)))
symbols4 = sp.symbols("t1:5")
print("symbols:", sorted(R4.free_symbols, key=str))
assert R4.free_symbols == set(symbols4)

# the same product built numerically from four elemental matrices
deg4 = rng.uniform(-180, 180, 4)
numeric = np.array(R4.subs(dict(zip(symbols4, np.deg2rad(deg4))))).astype(float)
by_hand = Ang2Rot([deg4[0], deg4[1], deg4[2]], "xyz") @ Ang2Rot([deg4[3], 0, 0], "xyz")
assert np.allclose(numeric, by_hand, atol=1e-14)

# two rotations about the same axis merge into one: Rz(t1) Rz(t2) = Rz(t1 + t2)
assert is_zero(RotFormula("zz") - RotFormula("z").subs(t1, t1 + t2))
print("R_xyzx matches the numeric product; R_zz = R_z(t1 + t2)")

# %% [markdown]
# 最後一個檢查也說明了為什麼 12 種三個角的旋轉順序不允許相鄰兩軸相同:`'zzy'` 其實只有兩個自由度。

# %% [markdown]
# ## 7. 萬向鎖:`Rot2Ang` 的約定
#
# 當 Cardan 順序的 $t_2 = \pm 90^\circ$(經典尤拉順序的 $t_2 = 0^\circ$ 或 $180^\circ$)時,第一與第三次旋轉的軸重合。
# `Rot2Ang` 在這種幀採用固定的約定:**$t_3 = 0$,整個繞鎖定軸的旋轉放進 $t_1$**,並發出一次警告,說明有幾幀。
# (這時矩陣還決定了哪些角度、有幾組解、為什麼,是問答題一 (c)。)

# %% [markdown] tags=["instructor-only"]
# **兩組解。** 對 Cardan 順序,$(t_1+\pi,\ \pi-t_2,\ t_3+\pi)$ 與 $(t_1, t_2, t_3)$ 給出同一個矩陣;
# 對經典尤拉順序則是 $(t_1+\pi,\ -t_2,\ t_3+\pi)$。所以「由矩陣求尤拉角」不是唯一解,講義用 $\cos t_2$(或 $\sin t_2$)的正負號選出其中一組。

# %% tags=["instructor-only"]
assert is_zero(formulas["zxy"].subs({t1: t1 + sp.pi, t2: sp.pi - t2, t3: t3 + sp.pi}, simultaneous=True) - formulas["zxy"])
assert is_zero(formulas["yxy"].subs({t1: t1 + sp.pi, t2: -t2, t3: t3 + sp.pi}, simultaneous=True) - formulas["yxy"])

R = Ang2Rot(np.array([[30.0, 120.0, -45.0]]), "zxy")   # t2 in the second quadrant: cos t2 < 0
solution_1 = Rot2Ang(R, "zxy", solution=1)
solution_2 = Rot2Ang(R, "zxy", solution=2)
print("solution 1:", np.round(solution_1[0], 6), "  solution 2:", np.round(solution_2[0], 6))
assert np.allclose(Ang2Rot(solution_1, "zxy"), R) and np.allclose(Ang2Rot(solution_2, "zxy"), R)

# %% [markdown] tags=["instructor-only"]
# 原本的角度 $(30^\circ, 120^\circ, -45^\circ)$ 是解 2;解 1 是 $(-150^\circ, 60^\circ, 135^\circ)$。兩者都正確——比較角度時,要先確定用的是同一個解;
# 真正唯一的是矩陣。
#
# **萬向鎖。** 當 Cardan 順序的 $t_2 = \pm 90^\circ$(經典尤拉順序的 $t_2 = 0^\circ$ 或 $180^\circ$)時,第一與第三次旋轉的軸重合,
# 矩陣只依賴 $t_1 \pm t_3$。以 `zxy`、$t_2 = 90^\circ$ 為例:

# %% tags=["instructor-only"]
locked = sp.trigsimp(formulas["zxy"].subs(t2, sp.pi / 2))
display(Math(r"R_{zxy}\big|_{t_2 = \pi/2} = " + sp.latex(locked)))
assert is_zero(locked - RotFormula("zx").subs({t1: t1 + t3, t2: sp.pi / 2}, simultaneous=True))
print("at t2 = 90 deg: R_zxy = Rz(t1 + t3) Rx(90 deg), only t1 + t3 is determined")

# %% [markdown]
# 下一格檢查你的 `Rot2Ang` 遵守這個約定:第一個矩陣(索引 0)正好在鎖定點($t_2 = 90^\circ$),第二個是一般的姿勢。

# %%
R = Ang2Rot(np.array([[30.0, 90.0, 20.0], [10.0, 40.0, 5.0]]), "zxy")
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    theta = Rot2Ang(R, "zxy")
print("warning:", caught[0].category.__name__, "-", caught[0].message)
print("angles:\n", np.round(theta, 6))
assert len(caught) >= 1 and theta[0, 2] == 0 and np.isclose(theta[0, 0], 30 + 20)
assert np.allclose(Ang2Rot(theta, "zxy"), R, atol=1e-12, rtol=0)

# %% [markdown]
# 看得見的萬向鎖:黑色虛線是第一個旋轉軸(固定的 $z$),粉紅色點線是第三個(轉過兩次之後的 $y$)。$t_2 = 90^\circ$ 時兩者重合,
# 轉 $t_1$ 與轉 $t_3$ 變成同一件事:三個角度只剩兩個能獨立改變姿勢。失去一個自由度的是這組參數(尤拉角),不是旋轉本身;
# 圖中的文字顯示鎖定的判斷(`lock mask ... ON`)。

# %% tags=["illustration"]
show(draw_gimbal("zxy", 30, 90, 20))

# %% [markdown]
# **自己動手**(在 JupyterLab 執行):把 $t_2$ 慢慢拉向 $\pm 90^\circ$(經典尤拉順序則是 $0^\circ$ 或 $180^\circ$),看兩條軸如何靠攏,
# 以及 `Rot2Ang` 的兩組解如何只剩 $t_1 \pm t_3$ 有意義。

# %% tags=["nbval-ignore-output"]
gimbal_explorer("zxy", 30, 60, 20)

# %% [markdown]
# 不需要 kernel 的版本:$t_2$ 從 $0^\circ$ 掃到 $90^\circ$。

# %% tags=["illustration"]
gimbal_player("zxy", t1=30, t3=20)

# %% [markdown]
# ## 小結
#
# * 尤拉角(繞移動軸)= 基本矩陣依序**右乘**:$R_{abc} = R_a R_b R_c$;固定角(繞固定軸)= 依序**左乘**。
# * `RotFormula` 以一個迴圈產生任意 xyz 字串的公式;`zxy`、`yxy` 與講義逐項相同,12 種順序都與數值的 `Ang2Rot` 一致。
# * 萬向鎖時 `Rot2Ang` 取 $t_3 = 0$;評分比較的是角度重建出的矩陣,不是角度本身。
#
# 下一步:習題二把這些函式用在動作捕捉資料的六個關節上。

# %% [markdown] tags=["instructor-only"]
# 答案的小結(不在學生版):
#
# * 尤拉角 `'abc'` 與固定角 `'cba'`(角度順序反過來)是同一件事。
# * 反推公式由只含 $t_2$ 的元素與兩個比值求出三個角;比值約掉的因子的正負號選出兩組解之一,所以要用 atan2。
# * 萬向鎖時只剩 $t_1 \pm t_3$ 有意義。
