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
# # 講義之外:為什麼是 ZXY、換個順序會怎樣、角度有多可靠
#
# 作業教你算出 ZXY 關節角度;這本筆記本在同一份資料(課程的 `walking.c3d`、`subcali.c3d`,或 `course.toml` 指定的試驗)上
# 回答三個接著該問的問題。
# 它不是作業,沒有要繳交的部分(學生版也是閱讀材料);它用到問答題二、三的結果,先完成 `04_questions` 再讀。
#
# **你將學到**
#
# 1. Grood & Suntay (1983) 的**關節座標系統** (joint coordinate system, JCS),也是 ISB 建議 (Wu et al., 2002)
#    的髖、踝角度,和你的 ZXY 角度是什麼關係(教師版:這一節回答問答題二 (a));
# 2. 換一個 Cardan 順序(`zyx`、`xzy`、`yxz`),屈曲差得少,內收/外展與旋轉在膝關節大幅屈曲時差得最多;
# 3. 角度有多可靠:膝屈曲軸放偏 5°、10°,或標記點有 1–2 mm 的雜訊時,曲線會怎麼變(交互干擾 cross-talk,
#    Piazza & Cavanagh, 2000);
# 4. 靜態偏移的兩個公式各自重新定義了哪一個肢段,以及「站立 = 解剖中立」這個假設的代價(Cappozzo et al., 1995)。
#
# 完整的文獻列在最後。

# %% tags=["hide-input"]
# %load_ext autoreload
# %autoreload 2
import numpy as np

from lib.given.anatomy import COURSE_NAMES, JOINTS, clinical_angles
from lib.given.events import cycle_percent, first_cycle
from lib.given.interactive import knee_axis_explorer, knee_axis_player
from lib.given.limbs import segment_frames, segment_rotations
from lib.given.plots import plot_angle_sets, show
from lib.given.prose import say
from lib.given.rotation_tools import wrap180
from lib.given.sensitivity import KneeAxisView, knee_angles, noisy_knee_angles, turned_epicondyles
from lib.given.trials import NO_OFFSET, trial_parameters
from lib.joints import joint_rotations, static_joint_rotations
from lib.rotations import JointAngOffset, Rot2Ang

# %% [markdown]
# **參數**:資料與 `02_joint_angles` 相同(`course.toml` 的 `[trial]`,或環境變數 `HMA_TRIAL`、`HMA_STATIC`、`HMA_MARKERSET`);
# 只對課程資料成立的 `assert` 只在 `params.is_course_trial` 時執行。

# %% tags=["parameters"]
params = trial_parameters()  # course.toml [trial]; HMA_TRIAL, HMA_STATIC, HMA_MARKERSET override it
print(params.describe())

# %% tags=["hide-input"]
rng = np.random.default_rng(2026)
walk, static = params.load()
cycle_side, start, end = first_cycle(walk.markers)  # the left cycle, else the right
percent = cycle_percent(walk.n_frames, start, end)
in_cycle = (percent >= 0) & (percent <= 100)
frames = {side: segment_frames(walk.markers, side) for side in "LR"}
Rd = {side: joint_rotations({s: R for s, (R, _) in frames[side].items()}) for side in "LR"}


def anatomical(R, sequence, joint, side):
    """Clinical angles [flexion, adduction, rotation] of R decomposed with any Cardan sequence: the column of
    each axis letter, in the order z, x, y, with the clinical signs of lib.given.anatomy."""
    theta = Rot2Ang(R, sequence)
    return clinical_angles(theta[:, [sequence.index(a) for a in "zxy"]], joint, side)


# %% [markdown]
# ## 1. 關節座標系統 (JCS)
#
# Grood & Suntay (1983) 為膝關節提出、ISB 建議用於髖與踝 (Wu et al., 2002) 的關節座標系統,不是先算一個矩陣再分解,
# 而是直接在兩個肢段上取三條**軸**,三個角度都由這三條軸得到。它和你的 ZXY 分解是什麼關係、三條軸各是哪一個肢段的哪一條軸,
# 正是問答題二 (a) 要你推導的,所以這一節只在教師版。

# %% [markdown] tags=["instructor-only"]
# 關節座標系統的三條軸:$\mathbf e_1$ 固定在近端肢段上(屈曲/伸展繞它),$\mathbf e_3$ 固定在遠端肢段上(內旋/外旋繞它),
# $\mathbf e_2$ 是同時垂直於兩者的**浮動軸** (floating axis)(內收/外展繞它)。三個角度逐幀等於關節矩陣 $R = A^{T}B$ 的
# ZXY 尤拉角;下面寫出 $\mathbf e_1$、$\mathbf e_3$ 各是肢段的哪一條軸,並用資料確認六個關節、所有幀的差都在 $10^{-9}$ 度以下。

# %% [markdown] tags=["instructor-only"]
# * $\mathbf e_1$:近端肢段的 $z$ 軸,$A\,\mathbf e_z$——屈曲/伸展繞它;
# * $\mathbf e_3$:遠端肢段的 $y$ 軸(長軸),$B\,\mathbf e_y$——內旋/外旋繞它;
# * $\mathbf e_2 = \dfrac{\mathbf e_3 \times \mathbf e_1}{|\mathbf e_3 \times \mathbf e_1|}$:浮動軸。

# %% [markdown] tags=["instructor-only"]
# 三個角度都由軸的內積與 atan2 得到(`lib/given/jcs.py`):屈曲是浮動軸繞 $\mathbf e_1$ 離開近端 $x$ 的角度,
# $\operatorname{atan2}(\mathbf e_2\cdot A\mathbf e_y,\ \mathbf e_2\cdot A\mathbf e_x)$;內收/外展是 $\mathbf e_3$ 離開
# 垂直於 $\mathbf e_1$ 的平面的角度,$\operatorname{atan2}(\mathbf e_3\cdot\mathbf e_1,\ \mathbf e_3\cdot(\mathbf e_1\times\mathbf e_2))$;
# 旋轉是遠端 $x$ 繞 $\mathbf e_3$ 離開浮動軸的角度,$\operatorname{atan2}(\mathbf e_2\cdot B\mathbf e_z,\ \mathbf e_2\cdot B\mathbf e_x)$。
# 它們應該逐幀等於 $R = A^{T}B$ 的 ZXY 尤拉角:第一次旋轉繞近端的 $z$,第三次繞(轉過兩次之後的)遠端 $y$,
# 第二次繞的正是被兩者夾住的那條軸。

# %% tags=["instructor-only"]
from lib.given.jcs import jcs_angles  # the instructor's: the student edition does not ship it (it is a ZXY Rot2Ang)

worst = 0.0
for side in "LR":
    for joint, (proximal, distal) in JOINTS.items():
        A, B = frames[side][proximal][0], frames[side][distal][0]
        from_axes = jcs_angles(A, B)
        from_matrix = Rot2Ang(Rd[side][joint], "zxy")
        gap = np.nanmax(np.abs(wrap180(from_axes - from_matrix)))  # frames missing a marker are NaN in both
        worst = max(worst, gap)
        assert gap < 1e-9, (side, joint, gap)
print(f"JCS angles from the axes vs ZXY angles of the joint matrix: all {walk.n_frames} frames, "
      f"6 joints: max difference {worst:.1e} deg")

# %% [markdown] tags=["instructor-only"]
# 右膝在屈曲最大的那一幀:點線是大腿(近端)的軸,虛線是小腿(遠端)的軸,粗線是 JCS 的三個軸。
# 浮動軸 $\mathbf e_2$ 既不屬於大腿也不屬於小腿,它隨兩者的相對姿勢「浮動」;$\mathbf e_1$ 與 $\mathbf e_3$ 的夾角是
# $90^\circ$ 減去內收/外展角。

# %% tags=["instructor-only"]
from lib.given.jcs import draw_jcs, jcs_axes  # the instructor's: which axes the JCS takes is question 2 (a)

knee = clinical_angles(Rot2Ang(Rd["R"]["knee"], "zxy"), "knee", "R")
peak = int(np.nanargmax(np.where(in_cycle, knee[:, 0], np.nan)))
A, B = frames["R"]["thigh"][0][peak], frames["R"]["shank"][0][peak]
centre = (walk.markers["RLFC"][peak] + walk.markers["RMFC"][peak]) / 2
e1, e2, e3 = (v[0] for v in jcs_axes(A[np.newaxis], B[np.newaxis]))
assert abs(np.degrees(np.arccos(e1 @ e3)) - (90 - Rot2Ang(Rd["R"]["knee"][peak][np.newaxis], "zxy")[0, 1])) < 1e-9
show(draw_jcs(A, B, centre, title=f"right knee at its peak flexion ({knee[peak, 0]:.0f} deg, "
              f"{percent[peak]:.0f}% of the cycle)", length=150.0))

# %% [markdown]
# **左側的正負號。** ISB 的座標系統為右側定義;左側要讓正值有相同的臨床意義(正 = 屈曲、內收、內旋)。
# 作法有兩種:把左側的座標系統鏡射(例如讓左側的 $z$ 軸指向外側),或保留同一組軸的方向、把會反向的角度變號。
# 這本工作簿用後者:兩側的 $x$ 朝前、$y$ 朝上、$z$ 都指向受試者的右方,所以左側繞 $x$、繞 $y$ 的正角是外展、外旋,
# `clinical_angles` 把左側的內收/外展與旋轉變號(膝屈曲在兩側都是繞 $z$ 的負角,也變號)。兩者一致:
# 左側的 JCS 角度乘上這組正負號,就是 `clinical_angles` 的結果(教師版在這裡逐一確認)。

# %% tags=["instructor-only"]
for joint, (proximal, distal) in JOINTS.items():
    A, B = frames["L"][proximal][0], frames["L"][distal][0]
    signs = clinical_angles(np.ones((1, 3)), joint, "L")[0]
    assert np.allclose(jcs_angles(A, B) * signs, clinical_angles(Rot2Ang(Rd["L"][joint], "zxy"), joint, "L"),
                       equal_nan=True)
    print(f"left {joint}: clinical = JCS angles x {signs.astype(int).tolist()}")

# %% [markdown]
# ## 2. 換一個旋轉順序會怎樣?
#
# 同一個關節矩陣也可以用其他 Cardan 順序分解。把每個角度依它繞的軸排回(屈曲 z、內收 x、旋轉 y)再比較:
# 下表是每個關節、每個順序與 ZXY 的最大差(左腳週期內,度)與發生的時間。

# %% tags=["illustration"]
others = ("zyx", "xzy", "yxz")
largest = {}
for side in "LR":
    for joint in JOINTS:
        ref = anatomical(Rd[side][joint], "zxy", joint, side)
        cells = []
        for seq in others:
            diff = np.abs(wrap180(anatomical(Rd[side][joint], seq, joint, side) - ref))
            diff[~in_cycle | ~np.isfinite(diff).all(axis=1)] = 0.0  # outside the cycle, or a frame with a gap
            largest[side, joint, seq] = diff.max(axis=0)
            where = percent[diff.argmax(axis=0)]
            cells.append(f"{seq}: " + " ".join(f"{d:4.1f}@{w:3.0f}%" for d, w in zip(diff.max(axis=0), where)))
        print(f"{COURSE_NAMES[side, joint]} (flexion adduction rotation)  " + " | ".join(cells))
flexion = max(v[0] for v in largest.values())
frontal_transverse = max(max(v[1], v[2]) for v in largest.values())
knee_ft = max(max(largest[s, "knee", q][1:]) for s in "LR" for q in others)
print(f"largest difference: flexion {flexion:.1f} deg; adduction or rotation {frontal_transverse:.1f} deg "
      f"(knee {knee_ft:.1f})")
if params.is_course_trial:  # the course trial's numbers
    assert flexion < 6 and knee_ft > 2 * max(largest[s, "knee", q][0] for s in "LR" for q in others)

# %% [markdown]
# 右膝的三個角度,四種順序畫在一起:屈曲(上)幾乎重合;內收/外展與旋轉(中、下)在擺盪期膝屈曲最大時分開最多。

# %%
sets = {f"'{seq}'": anatomical(Rd["R"]["knee"], seq, "knee", "R") for seq in ("zxy",) + others}
show(plot_angle_sets(percent, sets, "knee", "R", title="right knee: four Cardan sequences"))

# %% [markdown]
# **要記住的一句話:** 大的角度(屈曲)不太受順序影響,小的角度(內收/外展、旋轉)卻可以差到與它們本身同樣大——
# 而且差最多的時候,正是大的角度最大的時候。所以不同研究的內收/外展、旋轉曲線,只有在旋轉順序(與軸的定義)相同時才能比較。
# 先繞 $z$ 並不夠:`zyx` 也先繞 $z$,屈曲卻與 `zxy` 有差(上表)。

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
zyx_flexion = max(largest[s, j, "zyx"][0] for s in "LR" for j in JOINTS)
say(f"在這份資料上:屈曲最多差 {flexion:.1f}°(`zyx` 的屈曲最多差 {zyx_flexion:.1f}°),內收/外展或旋轉最多差 "
    f"{frontal_transverse:.1f}°(膝 {knee_ft:.1f}°)。")

# %% [markdown]
# ## 3. 角度有多可靠?
#
# ### 屈曲軸放偏
#
# 膝的屈曲軸是大腿的 $z$ 軸,由兩顆股骨上髁的標記點決定。觸診的誤差會讓這條軸繞大腿的長軸轉一個小角度。
# `turned_epicondyles` 把兩顆標記點繞大腿的 $y$ 軸(過它們的中點)轉 $\pm 5^\circ$、$\pm 10^\circ$,再重算膝角度:

# %% tags=["illustration"]
reference = {side: knee_angles(walk.markers, side) for side in "LR"}
errors = (-10, -5, 5, 10)
turned = {(side, e): knee_angles(turned_epicondyles(walk.markers, side, e), side) for side in "LR" for e in errors}
for side in "LR":
    for e in errors:
        change = np.nanmax(np.abs(turned[side, e] - reference[side])[in_cycle], axis=0)
        print(f"{side} knee, axis turned {e:+3d} deg: largest change flexion {change[0]:4.1f}, "
              f"adduction {change[1]:4.1f}, rotation {change[2]:4.1f} deg")

# %% tags=["instructor-only"]
from lib.given.sensitivity import leak  # the instructor's: it answers notebook 03's question

# the leak of flexion into ab/adduction follows asin(sin(flexion) sin(tilt))
k = int(np.nanargmax(np.where(in_cycle, reference["R"][:, 0], np.nan)))
measured = turned["R", 10][k, 1] - reference["R"][k, 1]
predicted = leak(reference["R"][k, 0], 10)
print(f"right knee at peak flexion ({reference['R'][k, 0]:.0f} deg): the 10-deg axis error adds "
      f"{measured:+.1f} deg of ab/adduction; asin(sin flexion sin 10 deg) = {predicted:.1f} deg")
if params.is_course_trial:  # at the course trial's 60 deg of flexion
    assert abs(abs(measured) - predicted) < 1.5

# %% [markdown]
# 轉動屈曲軸時,旋轉角整體平移了約同樣的角度(大腿的座標系統本身轉了),而內收/外展的改變隨屈曲變大(上表、下圖):
# 站立時幾乎為 0,擺盪期膝大幅屈曲時最大,與真正的膝內翻無關。這叫交互干擾 (cross-talk, Piazza & Cavanagh, 2000);
# 它有多大、為什麼,和 notebook 03 扣除靜態姿勢時的問題是同一件事。

# %% [markdown] tags=["instructor-only"]
# 轉動屈曲軸時,旋轉角整體平移了約同樣的角度(大腿的座標系統本身轉了),而內收/外展的改變隨屈曲變大:
# 繞偏了 $\varphi$ 的軸屈曲 $\theta$,在 ZXY 裡有 $\sin^{-1}(\sin\theta\,\sin\varphi)$ 讀成了內收或外展——站立時幾乎為 0,
# 擺盪期屈曲最大時,$10^\circ$ 的偏差就是好幾度的「內翻/外翻」(上上格算出),與真正的膝內翻無關。
# 這就是交互干擾 (cross-talk, Piazza & Cavanagh, 2000)。notebook 03 的 $R_{c1}$ 把站立時膝的旋轉放到屈曲軸上,
# 擺盪期的假「外展」是同一件事,只是偏差更大。

# %%
sets = {"axis as placed": reference["R"]} | {f"turned {e:+d} deg": turned["R", e] for e in errors}
show(plot_angle_sets(percent, sets, "knee", "R", title="right knee: the flexion axis turned about the thigh"))

# %% [markdown]
# **自己動手**(在 JupyterLab 執行):拖動屈曲軸的誤差,看膝的三條曲線怎麼變。

# %% tags=["nbval-ignore-output"]
knee_view = KneeAxisView(walk.markers, "R", percent)
knee_axis_explorer(knee_view, error=10)

# %% [markdown]
# 不需要 kernel 的版本:誤差從 $-15^\circ$ 到 $+15^\circ$,每格 $5^\circ$。

# %%
knee_axis_player(KneeAxisView(walk.markers, "R", percent), range(-15, 16, 5))

# %% [markdown]
# ### 標記點的雜訊
#
# 換一種不確定性:每顆標記點的每個座標加上獨立的常態雜訊(標準差 1 mm、2 mm;固定亂數種子,每種 30 次),
# 看膝角度逐幀的標準差。

# %% tags=["illustration"]
spread = {}
for sigma in (1.0, 2.0):
    runs = noisy_knee_angles(walk.markers, "R", sigma, 30, rng)
    spread[sigma] = runs.std(axis=0)[in_cycle]
    mean_sd, max_sd = np.nanmean(spread[sigma], axis=0), np.nanmax(spread[sigma], axis=0)
    print(f"{sigma:.0f} mm noise: SD over 30 runs, mean (max) per frame: flexion {mean_sd[0]:.2f} ({max_sd[0]:.2f}), "
          f"adduction {mean_sd[1]:.2f} ({max_sd[1]:.2f}), rotation {mean_sd[2]:.2f} ({max_sd[2]:.2f}) deg")
axis_effect = np.nanmax(np.abs(turned["R", 5] - reference["R"])[in_cycle], axis=0)
if params.is_course_trial:  # on the course trial 1 mm of noise matters less than a 5-deg axis error
    assert np.all(np.nanmean(spread[1.0], axis=0) < axis_effect)

# %% [markdown]
# 1 mm 的雜訊讓每一幀的角度有十分之幾度到約一度的標準差(旋轉最大:小腿與大腿的標記點彼此很近,決定長軸旋轉的標記點間距最短);
# 它是隨機的,在多次步態平均後變小。屈曲軸放偏則是**系統性**的:每一步都一樣,平均也消不掉,而且它的大小隨屈曲而變,
# 看起來就像真正的動作。報告內收/外展與旋轉時,這兩種誤差都要列入考量。

# %% [markdown] tags=["instructor-only"]
# ## 4. 靜態偏移,從肢段的角度看
#
# 寫成 $R_d = A^{T} B$($A$、$B$ 為動態時的近端、遠端方向)之後,講義的兩個公式是:
#
# * $R_{c1} = R_s^{T} R_d = (A R_s)^{T} B$:**重新定義近端肢段**——用「站立時的遠端方向」作為近端的參考座標,遠端不變;
# * $R_{c2} = R_d R_s^{T} = A^{T} (B R_s^{T})$:**重新定義遠端肢段**——把遠端肢段轉回它站立時相對近端的姿勢,近端不變。
#
# 兩者在站立時都是單位矩陣。下一格用資料確認這兩種寫法,並把六個關節扣除前、以 $R_{c1}$、以 $R_{c2}$ 扣除後的角度畫在一起。

# %% tags=["instructor-only"]
Rs = {side: static_joint_rotations(segment_rotations(static.markers, side)) if static is not None else dict(NO_OFFSET)
      for side in "LR"}
for side in "LR":
    for joint, (proximal, distal) in JOINTS.items():
        A, B, S = frames[side][proximal][0], frames[side][distal][0], Rs[side][joint]
        At = np.transpose(A @ S, (0, 2, 1))
        assert np.allclose(JointAngOffset(S, Rd[side][joint], method=1), At @ B, equal_nan=True)
        assert np.allclose(JointAngOffset(S, Rd[side][joint], method=2), np.transpose(A, (0, 2, 1)) @ (B @ S.T),
                           equal_nan=True)
        versions = {"without offset": clinical_angles(Rot2Ang(Rd[side][joint], "zxy"), joint, side),
                    "Rc1 = Rs^T Rd": clinical_angles(Rot2Ang(JointAngOffset(S, Rd[side][joint], 1), "zxy"), joint, side),
                    "Rc2 = Rd Rs^T": clinical_angles(Rot2Ang(JointAngOffset(S, Rd[side][joint], 2), "zxy"), joint, side)}
        show(plot_angle_sets(percent, versions, joint, side))

# %% [markdown] tags=["instructor-only"]
# **該報告哪一個?** 屈曲軸最該保留成解剖上定義好的那一條:它是最大的角度所繞的軸,也是交互干擾的來源(第 3 節)。
# $R_{c2}$ 保留近端的 $z$(屈曲軸)不動,只改變遠端的長軸,所以膝、髖在擺盪期的內收/外展不會被站立時的旋轉污染;
# $R_{c1}$ 把靜態姿勢放進近端的參考座標,屈曲軸跟著偏斜(偏多少,就是站立時那個關節的旋轉),擺盪期就出現假的外展。
# 因此對屈曲大的膝、髖,若要扣除靜態偏移,$R_{c2}$(重新定義遠端)比較合理;踝關節的兩者差得少(notebook 03 第 4 節)。
#
# **這個假設的代價。** 兩個公式都假設「靜態站立 = 解剖中立」:站立時的關節角度被定義為 0。對健康的受試者(講義的資料是一位健康兒童)這大致成立,
# 但若受試者有屈曲攣縮 (flexion contracture)、脛骨扭轉 (tibial torsion) 或股骨前傾,這些正是臨床要量的東西,
# 扣除之後就從資料裡消失了。
#
# **標準的替代方法:解剖校正。** CAST (Calibrated Anatomical System Technique, Cappozzo et al., 1995) 不把站立姿勢當成中立,
# 而是在靜態試驗中用指標棒 (pointer) 或額外的標記點找出骨性標記 (anatomical landmarks),把解剖座標系統定義在骨頭上,
# 再記錄它相對於肢段上標記點群 (marker cluster) 的位置;動態時由標記點群重建解剖座標系統。站立時的角度因此是量出來的,
# 不是被定義為 0 的。

# %% [markdown]
# (學生版不含第 1 節的軸與第 4 節:它們回答了問答題二、三。)
#
# ## 小結
#
# * 關節座標系統與 ZXY 分解的關係(第 1 節,教師版)是問答題二 (a) 的答案。左側的正負號由 `clinical_angles` 統一。
# * 換旋轉順序,屈曲差得少,內收/外展與旋轉卻可差到與它們本身同樣大,集中在膝關節大幅屈曲的擺盪期:比較文獻時先確認順序。
# * 屈曲軸放偏會把一部分屈曲讀成內收/外展(交互干擾):系統性、隨屈曲變大;
#   1–2 mm 的標記點雜訊則是隨機的,影響較小。
#
# ## 參考文獻
#
# * Cappozzo, A., Catani, F., Della Croce, U., & Leardini, A. (1995). Position and orientation in space of bones during
#   movement: anatomical frame definition and determination. *Clinical Biomechanics*, 10(4), 171–178.
# * Grood, E. S., & Suntay, W. J. (1983). A joint coordinate system for the clinical description of three-dimensional
#   motions: application to the knee. *Journal of Biomechanical Engineering*, 105(2), 136–144.
# * Piazza, S. J., & Cavanagh, P. R. (2000). Measurement of the screw-home motion of the knee is sensitive to errors in
#   axis alignment. *Journal of Biomechanics*, 33(8), 1029–1034.
# * Wu, G., Siegler, S., Allard, P., Kirtley, C., Leardini, A., Rosenbaum, D., Whittle, M., D'Lima, D. D., Cristofolini, L.,
#   Witte, H., Schmid, O., & Stokes, I. (2002). ISB recommendation on definitions of joint coordinate system of various
#   joints for the reporting of human joint motion—part I: ankle, hip, and spine. *Journal of Biomechanics*, 35(4), 543–548.
