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
# # 習題二:下肢六個關節的旋轉矩陣與 ZXY 尤拉角
#
# 由動作捕捉資料(課程的 `walking.c3d`,或 `course.toml` 指定的試驗)計算髖、膝、踝關節(左右各一)的旋轉矩陣 `lRp2t, rRp2t, lRt2s, rRt2s, lRs2f, rRs2f`
# 與其 ZXY 尤拉角,並完成講義的三個比較。
#
# **你將學到**
#
# 1. 讀取 C3D 檔:反光標記點 (markers) 的座標、力板訊號、取樣頻率;
# 2. 作業一的肢段座標系統 (segment coordinate systems) 與關節旋轉矩陣 $R_{p2d} = R_{g2p}^{T} R_{g2d}$;
# 3. 講義的三個比較 (i)–(iii):轉換兩次、轉置矩陣的角度、尤拉角與固定角 (fixed angles);
# 4. 把 ZXY 角度讀成臨床的屈曲/伸展、內收/外展、內旋/外旋,並對步態週期作圖。
#
# **這本筆記本的作業**:作業一的六個 `Coord*` 函式(`lib/segments.py`);習題二的六個關節矩陣 `joint_rotations`
# (`lib/joints.py`);習題 2.3、2.4:`RotAngConvert`、`RotAngConvFix`(`lib/rotations.py`);講義的三個比較 (i)–(iii),
# 每一個都用你自己的計算回答「是否一致?為什麼?」。

# %% tags=["hide-input"]
# %load_ext autoreload
# %autoreload 2
import numpy as np

from lib.given.anatomy import COURSE_NAMES, JOINTS, SEGMENTS, clinical_angles
from lib.given.events import cycle_percent, first_cycle, foot_strikes, plate_contacts
from lib.given.interactive import subject_explorer, subject_player
from lib.given.limbs import segment_frames
from lib.given.mocap import course_file, gait_cycle, load_trial, readc3d
from lib.given.plots import SIDE_NAMES, plot_gait_angles, show
from lib.given.prose import SIDE_ZH, listing, say
from lib.given.rotation_tools import wrap180
from lib.given.selfcheck import check
from lib.given.trials import trial_parameters
from lib.given.views3d import SubjectView
from lib.joints import joint_rotations
from lib.rotations import RotAngConvert, RotAngConvFix

# %% [markdown]
# **參數 (parameters)**:這本筆記本跑在哪一筆資料上。預設是課程的資料(`course.toml` 的 `[trial]`);
# 要換成你的實驗室的資料,改 `course.toml`,或設定環境變數 `HMA_TRIAL`、`HMA_STATIC`、`HMA_MARKERSET`(見 `06_your_lab_data`)。
# 只對課程資料成立的 `assert`(哪隻腳踩哪塊力板、沒有缺漏)只在 `params.is_course_trial` 時執行;文字裡描述資料的數字
# 都由隱藏程式碼的格子從這本筆記本的結果寫出,換了資料也跟著變。

# %% tags=["parameters"]
params = trial_parameters()  # course.toml [trial]; HMA_TRIAL, HMA_STATIC, HMA_MARKERSET override it
print(params.describe())

# %% [markdown]
# ## 1. 讀取資料
#
# 座標單位 mm,力 N。`load_trial` 把每顆標記點讀成 `[nframes, 3]` 的陣列(缺漏為 NaN),力板讀成 `walk.plates`
# (不論實驗室的軟體怎麼命名它的通道:`Fz1`、`FZ1`、`Force.Fz1`,或只由 `FORCE_PLATFORM` 參數指定);
# 給了標記點組 (marker set) 時,`walk.markers` 是作業一用到的 24 個標記點
# (兩側各 12 個,名稱同課程資料),由標記點組的檔案 `lib/given/markersets/*.toml` 對應或建構。本書的幀號 (frame) 都是從 0 起算的陣列索引:索引 $k$ 是 C3D 檔的第 $k+1$ 幀。

# %%
walk = load_trial(params.dynamic, params.markerset)
print(f"{walk.name}: {walk.n_frames} frames at {walk.point_rate:g} Hz, body mass {walk.body_mass} kg")
print(f"{len(walk.markers)} markers:", " ".join(walk.markers))
print(f"{len(walk.analogs)} analog channels at {walk.analog_rate:g} Hz:", " ".join(walk.analogs))
print(f"{len(walk.plates)} force plate(s):", "; ".join(p.describe() for p in walk.plates.values()) or "none")
complete = np.all([np.isfinite(m).all(axis=1) for m in walk.markers.values()], axis=0)  # frames with every marker
print(f"{complete.sum()} of {walk.n_frames} frames have every marker")
if params.is_course_trial:
    assert complete.all()  # the course trial has no gaps

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
who = "受試者 A(見 `data/README.md`)平地行走" if params.is_course_trial else "這份試驗"
plates_said = f"{len(walk.plates)} 塊力板(類比訊號 {walk.analog_rate:g} Hz)" if walk.plates else "沒有力板"
say(f"`{walk.name}`:{who},{walk.n_frames} 幀、以 {walk.point_rate:g} Hz 取樣;{len(walk.points)} 個點,{plates_said};"
    + (f"體重 {walk.body_mass:g} kg。" if walk.body_mass else "檔案沒有記錄體重。"))

# %% [markdown]
# ## 2. 肢段座標系統(作業一)
#
# 每個肢段的座標系統都是右手系,**x 朝前 (anterior)、y 朝上 (superior/proximal)、z 朝受試者的右方**,左側也一樣,
# 所以兩側共用同一套軸的方向。$R_{g2s}$ 的三個**行** (columns) 就是肢段 x、y、z 軸在全局座標中的單位向量,
# $\mathbf P_{\text{global}} = R_{g2s}\mathbf P_{\text{local}} + \mathbf V_{g2s}$。以下 `S` 代表該側的字首 `R` 或 `L`:
#
# | 肢段 | 原點 | 軸 |
# |---|---|---|
# | 骨盆 pelvis | SASI | $z=\mathrm{unit}(RASI-LASI)$,$y=\mathrm{unit}(z\times(SASI-SPSI))$,$x=y\times z$ |
# | 大腿 thigh | STRO | $z=\pm\mathrm{unit}(SLFC-SMFC)$,$x=\mathrm{unit}((STRO-SLFC)\times z)$,$y=z\times x$ |
# | 小腿 shank | STT | $x=\pm\mathrm{unit}((SSHA-SMMA)\times(SLMA-SMMA))$,$z=\mathrm{unit}(x\times(STT-\tfrac{SLMA+SMMA}{2}))$,$y=z\times x$ |
# | 足部 foot | SHEE | $x=\mathrm{unit}(\tfrac{SFOO+STOE}{2}-SHEE)$,$y=\pm\mathrm{unit}(x\times(SFOO-STOE))$,$z=x\times y$ |
#
# $\pm$:右側取 $+$、左側取 $-$。因為 $z$ 永遠指向受試者右方,它在右腿是外側 (lateral)、在左腿是內側 (medial);
# 一個正負號就涵蓋了作業一「右:RLFC − RMFC,左:LMFC − LLFC」這類左右差異,不必把函式抄成左右兩份。

# %%
frames = {side: segment_frames(walk.markers, side) for side in "LR"}
for side in "LR":
    for segment in SEGMENTS:
        R, origin = frames[side][segment]
        R = R[np.isfinite(R).all(axis=(1, 2))]  # a frame missing a marker is NaN as a whole
        orthonormal = np.abs(R @ np.transpose(R, (0, 2, 1)) - np.eye(3)).max()
        assert orthonormal < 1e-12 and np.allclose(np.linalg.det(R), 1.0)
print("all 8 segment frames: orthonormal and right-handed in every frame with its markers")

# the course's subject walks toward -y in the lab: each segment's x (anterior) points roughly along -y
mean_x = {seg: np.nanmean(frames["R"][seg][0][:, :, 0], axis=0) for seg in SEGMENTS}
print("mean anterior axis (lab x, y, z):", {seg: np.round(v, 2).tolist() for seg, v in mean_x.items()})

# %% [markdown] tags=["prompt", "ex-coord", "in-lib"]
# **✏️ 作業一的座標系統 `CoordPelvis`、`CoordThigh`、`CoordShank`、`CoordFoot`、`CoordG2L`、`CoordL2G`**:在 `lib/segments.py`
# 完成這六個函式(評分時佔 6 分)。前四個由標記點算出 `(Rg2x, Vg2x, local)`:`Rg2x` 為 `[nframes, 3, 3]`,它的三個行是肢段的
# x、y、z 軸;`Vg2x` 為 `[nframes, 3]` 的原點;定義就是上表(也寫在 `lib/segments.py` 開頭),一個 `side` 參數處理左右,
# 不要把函式抄成兩份。缺了標記點的幀結果是 NaN。`CoordG2L`、`CoordL2G` 做全局 ↔ 局部座標的轉換。
#
# **自我檢查**:`check("CoordPelvis")` 執行一個函式的公開檢查 (public checks),每個檢查一行;失敗時,下一行指出最可能的錯誤與它的標籤(例如 `[transposed]`)。
# 在 JupyterLab 改好 `lib/` 裡的函式、存檔之後,再執行一次這一格即可(筆記本已載入 `autoreload`,不必重新啟動 kernel)。

# %%
check("CoordPelvis")

# %%
check("CoordThigh")

# %%
check("CoordShank")

# %%
check("CoordFoot")

# %%
check("CoordG2L")

# %%
check("CoordL2G")

# %% [markdown]
# ## 3. 六個關節的旋轉矩陣與 ZXY 尤拉角
#
# 關節旋轉矩陣是遠端肢段相對近端肢段:$R_{p2d} = R_{g2p}^{T} R_{g2d}$,例如右髖 $rR_{p2t} = rR_{g2p}^{T}\, rR_{g2t}$。
# 以 ZXY 順序分解,三個角依序是繞 $z$(屈曲/伸展)、繞 $x$(內收/外展)、繞 $y$(內旋/外旋)的旋轉;
# 這三條旋轉軸在空間中各是哪一個肢段的哪一條軸,是問答題二 (a) 要你推導的。

# %% [markdown] tags=["prompt", "ex-joints", "in-lib"]
# **✏️ 習題二 六個關節的旋轉矩陣 `joint_rotations`**:在 `lib/joints.py` 完成 `joint_rotations(Rg2)`:`Rg2` 是一側四個肢段的
# `Rg2x`(`'pelvis'`、`'thigh'`、`'shank'`、`'foot'`,各為 `[nframes, 3, 3]`,由你的 `Coord*` 算出),回傳
# `'hip'`、`'knee'`、`'ankle'` 三個 `[nframes, 3, 3]` 的關節矩陣 $R_{p2d}$(髖:骨盆 → 大腿,膝:大腿 → 小腿,踝:小腿 → 足部)。
# 某一幀是 NaN 的肢段,用到它的關節在那一幀也是 NaN。下一格算出講義的六個矩陣 `lRp2t` … `rRs2f`,接著是公開檢查。

# %%
Rg2 = {side: {segment: R for segment, (R, _) in frames[side].items()} for side in "LR"}
joint_R = {side: joint_rotations(Rg2[side]) for side in "LR"}
course = {COURSE_NAMES[side, joint]: joint_R[side][joint] for side in "LR" for joint in JOINTS}
lRp2t, rRp2t, lRt2s, rRt2s, lRs2f, rRs2f = (course[k] for k in ("lRp2t", "rRp2t", "lRt2s", "rRt2s", "lRs2f", "rRs2f"))
for name, R in course.items():
    R = R[np.isfinite(R).all(axis=(1, 2))]
    assert np.allclose(R @ np.transpose(R, (0, 2, 1)), np.eye(3))
print("six joint matrices lRp2t ... rRs2f:", ", ".join(course), f"each [{walk.n_frames}, 3, 3], all rotations")

# %%
check("joint_rotations")

# %% [markdown] tags=["prompt", "ex-convert", "in-lib"]
# **✏️ 習題 2.3 `RotAngConvert`**:在 `lib/rotations.py` 完成 `RotAngConvert(Input, sequence)`:輸入是旋轉矩陣
# `[nframes, 3, 3]` 就回傳尤拉角 `[nframes, 3]`(用你的 `Rot2Ang`),輸入是尤拉角就回傳矩陣(用你的 `Ang2Rot`)。
# 依講義,要自己判斷輸入是哪一種,而且**三幀的尤拉角(也是 `[3, 3]`)不能被誤判成一個旋轉矩陣**:用什麼規則區分兩者,
# 由你決定,寫在函式的 docstring 裡,並在後面的公開檢查 `check("RotAngConvert")` 確認。

# %%
zxy = {name: RotAngConvert(R, "zxy") for name, R in course.items()}
for name, theta in zxy.items():
    low, high = np.nanmin(theta, axis=0), np.nanmax(theta, axis=0)
    print(f"{name}: {course[name].shape} -> ZXY angles {theta.shape}, range z [{low[0]:6.1f}, {high[0]:6.1f}]  "
          f"x [{low[1]:6.1f}, {high[1]:6.1f}]  y [{low[2]:6.1f}, {high[2]:6.1f}] deg")

# %%
check("RotAngConvert")

# %% [markdown]
# ## 4. 講義的三個比較
#
# ### (i) `RotAngConvert(RotAngConvert(rRp2t, 'zxy'), 'zxy')` 與 `rRp2t`

# %% [markdown] tags=["prompt", "ex-compare-i"]
# **✏️ 比較 (i)**:計算 `RotAngConvert(RotAngConvert(rRp2t, 'zxy'), 'zxy')`,與 `rRp2t` 逐幀比較(印出最大的差),
# 並用 `assert` 寫下你預期的結果。兩者是否一致?為什麼?這裡該比較矩陣還是角度,為什麼?

# %%
# BEGIN SOLUTION
# starter: back = ...
back = RotAngConvert(RotAngConvert(rRp2t, "zxy"), "zxy")
diff_i = np.nanmax(np.abs(back - rRp2t))  # nanmax: frames missing a marker are NaN in both
print(f"(i) max |rebuilt - rRp2t| over {rRp2t.shape[0]} frames: {diff_i:.1e}")
assert diff_i < 1e-12
# END SOLUTION

# %% [markdown] tags=["solution"]
# **一致**,差在捨入誤差等級:矩陣 → 角度 → 矩陣回到原矩陣。比較的是矩陣,因為矩陣是唯一的,角度不是
# (同一個矩陣有兩組尤拉角,萬向鎖時更有無限多組):只要 `Rot2Ang` 給出的角度能重建矩陣,無論它選哪一組解,這個比較都成立。

# %% [markdown]
# ### (ii) `rRp2t` 的 `zxy` 角度與 `rRt2p` 的 `yxz` 角度

# %% [markdown] tags=["prompt", "ex-compare-ii"]
# **✏️ 比較 (ii)**:$rR_{t2p} = rR_{p2t}^{T}$(大腿看骨盆)。計算 `RotAngConvert(rRp2t, 'zxy')` 與 `RotAngConvert(rRt2p, 'yxz')`,
# **先把兩者排成相同旋轉軸的欄位**(z, x, y)再比較,印出最大的差並 `assert` 你找到的關係。三個旋轉角是否一致?
# 若不一致,兩者之間是什麼關係?從 $\big(R_z(a) R_x(b) R_y(c)\big)^{T}$ 推導說明為什麼。

# %% [markdown] tags=["hint"]
# 比較角度的差時先折回 $(-180^\circ, 180^\circ]$(`lib.given.rotation_tools.wrap180`,本筆記本已匯入):$179.9^\circ$ 與 $-179.9^\circ$ 只差 $0.2^\circ$,
# 直接相減卻是 $359.8^\circ$。

# %%
rRt2p = np.transpose(rRp2t, (0, 2, 1))
# BEGIN SOLUTION
angles_p2t = RotAngConvert(rRp2t, "zxy")  # columns: z, x, y
angles_t2p = RotAngConvert(rRt2p, "yxz")  # columns: y, x, z
by_axis = angles_t2p[:, ::-1]  # reorder to z, x, y
diff_ii = np.nanmax(np.abs(wrap180(by_axis + angles_p2t)))
print(f"(ii) max |yxz angles of rRt2p (by axis) + zxy angles of rRp2t|: {diff_ii:.1e} deg")
assert diff_ii < 1e-9
# END SOLUTION

# %% [markdown] tags=["solution"]
# 若 $rR_{p2t} = R_z(a) R_x(b) R_y(c)$,則
#
# $$ rR_{t2p} = \big(R_z(a) R_x(b) R_y(c)\big)^{T} = R_y(-c)\, R_x(-b)\, R_z(-a), $$
#
# 正是 `yxz` 順序、角度 $(-c, -b, -a)$。所以把 `yxz` 的三個角**依旋轉軸排好**(倒過來變成 z, x, y)之後,應該恰好是 `zxy` 角度的**負值**:
# 反過來看同一個關節(大腿看骨盆),每個軸的旋轉方向相反,順序也相反。上面的差在捨入誤差等級。
# (兩組角度都是解 1 時才會逐幀成立:$(-c, -b, -a)$ 的 $|{-b}| \le 90^\circ$ 仍是 `yxz` 的解 1。)

# %% [markdown] tags=["prompt", "ex-convfix", "in-lib"]
# **✏️ 習題 2.4 `RotAngConvFix`**:在 `lib/rotations.py` 完成 `RotAngConvFix(Input, sequence)`:和 `RotAngConvert` 一樣自動判斷
# 輸入,但角度是**固定角**:`'abc'` 的 $(u_1, u_2, u_3)$ 代表 $R = R_c(u_3)\,R_b(u_2)\,R_a(u_1)$(每次都繞全局的固定軸)。
# 可以借用 `Rot2Ang` 與 `Ang2Rot`,但要注意旋轉軸的次序與欄位的排列(notebook 01 §2)。下一格是公開檢查。

# %%
check("RotAngConvFix")

# %% [markdown]
# ### (iii) `RotAngConvert(rRg2t, 'zxy')` 與 `RotAngConvFix(rRg2t, 'yxz')`

# %% [markdown] tags=["prompt", "ex-compare-iii"]
# **✏️ 比較 (iii)**:以右大腿在全局座標的方向 $rR_{g2t}$(下一格的 `rRg2t`)計算 `RotAngConvert(rRg2t, 'zxy')`(尤拉角)與
# `RotAngConvFix(rRg2t, 'yxz')`(固定角),排成相同旋轉軸的欄位後比較,印出最大的差並 `assert`。三個旋轉角是否一致?為什麼?
# 用兩者各自代表的矩陣乘積說明。

# %%
rRg2t = frames["R"]["thigh"][0]
# BEGIN SOLUTION
euler_zxy = RotAngConvert(rRg2t, "zxy")  # columns: z, x, y
fixed_yxz = RotAngConvFix(rRg2t, "yxz")  # columns: y, x, z
diff_iii = np.nanmax(np.abs(wrap180(fixed_yxz[:, ::-1] - euler_zxy)))
print(f"(iii) max |fixed yxz (by axis) - Euler zxy| of rRg2t: {diff_iii:.1e} deg")
assert diff_iii < 1e-9
# END SOLUTION

# %% [markdown] tags=["solution"]
# 尤拉角 `zxy`:$R = R_z(t_1) R_x(t_2) R_y(t_3)$;固定角 `yxz`(先繞固定的 y,再 x,再 z):$R = R_z(u_3) R_x(u_2) R_y(u_1)$。
# 兩者是同一個乘積,所以**一致**:依旋轉軸排好後完全相同,$u_3 = t_1$(z)、$u_2 = t_2$(x)、$u_1 = t_3$(y);
# 上面的差在捨入誤差等級。

# %% [markdown]
# 比較角度時都用了 `wrap180`:$179.9^\circ$ 與 $-179.9^\circ$ 只差 $0.2^\circ$,直接相減卻是 $359.8^\circ$。
#
# ## 5. 步態事件與步態週期
#
# 力板的垂直分力 $F_z$ 在課程的資料中受力時為負(有的實驗室的檔案為正;`walk.plates` 的 `load` 一律以受力為正)。
# 依課程範本的規則,某塊力板上第一個垂直力超過 5% 體重的樣本就是著地 (foot strike);檔案沒有記錄體重時,用 20 N。
# 先看是哪一隻腳踩在哪一塊力板上:在力板受力的幀中,哪一隻腳的腳跟或腳尖標記點位於力板上方、而且貼近力板(高度 < 100 mm)?

# %%
contacts, rule = plate_contacts(walk)
print(f"a plate is loaded above {rule}")
for c in contacts:
    shares = ", ".join(f"{s}HEE or {s}TOE on it in {c.share[s]:.0%} of them" for s in c.share)
    print(f"plate {c.plate}: loaded in frames {c.first}-{c.last}; " + (shares or "the file gives no plate corners")
          + f": {SIDE_NAMES[c.side] + ' foot' if c.side else 'no foot told apart'}")
if not contacts:
    print(f"{walk.name}: " + ("no plate is ever loaded" if walk.plates else "no force plates")
          + ": the coordinate rule below finds the strikes")
if params.is_course_trial:
    assert [(c.plate, c.side) for c in contacts] == [(2, "L"), (1, "R")]  # the course trial's plates
plate_of = {}
for c in contacts:
    if c.side:
        plate_of.setdefault(c.side, c)  # each foot's first plate
centre = sum(walk.markers[m] for m in ("RASI", "LASI", "RPSI", "LPSI")) / 4
heading = np.nanmean(np.diff(centre, axis=0), axis=0)
axis = int(np.argmax(np.abs(heading[:2])))
direction = ("-" if heading[axis] < 0 else "+") + "xy"[axis]
print(f"the pelvis moves along {direction} of the lab")

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
if plate_of:
    order = sorted(plate_of.items(), key=lambda item: item[1].first)
    feet = listing(f"{SIDE_ZH[side]}腳踩第 {c.plate} 塊" for side, c in order)
    said = (f"**{feet}力板**" + ("(資料說明檔 `data/README.md` 與課程共享資料的說明都這樣記載)" if params.is_course_trial else "")
            + f"。受試者朝 ${direction[0]}{direction[1]}$ 方向行走,先經過第 {order[0][1].plate} 塊。")
elif contacts:
    said = "**這份資料的力板分不出是哪一隻腳踩的**(檔案沒有力板的角落座標,或兩腳都在上面):著地只用座標法找。"
else:
    said = "**這份資料沒有可用的力板**:著地只用座標法找。"
say(said + f"受試者朝 ${direction[0]}{direction[1]}$ 方向行走。" * (not plate_of))

# %% [markdown]
# 力板只記錄踩在它上面的那幾次著地,一個完整的步態週期卻需要同一隻腳的兩次著地,所以用不需要力板的座標法
# (Zeni et al., 2008):腳跟在骨盆正前方最遠的那一幀就是著地。它在力板上的著地也找得到,可以互相驗證:

# %%
strikes = {side: foot_strikes(walk.markers, side) for side in "LR"}
plate_strike = {side: c.first for side, c in plate_of.items()}
lead = {}  # frames by which the coordinate rule's strike comes before the plate's (negative: after)
for side in "LR":
    near = [k for k in strikes[side] if side in plate_strike and abs(plate_strike[side] - k) <= walk.point_rate / 10]
    if near:  # the strike the plate recorded, as the coordinate rule finds it (within 0.1 s)
        lead[side] = int(plate_strike[side] - near[0])
    print(f"{side} foot strikes (heel farthest ahead of the pelvis): frames {strikes[side].tolist()}; "
          f"force plate: frame {plate_strike.get(side, '-')}"
          + (f"; the coordinate rule is {abs(lead[side])} frames ({1000 * abs(lead[side]) / walk.point_rate:.0f} ms) "
             f"{'before' if lead[side] >= 0 else 'after'} it" if side in lead else ""))
if params.is_course_trial:
    assert all(0 <= d <= 5 for d in lead.values()) and len(lead) == 2  # the coordinate rule leads the plate
cycle_side, start, end = first_cycle(walk.markers)  # the left cycle (the course trial's), else the right
percent = cycle_percent(walk.n_frames, start, end)
first_strike = {side: int(next(k for k in strikes[side] if start <= k < end)) for side in "LR"}  # in the cycle
other = "R" if cycle_side == "L" else "L"
print(f"{SIDE_NAMES[cycle_side]} gait cycle: frames {start} -> {end} ({(end - start) / walk.point_rate:.2f} s); "
      f"{SIDE_NAMES[other]} strike at {percent[first_strike[other]]:.1f}% of it; "
      f"the trial's {walk.n_frames} frames are {walk.n_frames / (end - start):.2f} cycles")

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
if lead:
    low, high = min(lead.values()), max(lead.values())
    early = "早" if low >= 0 else ("晚" if high <= 0 else "早或晚")
    gap = sorted({abs(low), abs(high)})
    frames_said = f"{gap[0]} 幀" if len(gap) == 1 else f"{gap[0]}–{gap[1]} 幀"
    said = (f"這份資料中座標法比力板{early} {frames_said}(每幀 {1000 / walk.point_rate:.1f} ms)," + (
        "比 Zeni et al. (2008) 報告的差距(多半在兩幀之內,沒有固定的先後)大一些;" if gap[-1] > 2
        else "在 Zeni et al. (2008) 報告的差距(多半在兩幀之內,沒有固定的先後)以內;"))
else:
    said = "這份資料沒有可以對照的力板著地;"
strike_at = percent[first_strike[other]]
say(said + "週期的兩端都用同一個方法,週期長度才不會有偏差。"
    f"完整的步態週期取{SIDE_ZH[cycle_side]}腳的第一個(索引 {start} 到 {end},即 C3D 的第 {start + 1} 到 {end + 1} 幀,"
    f"約 {(end - start) / walk.point_rate:.2f} 秒;這個檔案的 {walk.n_frames} 幀約是 {walk.n_frames / (end - start):.2f} 個週期),"
    f"所以兩側都畫在**{SIDE_ZH[cycle_side]}腳步態週期**的百分比上;{SIDE_ZH[other]}腳著地落在約 {strike_at:.0f}%"
    + (",接近正常的一半。" if abs(strike_at - 50) < 5 else "(正常的行走約在一半)。"))

# %% [markdown]
# 課程範本的 `readc3d` 與 `gait_cycle` 也在函式庫中(輸出格式依講義定義)。以另一位受試者(B,三塊力板,
# 依範本使用 58 kg)的 `walking_3fp.c3d` 示範:它依序踩第 3、2、1 塊力板,第 3 與第 1 塊是同一隻腳。

# %%
vicon_data, vicon_data_name, frame_rate, analog_rate = readc3d(course_file("walking_3fp.c3d"))
start_frame, end_frame = gait_cycle(58, vicon_data, frame_rate, analog_rate)
print(f"{len(vicon_data_name)} keys; marker RASI {vicon_data['RASI'].shape}, Fz1 {vicon_data['Fz1'].shape}; "
      f"frame_rate {frame_rate}, analog_rate {analog_rate}")
print(f"gait cycle (plates 3 -> 1): start_frame = {start_frame}, end_frame = {end_frame}")
assert (start_frame, end_frame) == (1, 110)

# %% [markdown]
# ### 看見作業一的座標系統
#
# 把受試者在某一幀畫出來:灰點是標記點,實線是左腿、虛線是右腿(淺灰),每個肢段畫出它的 x(朱紅)、y(藍綠)、z(藍)軸。
# 可以看到兩側的 z 軸都指向受試者的右方。

# %%
subject = SubjectView(walk.markers, walk.point_rate, cycle=(start, end), plates=walk.plate_corners)
subject.update(first_strike[other])
show(subject.fig, subject.alt_text)

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
say(f"這一幀是{SIDE_ZH[other]}腳著地(索引 {first_strike[other]},{SIDE_ZH[cycle_side]}腳週期的約 {strike_at:.0f}%)。")

# %% [markdown]
# **自己動手**(在 JupyterLab 執行):拖動時間滑桿,或按播放鍵。

# %% tags=["nbval-ignore-output"]
subject_explorer(subject, frame=first_strike[other])

# %% [markdown]
# 不需要 kernel 的版本:步態週期內每 6 幀一張。

# %%
subject_player(subject, range(start, end + 1, 6))

# %% [markdown]
# ## 6. 臨床角度圖
#
# ZXY 角度的正負號由右手定則決定。因為兩側的 x(朝前)與 y(朝上)方向相同,左側繞 x 的正角其實是**外展**、繞 y 的正角是**外旋**;
# 膝關節屈曲則是繞 z 的**負**角。`clinical_angles` 把它們換成臨床慣例(兩側相同):屈曲、內收、內旋為正(踝:背屈、內翻、內旋為正)。
# 左側是藍色實線、右側是橘色虛線,每條曲線的末端標著 L 或 R;垂直線是步態事件(顏色與線型同一側:著地為實線、離開力板為虛線),
# 事件的名稱寫在第一列的上方。

# %%
clinical = {(side, joint): clinical_angles(RotAngConvert(joint_R[side][joint], "zxy"), joint, side)
            for side in "LR" for joint in JOINTS}
off_plate = {side: c.last for side, c in plate_of.items()}
events = {f"{side} strike": (percent[first_strike[side]], "-") for side in "LR"}
events |= {f"{side} off plate": (percent[frame], "--") for side, frame in off_plate.items()}
fig = plot_gait_angles(percent, clinical, events,
                       title=f"{walk.name}: joint angles over the {SIDE_NAMES[cycle_side]} gait cycle")
show(fig)

in_cycle = (percent >= 0) & (percent <= 100)
peak, loading = {}, {}
for side in "LR":
    knee = np.where(in_cycle, clinical[side, "knee"][:, 0], np.nan)
    k = int(np.nanargmax(knee))
    peak[side] = (knee[k], percent[k])
    after = [j for j in range(first_strike[side] + 1, walk.n_frames - 1)  # a local flexion peak within 25% of the strike
             if in_cycle[j] and percent[j] - percent[first_strike[side]] <= 25 and knee[j - 1] < knee[j] >= knee[j + 1]]
    if after:
        loading[side] = percent[after[0]] - percent[first_strike[side]]
    print(f"{side} peak knee flexion {knee[k]:.1f} deg at {percent[k]:.0f}% of the {SIDE_NAMES[cycle_side]} cycle; "
          + (f"loading-response flexion peak {loading[side]:.0f}% after its strike" if side in loading
             else "no loading-response flexion peak within 25% of its strike"))
hip_k = int(np.nanargmin(np.where(in_cycle, clinical[cycle_side, "hip"][:, 0], np.nan)))
ankle_k = int(np.nanargmin(np.where(in_cycle, clinical[cycle_side, "ankle"][:, 0], np.nan)))
print(f"{cycle_side} hip: largest extension at {percent[hip_k]:.0f}%; {cycle_side} ankle: largest plantarflexion at "
      f"{percent[ankle_k]:.0f}% of the cycle")

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
def span(values) -> str:
    """``59–68`` (rounded), or one number when they round alike."""
    values = list(values)
    low, high = round(min(values)), round(max(values))
    return f"{low}" if low == high else f"{low}–{high}"


say(("曲線形狀符合典型的平地步態:" if params.is_course_trial else "和典型的平地步態對照:")
    + (f"每一側在著地後約 {span(loading.values())}% 有一個小的承重屈膝 "
       "(loading response);" if len(loading) == 2 else "承重屈膝 (loading response) 不是兩側都看得到;")
    + f"擺盪期 (swing) 膝屈曲到約 {span(v[0] for v in peak.values())}°(上一格印出:"
    + "、".join(f"{SIDE_ZH[s]}膝 {peak[s][0]:.0f}° 在 {peak[s][1]:.0f}%" for s in "LR") + ");"
    + f"{SIDE_ZH[cycle_side]}髖在 {percent[hip_k]:.0f}% 伸展到最大(正常是站立期末、對側腳著地之後),"
    f"{SIDE_ZH[cycle_side]}踝在 {percent[ankle_k]:.0f}% 蹠屈最多(正常是推蹬 push-off 時)。")

# %% [markdown]
# 曲線整體有**偏移**:例如靜態站立時的髖屈曲、踝蹠屈並不是 0°(習題三量出它們)——標記點黏貼位置與個人的骨骼形狀
# 讓「解剖中立姿勢」不等於「座標系統對齊」。習題三用靜態校正資料把這個初始角度扣掉。
#
# ## 小結
#
# * 肢段座標系統以一個正負號處理左右差異;所有幀皆為正交、右手系。
# * 先確認資料:哪隻腳踩在哪塊力板上、檔案有幾個週期;以座標法找到完整的步態週期(第 5 節)。
# * 講義的三個比較 (i)–(iii):各用一個計算回答了「是否一致?為什麼?」(習題 2.3、2.4)。
# * 臨床解讀需要注意左右兩側的正負號,以及膝屈曲在此座標系下為負角。
