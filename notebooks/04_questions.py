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
# # 問答題
#
# 講義的三個問答題。每一題分成幾個小題(✏️),每個小題的答案都要附上可以重跑的計算:答案不只是文字,而是讀者可以檢查的計算結果。
# 這本筆記本用到你在 notebook 01–03 完成的所有函式。
#
# 1. 由旋轉矩陣求尤拉角,是否為唯一解?若否,原因為何?如何算出另一組解?
# 2. 扣除初始角度後的旋轉矩陣,以相同的旋轉順序拆解時,旋轉軸的方向是否與扣除前相同?
# 3. 習題三的兩個公式所算出的旋轉矩陣與尤拉角是否相同?若否,原因為何?

# %% tags=["hide-input"]
# %load_ext autoreload
# %autoreload 2
import warnings

import numpy as np
import sympy as sp

from lib.given.anatomy import COURSE_NAMES, JOINTS
from lib.given.events import cycle_percent, first_cycle
from lib.given.limbs import segment_frames, segment_rotations
from lib.given.rotation_tools import wrap180
from lib.given.trials import NO_OFFSET, describe_posture, trial_parameters
from lib.joints import joint_rotations, static_joint_rotations
from lib.rotations import Ang2Rot, JointAngOffset, Rot2Ang, RotFormula

# %% [markdown]
# **參數**:資料與 `02_joint_angles` 相同(`course.toml` 的 `[trial]`,或環境變數 `HMA_TRIAL`、`HMA_STATIC`、`HMA_MARKERSET`);
# 只對課程資料成立的 `assert` 只在 `params.is_course_trial` 時執行。

# %% tags=["parameters"]
params = trial_parameters()  # course.toml [trial]; HMA_TRIAL, HMA_STATIC, HMA_MARKERSET override it
print(params.describe())

# %% tags=["hide-input"]
walk, static = params.load()
cycle_side, start, end = first_cycle(walk.markers)  # the left cycle, else the right
percent = cycle_percent(walk.n_frames, start, end)
in_cycle = (percent >= 0) & (percent <= 100)
Rd = {side: joint_rotations(segment_rotations(walk.markers, side)) for side in "LR"}
print(describe_posture(walk, static))  # exercise 3's standing posture: the static trial, a standing window, or none
Rs = {side: static_joint_rotations(segment_rotations(static.markers, side)) if static is not None else dict(NO_OFFSET)
      for side in "LR"}

# %% [markdown]
# ## 問題一:尤拉角是否為唯一解?
#
# 將旋轉矩陣轉換成尤拉角的計算方法中,尤拉角是否為唯一解?若否,其原因為何?該如何計算出另一組解?

# %% [markdown] tags=["prompt", "ex-q1a"]
# **✏️ 問題一 (a)**:由旋轉矩陣求出的尤拉角是否為唯一解?若否,原因為何?從習題 1.2 的反推公式說明:
# 哪一個因子在比值中被約掉了、它的正負號有幾種可能、$t_2$ 由 $\sin^{-1}$(或 $\cos^{-1}$)求出時又有幾個解。

# %% [markdown] tags=["solution"]
# **不是。** 反推公式只用到矩陣元素的比值,例如 `zxy` 的 $\tan t_1 = -R(1,2)/R(2,2)$:分子分母裡的 $\cos t_2$ 被約掉了,
# 而 $\sin t_2 = R(3,2)$ 在 $(-180^\circ, 180^\circ]$ 內有兩個解:$t_2$ 與 $180^\circ - t_2$($t_2 \ge 0$)或 $-180^\circ - t_2$($t_2 < 0$,講義式 (十))。兩者分別對應 $\cos t_2 > 0$ 與 $\cos t_2 < 0$,
# 所以一般的旋轉矩陣有**兩組**尤拉角(經典尤拉順序則是 $\cos t_2 = R(i,i)$ 的 $\pm t_2$,由 $\sin t_2$ 的正負號區分)。

# %% [markdown] tags=["prompt", "ex-q1b"]
# **✏️ 問題一 (b)**:如何計算出另一組解?寫出 Cardan 順序與經典尤拉順序的另一組解(以解 1 的 $t_1, t_2, t_3$ 表示),
# 並用右髖 `rRp2t`(`Rd["R"]["hip"]`)驗證:`Rot2Ang(rRp2t, "zxy", solution=2)` 與解 1 的角度不同,卻重建出同一個矩陣,
# 而且符合你寫的公式。

# %% [markdown] tags=["solution"]
# * Cardan 順序:$(t_1, t_2, t_3)$ 與 $(t_1 + 180^\circ,\ 180^\circ - t_2,\ t_3 + 180^\circ)$;
# * 經典尤拉順序:$(t_1, t_2, t_3)$ 與 $(t_1 + 180^\circ,\ -t_2,\ t_3 + 180^\circ)$。
#
# 另一組解就是在反推公式中,把被約掉的 $\cos t_2$(或 $\sin t_2$)取負號:`Rot2Ang(R, seq, solution=2)`。
# 下一格驗證:兩組角度不同,卻給出同一個矩陣。

# %%
rRp2t = Rd["R"]["hip"]
# BEGIN SOLUTION
sol1 = Rot2Ang(rRp2t, "zxy", solution=1)
sol2 = Rot2Ang(rRp2t, "zxy", solution=2)
k = int(np.flatnonzero(np.isfinite(sol1).all(axis=1))[0])  # the first frame with every marker
print(f"frame {k}, solution 1:", np.round(sol1[k], 2), "  solution 2:", np.round(sol2[k], 2))
assert np.nanmax(np.abs(Ang2Rot(sol1, "zxy") - rRp2t)) < 1e-12  # nanmax: frames missing a marker stay NaN
assert np.nanmax(np.abs(Ang2Rot(sol2, "zxy") - rRp2t)) < 1e-12
expected_2 = np.column_stack([sol1[:, 0] + 180, 180 - sol1[:, 1], sol1[:, 2] + 180])
assert np.nanmax(np.abs(wrap180(sol2 - expected_2))) < 1e-9
print(f"both solutions rebuild rRp2t in all {rRp2t.shape[0]} frames; solution 2 = (t1+180, 180-t2, t3+180)")
# END SOLUTION

# %% [markdown] tags=["prompt", "ex-q1c"]
# **✏️ 問題一 (c)**:臨床上該報告哪一組解?為什麼?萬向鎖時($\cos t_2 = 0$)又有幾組解?以 `zxy`、$t_2 = 90^\circ$ 為例,
# 用計算示範你的答案,並說明你的 `Rot2Ang` 在那裡選了哪一組。

# %% [markdown] tags=["solution"]
# 臨床上選解 1($|t_2| \le 90^\circ$):同一個髖關節姿勢,解 2 的三個角都接近 $\pm 180^\circ$,在解剖上沒有意義。
#
# **萬向鎖:無限多組解。** 當 $\cos t_2 = 0$($t_2 = \pm 90^\circ$),第一與第三次旋轉的軸重合(`zxy` 在 $t_2 = 90^\circ$ 時
# $R = R_z(t_1 + t_3)\,R_x(90^\circ)$),只有 $t_1 + t_3$ 被決定——**一整條連續的解**。`Rot2Ang` 的約定是 $t_3 = 0$。

# %%
# BEGIN SOLUTION
R_lock = Ang2Rot(np.array([40.0, 90.0, 25.0]), "zxy")
shifts = np.linspace(-60, 60, 7)
family = np.column_stack([40 + shifts, np.full_like(shifts, 90.0), 25 - shifts])
spread = np.abs(Ang2Rot(family, "zxy") - R_lock).max()
print("(t1, t2, t3) along the family:", ", ".join(f"({t1:.0f}, {t2:.0f}, {t3:.0f})" for t1, t2, t3 in family))
print(f"all give the same matrix: max difference {spread:.1e}")
assert spread < 1e-12

with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    chosen = Rot2Ang(R_lock[np.newaxis], "zxy")
print("Rot2Ang picks", np.round(chosen[0], 6), "-", caught[0].message)
assert len(caught) == 1 and chosen[0, 2] == 0
# END SOLUTION

# %% [markdown] tags=["prompt", "ex-q1d"]
# **✏️ 問題一 (d)**:這份步態資料離萬向鎖多遠?對六個關節,算出有多少比例的幀在鎖定點 $10^\circ$ 以內
# (用你的 `Rot2Ang` 求出每一幀的 $t_2$,再看它離鎖定點多近),比較 Cardan 的 `zxy` 與經典尤拉的 `yxy`,並說明這和臨床選用 ZXY 有什麼關係。

# %%
# BEGIN SOLUTION
def near_lock(R, seq, within=10.0):
    """Which frames have t2 (from Rot2Ang) within `within` degrees of gimbal lock for `seq`."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # frames at lock are what is being counted
        t2 = np.deg2rad(Rot2Ang(R, seq)[:, 1])
    distance = np.abs(np.sin(t2)) if seq[0] == seq[2] else np.abs(np.cos(t2))  # proper: lock at 0/180
    return (distance <= np.sin(np.deg2rad(within)))[np.isfinite(t2)]  # the frames with every marker


for name, seq in (("Cardan zxy", "zxy"), ("proper Euler yxy", "yxy")):
    near = {COURSE_NAMES[s, j]: near_lock(Rd[s][j], seq).mean() for s in "LR" for j in JOINTS}
    print(f"{name}: share of frames within 10 deg of gimbal lock:",
          ", ".join(f"{k} {v:.0%}" for k, v in near.items()))
assert all(near_lock(Rd[s][j], "zxy").sum() == 0 for s in "LR" for j in JOINTS)
# END SOLUTION

# %% [markdown] tags=["solution"]
# ZXY 的第二個角是內收/外展,步行時只有十幾度,$|\cos t_2|$ 遠離 0:沒有一幀靠近鎖定點,這正是臨床選 ZXY 的理由之一。
# 反過來,若用經典尤拉順序(例如 `yxy`),鎖定點在 $t_2 = 0$——也就是**接近中立姿勢**的時候,關節角度反而無法分開。

# %% [markdown]
# ## 問題二:扣除初始角度後,旋轉軸的方向是否相同?
#
# 透過定義旋轉順序可將一個旋轉矩陣拆解成沿三個非正交軸向上的旋轉。扣除初始角度後的旋轉矩陣,採用相同的旋轉順序拆解時,
# 其旋轉軸的方向是否與扣除前相同?

# %% [markdown] tags=["prompt", "ex-q2a"]
# **✏️ 問題二 (a)**:把關節矩陣寫成 $R = A^{T} B$($A$:近端肢段的方向 $R_{g2p}$,$B$:遠端肢段的方向 $R_{g2d}$)。
# ZXY 分解的三個旋轉軸在全局座標中各是什麼(用 $A$、$B$ 與 $\mathbf e_x, \mathbf e_y, \mathbf e_z$ 表示)?
# 把 $R_{c1} = R_s^{T} R_d$ 與 $R_{c2} = R_d R_s^{T}$ 也寫成「某個近端方向的轉置 × 某個遠端方向」,說明扣除後各改變了哪一個軸。

# %% [markdown] tags=["solution"]
# **一般不相同。** 一個關節矩陣寫成 $R = A^{T} B$($A$:近端肢段方向,$B$:遠端肢段方向),ZXY 分解的三個旋轉軸是
#
# * 第一軸:近端的 $z$,即 $A\,\mathbf e_z$(屈曲/伸展);
# * 第三軸:遠端的 $y$,即 $B\,\mathbf e_y$(內旋/外旋);
# * 第二軸(浮動軸):同時垂直於前兩者,$\mathrm{unit}(B\mathbf e_y \times A\mathbf e_z)$(內收/外展)。
#
# 扣除初始角度後:
#
# * $R_{c1} = R_s^{T} R_d = (A R_s)^{T} B$:遠端不變,近端換成 $A R_s$(靜態時的遠端肢段放到現在的近端上)——**第一軸改變,第三軸不變**;
# * $R_{c2} = R_d R_s^{T} = A^{T} (B R_s^{T})$:近端不變,遠端換成 $B R_s^{T}$——**第一軸不變,第三軸改變**。
#
# 浮動軸由前兩者決定,所以兩種扣除都會改變它。

# %% [markdown] tags=["prompt", "ex-q2b"]
# **✏️ 問題二 (b)**:用資料量一量:對六個關節,算出扣除前後三個軸(第一軸、浮動軸、第三軸)在左腳週期內的平均夾角,
# $R_{c1}$ 與 $R_{c2}$ 各一組(`segment_frames(walk.markers, side)` 給出每個肢段的 $A$、$B$),並先確認你建立的方向真的給出
# `JointAngOffset` 的結果。你在 (a) 的預測成立嗎?「扣除初始角度」對角度的意義是什麼?

# %%
# BEGIN SOLUTION
def zxy_axes(A, B):
    """Global directions of the three ZXY axes of R = A^T B: (proximal z, floating, distal y)."""
    first, third = A[:, :, 2], B[:, :, 1]
    floating = np.cross(third, first)
    return first, floating / np.linalg.norm(floating, axis=1, keepdims=True), third


def angle_between(u, v):
    return np.degrees(np.arccos(np.clip(np.einsum("ni,ni->n", u, v), -1.0, 1.0)))


print("mean angle between the axes after and before removing the offset (deg): first / floating / third")
for side in "LR":
    frames = segment_frames(walk.markers, side)
    for joint, (proximal, distal) in JOINTS.items():
        A, B = frames[proximal][0], frames[distal][0]
        S = Rs[side][joint]
        variants = {"Rc1": (A @ S, B), "Rc2": (A, B @ S.T)}
        for label, (A2, B2) in variants.items():
            expected = JointAngOffset(S, Rd[side][joint], method=1 if label == "Rc1" else 2)
            assert np.allclose(np.transpose(A2, (0, 2, 1)) @ B2, expected, equal_nan=True)  # they give Rc
        before = zxy_axes(A, B)
        row = []
        for label, (A2, B2) in variants.items():
            after = zxy_axes(A2, B2)
            row.append(label + " " + " / ".join(f"{np.nanmean(angle_between(a, b)[in_cycle]):5.1f}"
                                                for a, b in zip(after, before)))
        print(f"  {COURSE_NAMES[side, joint]}:  " + "    ".join(row))
# END SOLUTION

# %% [markdown] tags=["solution"]
# 表中 $R_{c1}$ 的第三軸、$R_{c2}$ 的第一軸夾角為 0(不變),另外兩軸偏了與靜態偏移同等級的角度(上表)。
# 所以「扣除初始角度」不只是把曲線平移:角度是繞**另一組軸**量的。選哪一個公式,等於選擇保留哪一個解剖軸——
# 保留近端屈曲軸的 $R_{c2}$ 在膝關節避免了屈曲漏到內收/外展的交互干擾 (cross-talk,習題三)。

# %% [markdown]
# ## 問題三:兩個公式的結果是否相同?
#
# 習題三中二個參考公式所算出來的旋轉矩陣與尤拉角是否相同?若否,試說明原因。

# %% [markdown] tags=["prompt", "ex-q3a"]
# **✏️ 問題三 (a)**:兩個公式的旋轉矩陣與尤拉角是否相同?推導 $R_{c2}$ 與 $R_{c1}$ 之間的關係(提示:用 $R_d$ 把一個寫成另一個),
# 說明兩者的旋轉「大小」(等效轉角 $\phi = \cos^{-1}\frac{\mathrm{tr}R - 1}{2}$)是否相同、差在哪裡;再對六個關節用資料驗證你的關係,
# 並印出兩者 ZXY 角度的最大差。

# %% [markdown] tags=["solution"]
# **一般不相同。** 由定義,
#
# $$ R_{c2} = R_d R_s^{T} = R_d\,(R_s^{T} R_d)\,R_d^{T} = R_d\, R_{c1}\, R_d^{T}. $$
#
# $R_{c2}$ 與 $R_{c1}$ 是**相似矩陣** (similar matrices):旋轉的**大小**相同(跡 trace 相同,等效轉角 $\phi = \cos^{-1}\frac{\mathrm{tr}R - 1}{2}$ 相同),
# 但旋轉**軸**被 $R_d$ 轉到別的方向——矩陣不同,尤拉角也就不同。

# %%
# BEGIN SOLUTION
def trace(R):
    """tr R of each frame [nframes]: 1 + 2 cos(phi), phi the equivalent (axis-angle) rotation angle."""
    return np.trace(R, axis1=-2, axis2=-1)


for side in "LR":
    for joint in JOINTS:
        S, D = Rs[side][joint], Rd[side][joint]
        Rc1, Rc2 = JointAngOffset(S, D, 1), JointAngOffset(S, D, 2)
        assert np.allclose(Rc2, D @ Rc1 @ np.transpose(D, (0, 2, 1)), equal_nan=True)  # similar matrices
        # the same trace, so the same angle phi (traces compared: arccos near phi = 0 would magnify rounding)
        assert np.allclose(trace(Rc1), trace(Rc2), equal_nan=True)
        dtheta = np.nanmax(np.abs(wrap180(Rot2Ang(Rc2, "zxy") - Rot2Ang(Rc1, "zxy")))[in_cycle], axis=0)
        print(f"{COURSE_NAMES[side, joint]}: max |Rc1 - Rc2| = {np.nanmax(np.abs(Rc1 - Rc2)[in_cycle]):.3f}, "
              f"same rotation angle; ZXY angles differ by up to {dtheta.round(1).tolist()} deg")
# END SOLUTION

# %% [markdown] tags=["prompt", "ex-q3b"]
# **✏️ 問題三 (b)**:什麼情況下兩個公式給出相同的結果?用 sympy(`RotFormula`)各舉一個相同與不相同的例子驗證。

# %% [markdown] tags=["solution"]
# 只有當 $R_s$ 與 $R_d$ 可交換 ($R_s R_d = R_d R_s$,例如兩者繞同一軸) 或 $R_s = I$(沒有靜態偏移)時兩式才相同。
# 用 sympy 看可交換的特例與一般情形:$R_s$、$R_d$ 都繞 $z$ 時兩式相同;$R_s$ 繞 $x$、$R_d$ 繞 $z$ 時就不同了。

# %%
# BEGIN SOLUTION
a, b = sp.symbols("a b")
Rz_a, Rz_b, Rx_a = (RotFormula(axis).subs("t1", angle) for axis, angle in (("z", a), ("z", b), ("x", a)))
same_axis = sp.simplify(Rz_a.T * Rz_b - Rz_b * Rz_a.T)
other_axis = sp.simplify(Rx_a.T * Rz_b - Rz_b * Rx_a.T)
assert same_axis == sp.zeros(3, 3) and other_axis != sp.zeros(3, 3)
print("Rs = Rz(a), Rd = Rz(b):  Rc1 - Rc2 =", same_axis.tolist())
print("Rs = Rx(a), Rd = Rz(b):  Rc1 - Rc2, first row =", [sp.factor(e) for e in other_axis.row(0)])
# END SOLUTION

# %% [markdown]
# ## 小結
#
# 三個問題都回到同一件事:**矩陣是唯一的,角度是對一組旋轉軸的讀法**。問題一問這個讀法有幾種,問題二問扣除靜態偏移之後
# 讀的是哪一組軸,問題三問講義的兩個扣除公式讀出的是不是同一個旋轉。繳交前確認每個 ✏️ 小題都有文字說明,也有支持它的計算。

# %% [markdown] tags=["instructor-only"]
# **解答的重點**
#
# 1. 尤拉角一般有兩組解(被約掉的 $\cos t_2$ 或 $\sin t_2$ 的正負號),萬向鎖時有無限多組;比較時要比矩陣,或先統一選解。
# 2. 扣除初始角度會改變 ZXY 分解的旋轉軸:$R_{c1}$ 換掉第一軸(近端),$R_{c2}$ 換掉第三軸(遠端),浮動軸兩者都會變。
# 3. $R_{c2} = R_d R_{c1} R_d^{T}$:同樣的旋轉量、不同的軸,所以矩陣與尤拉角一般都不同(問題三 (a) 的表);
#    只有在 $R_s$ 與 $R_d$ 可交換時才相同。
