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
# # 習題三:扣除靜態校正的初始角度
#
# 以靜態站立資料 `subcali.c3d` 求出六個關節在「解剖中立姿勢」時的旋轉矩陣 $R_s$,從步行資料 `walking.c3d` 的關節矩陣 $R_d$
# 中扣除,比較扣除前後的 ZXY 尤拉角,並比較講義的兩個公式。
#
# **你將學到**
#
# 1. 為什麼站立時的關節角度不是 0°,以及如何用靜態校正 (static calibration) 扣除;
# 2. 講義式 (二十二)、(二十三) 的意義:$R_{c1} = R_s^{T} R_d$ 與 $R_{c2} = R_d R_s^{T}$;
# 3. 兩個公式在哪裡、差多少——問答題三的資料。
#
# **這本筆記本的作業**:習題三的 `JointAngOffset`(`lib/rotations.py`,兩種方法都要)與靜態矩陣 `static_joint_rotations`、
# 差異最大的時間點 `largest_difference`(`lib/joints.py`);六個關節扣除前後的圖;
# 扣除是不是平移;兩個公式差多少、在哪裡。

# %% tags=["hide-input"]
# %load_ext autoreload
# %autoreload 2
import numpy as np

from lib.given.anatomy import COURSE_NAMES, JOINTS, clinical_angles
from lib.given.events import cycle_percent, first_cycle
from lib.given.limbs import segment_rotations
import matplotlib.pyplot as plt

from lib.given.plots import SIDE_NAMES, show
from lib.given.prose import JOINT_ZH, SIDE_ZH, say
from lib.given.selfcheck import check
from lib.given.trials import NO_OFFSET, describe_posture, trial_parameters
from lib.joints import joint_rotations, largest_difference, static_joint_rotations
from lib.rotations import JointAngOffset, RotAngConvert

SIDES = "LR"

# %% [markdown]
# **參數**:資料與 `02_joint_angles` 相同(`course.toml` 的 `[trial]`,或環境變數 `HMA_TRIAL`、`HMA_STATIC`、`HMA_MARKERSET`)。
# 沒有靜態試驗時 (`HMA_STATIC=`),動態試驗裡最安靜的站立片段代替它(每個標記點都幾乎不動、兩腳著地,至少半秒;
# `lib.given.trials.standing_window`);走路中的一幀不是站立,找不到這樣的片段時就不扣除 ($R_s = I$)。下面第一格說明用了什麼。
# 只對課程資料成立的 `assert` 只在 `params.is_course_trial` 時執行。

# %% tags=["parameters"]
params = trial_parameters()  # course.toml [trial]; HMA_TRIAL, HMA_STATIC, HMA_MARKERSET override it
print(params.describe())

# %% [markdown]
# ## 1. 靜態姿勢的關節矩陣 $R_s$
#
# 靜態的關節矩陣 $R_s$ 是靜態試驗的關節矩陣:只有一幀時(課程的 `subcali.c3d`:實驗室已把靜態站立的各幀平均)就是那一幀的;
# 別的實驗室的靜態試驗常有好幾幀,那時 $R_s$ 是各有效幀的平均,再正交化成最接近的旋轉矩陣。

# %% [markdown] tags=["prompt", "ex-static", "in-lib"]
# **✏️ 習題三 靜態關節矩陣 `static_joint_rotations`**:在 `lib/joints.py` 完成 `static_joint_rotations(Rg2)`:輸入與
# `joint_rotations` 相同(靜態試驗一側四個肢段的 `Rg2x`,一幀或多幀),回傳 `'hip'`、`'knee'`、`'ankle'` 各一個 `[3, 3]` 的
# 旋轉矩陣 $R_s$。有 NaN 的幀不算;多幀時 $R_s$ 是其餘各幀的平均、再正交化成最接近的旋轉矩陣(公開檢查也有一個六幀的靜態試驗)。
# 下一格算出兩側的 $R_s$ 與動態的 $R_d$,並印出站立時的 ZXY 角度——也就是要扣除的「初始角度」。

# %%
walk, static = params.load()
print(describe_posture(walk, static))  # the static trial, the trial's standing window, or none
if static is not None:
    print(f"{static.name}: {static.n_frames} frame(s), {len(static.markers)} markers; {walk.name}: {walk.n_frames} frames")
    Rs = {side: static_joint_rotations(segment_rotations(static.markers, side)) for side in SIDES}
else:
    Rs = {side: dict(NO_OFFSET) for side in SIDES}  # no standing posture: nothing is removed
Rd = {side: joint_rotations(segment_rotations(walk.markers, side)) for side in SIDES}
standing_angles = {}
for side in SIDES:
    for joint in JOINTS:
        z, x, y = clinical_angles(RotAngConvert(Rs[side][joint][np.newaxis], "zxy"), joint, side)[0]
        print(f"{COURSE_NAMES[side, joint]} standing: flexion {z:6.1f}, adduction {x:6.1f}, internal rotation {y:6.1f} deg")
        standing_angles[side, joint] = (z, x, y)
        assert Rs[side][joint].shape == (3, 3) and np.allclose(Rs[side][joint] @ Rs[side][joint].T, np.eye(3))

# %%
check("static_joint_rotations")

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
MOTIONS = {"hip": ("屈曲", "內收", "內旋"), "knee": ("屈曲", "內翻", "內旋"), "ankle": ("背屈", "內翻", "內旋")}
OPPOSITE = {"屈曲": "伸展", "內收": "外展", "內翻": "外翻", "內旋": "外旋", "背屈": "蹠屈"}
ranked = sorted(((abs(v), side, joint, k, v) for (side, joint), angles in standing_angles.items() for k, v in enumerate(angles)),
                reverse=True)
if static is None:
    say("這份資料沒有站立的姿勢可用:$R_s = I$,下面的扣除不改變任何角度(兩個公式也相同)。")
else:
    examples = []
    for _, side, joint, k, v in ranked[:2]:
        motion = MOTIONS[joint][k] if v >= 0 else OPPOSITE[MOTIONS[joint][k]]
        examples.append(f"{SIDE_ZH[side]}{JOINT_ZH[joint]}{motion}約 {abs(v):.0f}°")
    say(f"站立時的角度最大到 {ranked[0][0]:.0f}°(例如{'、'.join(examples)})。")

# %% [markdown]
# 站立時的關節角度一般不是 0°(上面印出的「初始角度」)。這不是受試者真的彎著腿站,而是標記點黏貼位置與骨骼形狀,
# 使「座標系統對齊」與「解剖中立姿勢」不一致。
#
# ## 2. 兩個公式
#
# 以髖關節為例,下標 $p_s, t_s$ 是靜態時的骨盆、大腿方向,$p_d, t_d$ 是動態時:
#
# $$ R_{c1} = R_{p_s2t_s}^{T}\, R_{p_d2t_d} \qquad\qquad R_{c2} = R_{p_d2t_d}\, R_{p_s2t_s}^{T} $$
#
# * $R_{c1}$(講義式 (二十二)):先把靜態與動態的**骨盆對齊**,描述大腿從 $t_s$ 轉到 $t_d$;
# * $R_{c2}$(講義式 (二十三)):先把靜態與動態的**大腿對齊**,描述骨盆從 $p_d$ 轉到 $p_s$。
#
# 兩者在靜態姿勢 ($R_d = R_s$) 時都等於單位矩陣,也就是初始角度為 0。

# %% [markdown] tags=["prompt", "ex-offset", "in-lib"]
# **✏️ 習題三 `JointAngOffset`**:在 `lib/rotations.py` 完成 `JointAngOffset(Rs, Rd, method=1)`:`Rs` 是一個 `[3, 3]` 的靜態關節矩陣,
# `Rd` 是 `[nframes, 3, 3]` 的動態關節矩陣,回傳 `[nframes, 3, 3]`。`method=1` 是講義式 (二十二) 的 $R_{c1}$(預設),
# `method=2` 是式 (二十三) 的 $R_{c2}$(兩種都會評分);其他的 `method` 要 `raise ValueError`。
# 下面先對六個關節檢查兩個公式,接著是公開檢查 `check("JointAngOffset")`。

# %%
Rc1 = {side: {j: JointAngOffset(Rs[side][j], Rd[side][j], method=1) for j in JOINTS} for side in SIDES}
Rc2 = {side: {j: JointAngOffset(Rs[side][j], Rd[side][j], method=2) for j in JOINTS} for side in SIDES}
for side in SIDES:
    for joint in JOINTS:
        S = Rs[side][joint]
        assert np.allclose(Rc1[side][joint], S.T @ Rd[side][joint], equal_nan=True)  # NaN frames stay NaN
        assert np.allclose(Rc2[side][joint], Rd[side][joint] @ S.T, equal_nan=True)
        for method in (1, 2):
            assert np.allclose(JointAngOffset(S, S[np.newaxis], method), np.eye(3))  # standing -> 0 deg
print("Rc1 = Rs.T @ Rd and Rc2 = Rd @ Rs.T for all six joints; both are the identity for the standing posture")

# %% [markdown]
# **自我檢查**:`check("JointAngOffset")` 執行這個函式的公開檢查 (public checks),每個檢查一行;失敗時,下一行指出最可能的錯誤與它的標籤(例如 `[offset-order]`)。
# 在 JupyterLab 改好 `lib/` 裡的函式、存檔之後,再執行一次這一格即可(筆記本已載入 `autoreload`,不必重新啟動 kernel)。

# %%
check("JointAngOffset")

# %% [markdown]
# ## 3. 扣除前後的關節角度
#
# 橫軸與習題二相同,是以座標法找出的著地所定的步態週期。下一格算出六個關節扣除前(`before`)、
# 以 $R_{c1}$ 扣除後(`after1`)與以 $R_{c2}$ 扣除後(`after2`)的臨床 ZXY 角度,`[nframes, 3]`,欄位依序為 Z(矢狀面)、
# X(冠狀面)、Y(水平面)。

# %%
cycle_side, start, end = first_cycle(walk.markers)  # the left cycle, else the right
percent = cycle_percent(walk.n_frames, start, end)


def zxy_clinical(R, joint, side):
    return clinical_angles(RotAngConvert(R, "zxy"), joint, side)


before = {(s, j): zxy_clinical(Rd[s][j], j, s) for s in SIDES for j in JOINTS}
after1 = {(s, j): zxy_clinical(Rc1[s][j], j, s) for s in SIDES for j in JOINTS}
after2 = {(s, j): zxy_clinical(Rc2[s][j], j, s) for s in SIDES for j in JOINTS}
in_cycle = (percent >= 0) & (percent <= 100)

# %% [markdown] tags=["prompt", "ex-largest", "in-lib"]
# **✏️ 習題三 差異最大的時間點 `largest_difference`**:在 `lib/joints.py` 完成 `largest_difference(before, after, within=None)`:
# 兩條 `[nframes]` 的角度曲線,回傳 `(frame, difference)`——`|after − before|` 最大的幀號(整個試驗的索引,從 0 起算)與那裡帶正負號的
# `after − before`。只看 `within` 為 True 的幀(預設全部);任一條曲線是 NaN 的幀不算。圖上的箭頭就畫在這裡。

# %%
check("largest_difference")

# %% [markdown] tags=["prompt", "ex-figures"]
# **✏️ 習題三的圖**:將兩側的髖、膝、踝關節繪圖(講義習題三):每個關節一張圖,圖內三個軸對應三個旋轉角(Z、X、Y),
# 每個軸兩條線——扣除靜態校正初始值前、後(以 $R_{c1}$)的角度曲線,橫軸是 % 步態週期(只畫週期內的幀),
# 並用箭頭標出差異最大的時間點(用你的 `largest_difference` 找出那一幀,`ax.annotate` 畫箭頭),標上差了幾度。
# 圖要讓人讀得出來:軸的名稱與單位、兩條線的圖例、每張圖是哪一側的哪一個關節。`show(fig)` 顯示一張圖。

# %%
# BEGIN SOLUTION
# starter: fig, axs = plt.subplots(3, 1, figsize=(6.4, 7.0), sharex=True)  # one joint of one side: Z, X, Y
# starter: # ✏️ 每個軸:percent[in_cycle] 上的 before 與 after1 兩條線、箭頭與它的差;六張圖(兩側 × 三個關節)
from lib.given.plots import plot_offset  # the instructor's figure (not in the student edition)

for joint in JOINTS:
    for side in SIDES:
        arrows = [largest_difference(before[side, joint][:, k], after1[side, joint][:, k], within=in_cycle)[0]
                  for k in range(3)]
        show(plot_offset(percent, before[side, joint], after1[side, joint], joint, side, arrows=arrows))
# END SOLUTION

# %% [markdown] tags=["prompt", "ex-shift"]
# **✏️ 扣除是平移嗎?** 和習題二的結果比較:扣除初始角度之後,曲線只是平移了靜態站立時的角度嗎?用計算回答——
# 對每個關節比較「用矩陣扣除」(`after1`)與「把角度直接減去站立時的角度」相差多少(只看週期內的幀,`in_cycle`),
# 印出每個軸最大的差,再說明哪個關節、哪個軸差最多,以及為什麼扣除不等於三個角度各自相減。

# %%
# BEGIN SOLUTION
gaps = {}
for side in SIDES:
    for joint in JOINTS:
        standing = zxy_clinical(Rs[side][joint][np.newaxis], joint, side)[0]
        naive = before[side, joint] - standing
        gap = gaps[side, joint] = np.nanmax(np.abs(after1[side, joint] - naive)[in_cycle], axis=0)
        print(f"{COURSE_NAMES[side, joint]}: |matrix offset - (angles - standing angles)| up to "
              f"Z {gap[0]:4.1f}, X {gap[1]:4.1f}, Y {gap[2]:4.1f} deg")
# END SOLUTION

# %% [markdown] tags=["solution"]
# 曲線大致平移了站立時的角度,但**不完全是平移**:三個角度是耦合的,扣除的是一個旋轉,而不是把三個數字各自相減。
# 差最多的是大幅屈曲的關節(膝)的 X、Y 角:擺盪期屈曲最大時,$R_{c1}$ 的 X 角出現一個「外展」,而角度相減的結果沒有
# (見上面的表與圖;第 4 節算出它從哪裡來)。

# %% jupyter={"source_hidden": true} tags=["instructor-only", "prose", "remove-input"]
(gap_side, gap_joint), gap_axis = max(((key, k) for key in gaps for k in range(3)), key=lambda kk: gaps[kk[0]][kk[1]])
if gaps[gap_side, gap_joint][gap_axis] < 0.05:
    say("這份資料沒有站立的姿勢可用 ($R_s = I$):用矩陣扣除與角度相減都不改變任何角度。")
else:
    say(f"這份資料上差最多的是{SIDE_ZH[gap_side]}{JOINT_ZH[gap_joint]}的 {'ZXY'[gap_axis]} 角,"
        f"{gaps[gap_side, gap_joint][gap_axis]:.1f}°。")

# %% [markdown]
# ## 4. $R_{c1}$ 與 $R_{c2}$ 的比較

# %% [markdown] tags=["prompt", "ex-rc1-rc2"]
# **✏️ 兩個公式差多少、在哪裡?** 對六個關節,印出 $R_{c1}$ 與 $R_{c2}$ 矩陣的最大差,以及兩者的 Z、X、Y 角度差最大的值與發生的時間
# (% 週期,只看週期內的幀;用你的 `largest_difference` 找出差最大的那一幀),找出差異最大的關節,把它的兩條曲線畫在一起。
# 為什麼差異集中在那個關節與那個軸?寫出 $R_{c1}$ 的 ZXY 分解的第一個旋轉軸(用近端、遠端肢段的方向 $A$、$B$ 與 $R_s$ 表示)來說明,
# 並估計屈曲會「漏」到另外兩個角多少。(兩個公式為什麼不同,是問答題三。)

# %%
# BEGIN SOLUTION
worst, by_joint = ((SIDES[0], "hip"), 0.0), {}
for side in SIDES:
    for joint in JOINTS:
        matrix_gap = np.nanmax(np.abs(Rc1[side][joint] - Rc2[side][joint])[in_cycle])
        parts = []
        for k, axis in enumerate("ZXY"):
            frame, d = largest_difference(after1[side, joint][:, k], after2[side, joint][:, k], within=in_cycle)
            parts.append(f"{axis} {d:+5.1f} deg at {percent[frame]:3.0f}%")
            by_joint[side, joint] = max(by_joint.get((side, joint), 0.0), abs(d))
            if abs(d) > abs(worst[1]):
                worst = ((side, joint), d)
        print(f"{COURSE_NAMES[side, joint]}: max |Rc1 - Rc2| = {matrix_gap:.3f};  Rc2 - Rc1: " + ", ".join(parts))
(side_w, joint_w), d_w = worst
print(f"largest difference: {SIDE_NAMES[side_w]} {joint_w}, {d_w:+.1f} deg")

# the joint that differs most: its two curves in one figure (dashed Rc1, solid Rc2)
from lib.given.plots import plot_offset  # the instructor's figure (not in the student edition)

arrows_w = [largest_difference(after1[side_w, joint_w][:, k], after2[side_w, joint_w][:, k], within=in_cycle)[0]
            for k in range(3)]
show(plot_offset(percent, after1[side_w, joint_w], after2[side_w, joint_w], joint_w, side_w, arrows=arrows_w,
                 labels=("Rc1 = Rs^T Rd", "Rc2 = Rd Rs^T")))

# the leak of flexion theta about an axis tilted by phi: asin(sin theta sin phi)
phi = abs(zxy_clinical(Rs["R"]["knee"][np.newaxis], "knee", "R")[0, 2])  # the right knee's standing rotation
peak = int(np.nanargmax(np.where(in_cycle, before["R", "knee"][:, 0], np.nan)))
theta = after1["R", "knee"][peak, 0]
leak = np.degrees(np.arcsin(np.sin(np.radians(theta)) * np.sin(np.radians(phi))))
valgus = after1["R", "knee"][peak, 1]
print(f"right knee: axis tilted by {phi:.1f} deg; at {theta:.1f} deg of flexion (peak, {percent[peak]:.0f}%) "
      f"the leak is asin(sin theta sin phi) = {leak:.1f} deg; Rc1's X angle there is {valgus:.1f} deg")
if params.is_course_trial:
    assert abs(abs(after1["R", "knee"][peak, 1]) - leak) < 3  # the course trial: the tilted axis explains the valgus
# END SOLUTION

# %% [markdown] tags=["solution"]
# 踝關節的兩個公式差得最少;髖與膝差得多,而且集中在 X、Y 兩個小角度上(上一格的表)。原因是 ZXY 分解的**旋轉軸**變了(問答題二、三):
#
# * $R_{c1} = R_s^{T} R_d = (A R_s)^{T} B$($A = R_{g2p}$、$B = R_{g2d}$):第一個軸(屈曲軸)不再是近端肢段的 $z$($A\,\mathbf e_z$),
#   而是 $A R_s \mathbf e_z$——靜態站立時遠端肢段的 $z$ 軸,固定在近端肢段上、隨它移動。
#   膝站立時有多少旋轉 $\varphi$,這條屈曲軸就偏了多少:繞偏斜 $\varphi$ 的軸屈曲 $\theta$,有 $\sin^{-1}(\sin\theta\,\sin\varphi)$
#   漏到 X 角。上一格用資料算出右膝屈曲最大時的這個量,並與那裡 $R_{c1}$ 的 X 角(一個「外展」)比較:偏斜的屈曲軸解釋了大部分的這個假外展。
# * $R_{c2} = R_d R_s^{T} = A^{T} (B R_s^{T})$:第一個軸仍是近端的 $z$,改變的是第三個軸;膝 $R_{c2}$ 的 X 角沒有那個假外展
#   (下一格寫出兩個公式的 X 角在週期內的範圍)。
#
# 兩者的關係是 $R_{c2} = R_d\, R_{c1}\, R_d^{T}$:同樣大小的旋轉、不同的旋轉軸(`04_questions` 有完整的驗證)。

# %% jupyter={"source_hidden": true} tags=["instructor-only", "prose", "remove-input"]
ankles = [v for (side, joint), v in by_joint.items() if joint == "ankle"]
others = {key: v for key, v in by_joint.items() if key[1] != "ankle"}
knee_x = {s: tuple(f(a[s, "knee"][in_cycle, 1]) for a in (after1, after2) for f in (np.nanmin, np.nanmax))
          for s in SIDES}  # the knees' X angle over the cycle: Rc1's false abduction, Rc2 without it
low, high = min(others, key=others.get), max(others, key=others.get)
if max(by_joint.values()) < 0.05:
    say("這份資料沒有站立的姿勢可用 ($R_s = I$):兩個公式相同,沒有差可看。")
else:
    say(f"在這份資料上,踝關節的兩個公式最多差 {min(ankles):.1f}–{max(ankles):.1f}°;髖與膝差 {others[low]:.1f}–{others[high]:.1f}°"
        f"({SIDE_ZH[low[0]]}{JOINT_ZH[low[1]]}最小、{SIDE_ZH[high[0]]}{JOINT_ZH[high[1]]}最大)。右膝站立時有約 {phi:.0f}° 的旋轉:"
        f"屈曲最大(${theta:.0f}^\\circ$)時 $\\sin^{{-1}}(\\sin\\theta\\,\\sin\\varphi)$ 給出約 ${leak:.1f}^\\circ$,"
        f"那裡 $R_{{c1}}$ 的 X 角是 ${valgus:.1f}^\\circ$。膝的 X 角在週期內:"
        + ";".join(f"{SIDE_ZH[s]}膝 $R_{{c1}}$ {lo1:.1f}° 到 {hi1:.1f}°、$R_{{c2}}$ {lo2:.1f}° 到 {hi2:.1f}°"
                   for s, (lo1, hi1, lo2, hi2) in knee_x.items()) + "。")

# %% [markdown]
# ## 小結
#
# * 靜態站立時的關節角度不為 0;以 $R_s$ 扣除後,靜態姿勢的角度恰為 0(兩個公式都是)。
# * 扣除初始角度是矩陣運算:這一節比較了它與「角度相減」的差別,以及講義兩個公式在六個關節上的差異。
# * 兩個公式的差異從哪裡來、該報告哪一個,是問答題二、三要回答的。
