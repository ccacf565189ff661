# ---
# jupyter:
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 習題三:扣除靜態校正的初始角度
#
# 以靜態站立資料 `subcali.c3d` 求出六個關節在「解剖中立姿勢」時的旋轉矩陣 $R_s$,從步行資料 `walking.c3d` 的關節矩陣 $R_d$
# 中扣除,比較扣除前後的 ZXY 尤拉角,並比較講義的兩個公式。
#
# **你將學到**
#
# 1. 為什麼站立時的關節角度不是 0°,以及如何用靜態校正 (static calibration) 扣除;
# 2. 講義式 (二十二)、(二十三) 的意義:$R_{c1} = R_s^{T} R_d$ 與 $R_{c2} = R_d R_s^{T}$;
# 3. 兩個公式在哪裡、差多少——問答題三的數據。

# %% tags=["hide-input"]
# %load_ext autoreload
# %autoreload 2
import matplotlib.pyplot as plt
import numpy as np

from lib.events import cycle_percent, foot_strikes
from lib.joints import COURSE_NAMES, JOINTS, clinical_angles, joint_rotations, static_joint_rotations
from lib.mocap import course_file, load_trial
from lib.plots import SIDE_NAMES, largest_difference, plot_offset
from lib.rotations import JointAngOffset, RotAngConvert
from lib.selfcheck import check

SIDES = "LR"

# %% [markdown]
# ## 1. 靜態姿勢的關節矩陣 $R_s$
#
# `subcali.c3d` 只有一幀(實驗室已把靜態站立的各幀平均)。`static_joint_rotations` 對有效幀取平均,
# 再用 SVD 投影回最接近的旋轉矩陣;只有一幀時就是該幀的關節矩陣。站立時的 ZXY 角度就是要扣除的「初始角度」:

# %%
static = load_trial(course_file("subcali.c3d"))
walk = load_trial(course_file("walking.c3d"))
print(f"{static.name}: {static.n_frames} frame, {len(static.markers)} markers; {walk.name}: {walk.n_frames} frames")

Rs = {side: static_joint_rotations(static.markers, side) for side in SIDES}
Rd = {side: joint_rotations(walk.markers, side) for side in SIDES}
for side in SIDES:
    for joint in JOINTS:
        z, x, y = clinical_angles(RotAngConvert(Rs[side][joint][np.newaxis], "zxy"), joint, side)[0]
        print(f"{COURSE_NAMES[side, joint]} standing: flexion {z:6.1f}, adduction {x:6.1f}, internal rotation {y:6.1f} deg")

# %% [markdown]
# 站立時的角度可達 10–20°(例如左髖外展約 17°、右髖屈曲約 12°)。這不是受試者真的彎著腿站,而是標記點黏貼位置與骨骼形狀,
# 使「座標系統對齊」與「解剖中立姿勢」不一致。
#
# ## 2. 兩個公式
#
# 以髖關節為例,下標 $p_s, t_s$ 是靜態時的骨盆、大腿方向,$p_d, t_d$ 是動態時:
#
# $$ R_{c1} = R_{p_s2t_s}^{T}\, R_{p_d2t_d} \qquad\qquad R_{c2} = R_{p_d2t_d}\, R_{p_s2t_s}^{T} $$
#
# * $R_{c1}$:先把靜態與動態的**骨盆對齊**,描述大腿從 $t_s$ 轉到 $t_d$(以靜態大腿座標表示);
# * $R_{c2}$:先把靜態與動態的**大腿對齊**,描述骨盆從 $p_d$ 轉到 $p_s$ 的相反方向(以骨盆座標表示)。
#
# 兩者在靜態姿勢 ($R_d = R_s$) 時都等於單位矩陣,也就是初始角度為 0。`JointAngOffset(Rs, Rd, method)` 計算兩者。

# %%
Rc1 = {side: {j: JointAngOffset(Rs[side][j], Rd[side][j], method=1) for j in JOINTS} for side in SIDES}
Rc2 = {side: {j: JointAngOffset(Rs[side][j], Rd[side][j], method=2) for j in JOINTS} for side in SIDES}
for side in SIDES:
    for joint in JOINTS:
        S = Rs[side][joint]
        assert np.allclose(Rc1[side][joint], S.T @ Rd[side][joint]) and np.allclose(Rc2[side][joint], Rd[side][joint] @ S.T)
        for method in (1, 2):
            assert np.allclose(JointAngOffset(S, S[np.newaxis], method), np.eye(3))  # standing -> 0 deg
print("Rc1 = Rs.T @ Rd and Rc2 = Rd @ Rs.T for all six joints; both are the identity for the standing posture")

# %% [markdown]
# **自我檢查**:`check("JointAngOffset")` 執行這個函式的公開檢查 (public checks),每個檢查一行;失敗時,下一行指出最可能的錯誤與它的標籤(例如 `[transposed]`)。
# 在 JupyterLab 改好 `lib/` 裡的函式、存檔之後,再執行一次這一格即可(筆記本已載入 `autoreload`,不必重新啟動 kernel)。

# %%
check("JointAngOffset")

# %% [markdown]
# ## 3. 扣除前後的關節角度
#
# 橫軸與習題二相同,是左腳的步態週期(第 1 幀到第 125 幀,以座標法找出的著地)。每個關節一張圖,三個軸分別是 Z(矢狀面)、
# X(冠狀面)、Y(水平面)的角度;虛線為扣除前、實線為以 $R_{c1}$ 扣除後,箭頭標出差異最大的時間點與差值。

# %%
start, end = foot_strikes(walk.markers, "L")[:2]
percent = cycle_percent(walk.n_frames, start, end)


def zxy_clinical(R, joint, side):
    return clinical_angles(RotAngConvert(R, "zxy"), joint, side)


before = {(s, j): zxy_clinical(Rd[s][j], j, s) for s in SIDES for j in JOINTS}
after1 = {(s, j): zxy_clinical(Rc1[s][j], j, s) for s in SIDES for j in JOINTS}
after2 = {(s, j): zxy_clinical(Rc2[s][j], j, s) for s in SIDES for j in JOINTS}

# %%
for joint in JOINTS:
    for side in SIDES:
        fig = plot_offset(percent, before[side, joint], after1[side, joint], joint, side)
        plt.show()

# %% [markdown]
# 扣除初始角度後,曲線大致平移了站立時的角度——但**不完全是平移**:三個角度是耦合的,扣除的是一個旋轉,而不是把三個數字各自相減。
# 最明顯的是膝關節:屈曲 60° 的擺盪期,$R_{c1}$ 的 X 角出現十幾度的「外展」。下面量一量「直接把角度相減」與「用矩陣扣除」差多少:

# %%
in_cycle = (percent >= 0) & (percent <= 100)
for side in SIDES:
    for joint in JOINTS:
        standing = zxy_clinical(Rs[side][joint][np.newaxis], joint, side)[0]
        naive = before[side, joint] - standing
        gap = np.abs(after1[side, joint] - naive)[in_cycle].max(axis=0)
        print(f"{COURSE_NAMES[side, joint]}: |matrix offset - (angles - standing angles)| up to "
              f"Z {gap[0]:4.1f}, X {gap[1]:4.1f}, Y {gap[2]:4.1f} deg")

# %% [markdown]
# ## 4. $R_{c1}$ 與 $R_{c2}$ 的比較
#
# 兩個公式對六個關節給出的角度差多少、在哪裡?(只看左腳週期內的幀)

# %%
worst = (None, 0.0)
for side in SIDES:
    for joint in JOINTS:
        matrix_gap = np.abs(Rc1[side][joint] - Rc2[side][joint])[in_cycle].max()
        parts = []
        for k, axis in enumerate("ZXY"):
            frame, d = largest_difference(after1[side, joint][:, k], after2[side, joint][:, k], within=in_cycle)
            parts.append(f"{axis} {d:+5.1f} deg at {percent[frame]:3.0f}%")
            if abs(d) > abs(worst[1]):
                worst = ((side, joint), d)
        print(f"{COURSE_NAMES[side, joint]}: max |Rc1 - Rc2| = {matrix_gap:.3f};  Rc2 - Rc1: " + ", ".join(parts))
(side_w, joint_w), d_w = worst
print(f"largest difference: {SIDE_NAMES[side_w]} {joint_w}, {d_w:+.1f} deg")

# %% [markdown]
# 差異最大的關節,兩條曲線畫在一起(虛線 $R_{c1}$、實線 $R_{c2}$):

# %%
fig = plot_offset(percent, after1[side_w, joint_w], after2[side_w, joint_w], joint_w, side_w,
                  labels=("Rc1 = Rs^T Rd", "Rc2 = Rd Rs^T"))
plt.show()

# %% [markdown] tags=["solution"]
# 踝關節的兩個公式只差 1–3°;髖與膝可差 10–14°,而且集中在 X、Y 兩個小角度上。原因是 ZXY 分解的**旋轉軸**變了(問答題二、三):
#
# * $R_{c1} = R_s^{T} R_d = (R_{g2p} R_s)^{T} R_{g2d}$:第一個軸(屈曲軸)不再是近端肢段的 $z$,而是**靜態時遠端肢段的 $z$**。
#   右膝站立時有約 17° 的外旋,這條屈曲軸就偏了 17°,擺盪期 60° 的屈曲有 $\sin 17^\circ \times 60^\circ \approx 17^\circ$ 漏到 X 角——
#   正是圖中 $R_{c1}$ 的 −16°。
# * $R_{c2} = R_d R_s^{T} = R_{g2p}^{T} (R_{g2d} R_s^{T})$:第一個軸仍是近端的 $z$,改變的是第三個軸;膝的 X 角在擺盪期維持在 0° 附近。
#
# 兩者的關係是 $R_{c2} = R_d\, R_{c1}\, R_d^{T}$:同樣大小的旋轉、不同的旋轉軸(`04_questions` 有完整的驗證)。
#
# ## 小結
#
# * 站立時的關節角度不為 0;以 $R_s$ 扣除後,靜態姿勢的角度恰為 0。
# * 扣除是矩陣運算,不等於把三個角度各自減掉站立值(本資料中差異可達 13°)。
# * $R_{c1} = R_s^{T} R_d$ 與 $R_{c2} = R_d R_s^{T}$ 一般不相同(本資料中最多差 14°,右膝 X 角);$R_{c1}$ 把靜態偏移放在屈曲軸上,
#   在大幅屈曲的關節會造成角度間的串擾 (cross-talk)。
