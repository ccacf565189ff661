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
# # 你的實驗室的資料:Plug-in Gait 的角度與課程的 ZXY
#
# 多數步態實驗室用 Vicon 的 **Plug-in Gait (PiG)**(Davis et al., 1991;Kadaba et al., 1990),或它開放原始碼的後繼者
# **Conventional Gait Model**(CGM,pyCGM2,Leboeuf et al., 2019)。處理過的 C3D 檔裡除了標記點,還存著**模型自己的**
# 肢段座標軸與關節角度——一個不是這本工作簿寫的參考;同一個檔案也常存著好幾個模型的輸出(PiG 的,與 CGM 2.4 加了字尾的
# `LHipAngles_CGM_2.4`)。這本筆記本讀 `course.toml` 的 `[trial] lab` 指定的檔案(預設:`[trial]` 的試驗有模型輸出就用它,
# 否則用另一個實驗室的 PiG 步行資料 `pig_sub_labels.c3d`,C3D.org 的範例檔,見 `data/README.md`),回答:
#
# **你將學到**
#
# 1. 課程的 ZXY 就是臨床標準的 Cardan 順序:用檔案**自己的**肢段軸與你的 `Rot2Ang`,重現 PiG 的髖、膝角度,差距在檔案的解析度以內;
# 2. 用工作簿**自己的**座標系統(你的 `Coord*`)從 PiG 的標記點算出的角度差多少、為什麼(關節中心、膝的軸、小腿的扭轉、足部的參考);
# 3. 踝關節的慣例為什麼不同,以及只有一顆前足標記點時,工作簿的踝「內翻」量到的是什麼;
# 4. 怎麼把整本工作簿用在你的實驗室的資料上:標記點組檔案 (marker set)、參數、`python -m lib.labdata compare`。
#
# 這是閱讀材料,不計分。它用到你的 `RotFormula`、`Rot2Ang`、`Coord*` 與 `joint_rotations`:在學生版裡,完成它們之後這本筆記本才會從頭跑到尾。

# %% tags=["hide-input"]
# %load_ext autoreload
# %autoreload 2
import numpy as np
import sympy as sp

from lib.given import labdata, markersets
from lib.given.anatomy import JOINTS, SIDES
from lib.given.events import cycle_percent, first_cycle
from lib.given.limbs import segment_rotations
from lib.given.mocap import DATA_DIR, load_trial
from lib.given.plots import SIDE_NAMES, plot_angle_sets, plot_differences, show
from lib.given.prose import SIDE_ZH, listing, say
from lib.given.trials import LAB_SAMPLE, lab_parameters
from lib.rotations import RotFormula

# %% [markdown]
# **參數**:要看的檔案與它的標記點組,來自 `course.toml` 的 `[trial]`:`lab`(`auto`:`dynamic` 的試驗有模型的關節角度就用它,
# 否則用 `data/` 裡的 PiG 範例)與 `lab_markerset`(`plugin-gait`、`course`、你自己的 `.toml` 檔,或 `auto`)。
# 環境變數 `HMA_LAB_FILE`、`HMA_LAB_MARKERSET` 可以暫時覆寫它們。只對範例檔成立的 `assert` 只在 `sample` 為真時執行。

# %% tags=["parameters"]
lab = lab_parameters()  # course.toml [trial] lab, lab_markerset; HMA_LAB_FILE, HMA_LAB_MARKERSET override them
sample = lab.dynamic == DATA_DIR / LAB_SAMPLE[0]  # the Plug-in Gait sample of data/
print(f"trial {lab.dynamic.name}, marker set {lab.markerset} ("
      + ("the Plug-in Gait sample of data/" if sample else "not the course's sample: its own asserts skipped") + ")")

# %% [markdown]
# ## 1. 檔案裡有什麼
#
# `load_trial(path, markerset)` 讀進檔案、去掉受試者的字首(`Matt:LASI` → `LASI`),再依標記點組的檔案
# (`lib/given/markersets/plugin_gait.toml`)建出工作簿的 24 個標記點(`trial.markers`);檔案原有的每一個點都在 `trial.points`。
# PiG 把模型的輸出也存成「點」:每個肢段一個原點 `O` 與三個軸上的點——前 `A`、左方 `L`(兩側都指向受試者的左方:左腿的外側、右腿的內側)、近端 `P`(骨盆 `PEL`、股骨 `LFE`/`RFE`、
# 脛骨 `LTI`/`RTI`、足 `LFO`/`RFO`),以及關節角度 `LHipAngles` … `RAnkleAngles`(三個分量:屈曲、內收、旋轉)。

# %%
trial = load_trial(lab.dynamic, lab.markerset)
mset = markersets.load(trial.markerset)
points = trial.points
models = labdata.model_outputs(points, mset)  # suffix -> {joint: output name}: every model the file holds
report = labdata.compare(lab.dynamic, trial.markerset)  # the command's report: its table closes the notebook
scale = report["resolution"]  # the step of an integer file; None for a float one
complete = np.all([np.isfinite(m).all(axis=1) for m in trial.markers.values()], axis=0)
print(f"{trial.name}: subject prefix {trial.subject!r}, {trial.n_frames} frames at {trial.point_rate:g} Hz, "
      f"{len(points)} points; " + (f"stored as integers with a step of {scale:.4f}" if scale else "stored as floats"))
own_axes = {}  # suffix -> True when the file holds that model's own segment axes
for suffix, names in models.items():
    own_axes[suffix] = all(n in points for side in SIDES for n in labdata.axis_points(mset, side, suffix))
    print(f"model {labdata.model_name(suffix)}: " + ", ".join(f"{k} <- {v}" for k, v in names.items())
          + ("; its own segment axes" if own_axes[suffix] else "; no segment axes of its own"))
print(f"{complete.sum()} of {trial.n_frames} frames have all 24 landmarks")

# PiG's bones: the femur's origin is the knee centre, its proximal point the hip centre (PELO midway between the hips)
if all(n in points for n in ("LFEP", "LFEO", "LFEA", "RFEP", "PELO")):
    femur = np.linalg.norm(points["LFEP"] - points["LFEO"], axis=1)
    anterior = np.linalg.norm(points["LFEA"] - points["LFEO"], axis=1)
    midway = np.linalg.norm(points["PELO"] - (points["LFEP"] + points["RFEP"]) / 2, axis=1)
    print(f"|LFEP - LFEO| = {np.nanmin(femur):.0f} to {np.nanmax(femur):.0f} mm; |LFEA - LFEO| equals it to "
          f"{np.nanmax(np.abs(anterior - femur)):.2f} mm; PELO is within {np.nanmax(midway):.2f} mm of the two FEPs' midpoint")
    if sample:
        assert np.nanmax(np.abs(anterior - femur)) < 0.5 and np.nanmax(midway) < 0.2

# %% [markdown]
# 軸上的點畫在與原點相距「股骨長度」之處(每一幀的 $|LFEP - LFEO|$,它隨膝關節中心的估計在幀與幀之間變動),
# 而骨盆的原點 `PELO` 正好在兩個 `FEP` 的中點:PiG 的股骨原點是**膝關節中心**,近端點是**髖關節中心**;脛骨的原點是**踝關節中心**。下一節與第 3 節都會用到這些模型的關節中心。
#
# ## 2. ZXY 就是 PiG 的 Cardan 順序
#
# PiG 的肢段軸:$X$ 朝前、$Y$ 朝**左**(兩側都是)、$Z$ 朝近端。它的髖、膝角度是 Cardan 順序 $YXZ$:先繞近端肢段的 $Y$
# (屈曲/伸展),再繞浮動的 $X$(內收/外展),最後繞遠端肢段的 $Z$(旋轉)。工作簿的軸是 $x$ 朝前、$y$ 朝上、$z$ 朝右,
# 也就是 $(X,\ Z,\ -Y)$。把 PiG 的軸重新命名的矩陣
#
# $$ M = \begin{bmatrix} \mathbf e_X & \mathbf e_Z & -\mathbf e_Y \end{bmatrix}
#      = \begin{bmatrix} 1 & 0 & 0 \\ 0 & 0 & -1 \\ 0 & 1 & 0 \end{bmatrix}, \qquad \det M = 1 $$
#
# 是一個旋轉,所以同一個關節矩陣在工作簿的軸上是 $M^{T} R\, M$;繞 $Y$ 轉 $a$ 就是繞 $-z$ 轉 $a$:
#
# $$ M^{T}\, R_Y(a)\, R_X(b)\, R_Z(c)\, M = R_z(-a)\, R_x(b)\, R_y(c). $$
#
# PiG 的 $YXZ$ 就是課程的 $ZXY$,只差第一個角的正負號——而課程的 `clinical_angles` 本來就把 ZXY 換成臨床的正負號
# (屈曲、內收、內旋為正)。下一格用你的 `RotFormula` 驗證這個式子。

# %%
a, b, c = sp.symbols("a b c")
M = sp.Matrix([[1, 0, 0], [0, 0, -1], [0, 1, 0]])  # columns: the workbook's x, y, z in PiG's X, Y, Z
pig_yxz = RotFormula("yxz").subs({"t1": a, "t2": b, "t3": c}, simultaneous=True)
course_zxy = RotFormula("zxy").subs({"t1": -a, "t2": b, "t3": c}, simultaneous=True)
assert M.det() == 1 and sp.simplify(M.T * pig_yxz * M - course_zxy) == sp.zeros(3, 3)
print("M^T Ry(a) Rx(b) Rz(c) M == Rz(-a) Rx(b) Ry(c): PiG's YXZ is the course's ZXY")

# %% [markdown]
# 現在用資料驗證:由檔案自己的肢段軸建出工作簿的 $R_{g2x}$(`labdata.model_frames`:欄位依標記點組檔案的 `[model.frames]`
# 重新命名,再取最接近的旋轉矩陣,因為檔案的點被捨入過),用你的 `joint_rotations` 得到關節矩陣、你的 `Rot2Ang` 以 `'zxy'` 分解、
# `clinical_angles` 換成臨床正負號,再與檔案裡 PiG 的角度逐幀相減。

# %%
frames = np.arange(trial.n_frames)
first = next(iter(models))  # the model the figures and the next sections look at (no suffix first)
model = {key: points[name] for key, name in models[first].items()}
ours_axes, axis_rows = {}, {}  # suffix -> joint -> angles from that model's axes; rows of the table
print("workbook (from the model's axes) - model, RMS / largest |difference| in deg: flexion, adduction, rotation")
for suffix, names in models.items():
    axes_of = suffix if own_axes[suffix] else ""
    try:
        angles = {side: labdata.workbook_angles(labdata.model_frames(points, mset, side, axes_of), side) for side in SIDES}
    except ValueError as exc:
        print(f"  model {labdata.model_name(suffix)}: {exc}")
        continue
    ours_axes[suffix] = {f"{side}{joint.capitalize()}": angles[side][joint] for side in SIDES for joint in JOINTS}
    for key, name in names.items():
        row = axis_rows[name] = labdata.difference(ours_axes[suffix][key], points[name])
        print(f"  {name:<20} {row['frames']} frames: RMS {np.round(row['rms_deg'], 3).tolist()}, "
              f"largest {np.round(row['max_deg'], 3).tolist()}"
              + ("" if own_axes[suffix] else " (on the unsuffixed axes: the file holds none of this model's)"))
        if own_axes[suffix] and not key.endswith("Ankle"):  # the claim: hip and knee within the file's resolution
            assert max(row["rms_deg"]) <= max(0.1, scale or 0) and max(row["max_deg"]) <= max(0.2, 2 * (scale or 0))
hip_knee = [k for k in model if not k.endswith("Ankle")]

# %% tags=["illustration"]
for suffix in ours_axes:
    if own_axes[suffix]:
        names = models[suffix]
        show(plot_differences(frames, {names[k]: ours_axes[suffix][k] - points[names[k]] for k in hip_knee if k in names},
                              step=scale, title=f"{trial.name} ({labdata.model_name(suffix)}): "
                                                "ZXY on the model's axes minus its angles"))

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
def zh_model(suffix):
    return f"`{suffix}`" if suffix else "沒有字尾的模型"


own = [zh_model(m) for m in ours_axes if own_axes[m]]
hk = [axis_rows[models[m][k]] for m in ours_axes if own_axes[m] for k in hip_knee if k in models[m]]
if not hk:
    say("這個檔案沒有模型自己的肢段軸:無法由模型的軸重現它的角度(`labdata compare` 說明缺了哪些點)。")
else:
    say(f"{listing(own)} 的髖、膝,三個角度的 RMS 差最多 ${max(max(r['rms_deg']) for r in hk):.2f}^\\circ$,"
        f"最大 ${max(max(r['max_deg']) for r in hk):.2f}^\\circ$,"
        + (f"與檔案的一階(${scale:.2f}^\\circ$,灰帶是半階)同等級。" if scale else "檔案存成浮點數,這就是剩下的捨入與正交化誤差。"))

# %% [markdown]
# 存成整數的檔案,數值被量化成一階一階的;Vicon 的 PiG 是**朝 0 截斷** (truncation),誤差在 0 到一階之間、平均半階,
# 差的正負號就跟著角度本身的正負號跳動(看內收與旋轉在角度變號的地方)。下一格量一量:扣掉朝 0 的半階,剩下的 RMS
# 應該就是均勻捨入誤差的 $\text{一階}/\sqrt{12}$。存成浮點數的檔案沒有這一階,下一格就只說一聲。

# %%
truncated = None
if scale:
    for key in hip_knee:
        d = ours_axes[first][key] - model[key]
        ok = np.isfinite(d).all(axis=1)
        agree = np.mean(np.sign(d[ok]) == np.sign(model[key][ok]))
        residual = d[ok] - np.sign(model[key][ok]) * scale / 2  # the stored value was truncated toward zero
        rms = np.sqrt(np.mean(residual ** 2, axis=0))
        truncated = (truncated if truncated is not None else True) and agree > 0.9
        print(f"{key}: the difference has the angle's sign in {agree:.0%} of the values; after half a step toward zero, "
              f"RMS {np.round(rms, 3).tolist()} deg (step / sqrt(12) = {scale / np.sqrt(12):.3f})")
        if sample:
            assert agree > 0.9 and rms.max() < 1.5 * scale / np.sqrt(12)
else:
    print(f"{trial.name} is stored as floats: no step to measure")

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
if truncated:
    say(f"這個檔案的值是朝 0 截斷的;扣掉半階後剩下的約 ${scale / np.sqrt(12):.3f}^\\circ$ 就是捨入本身,沒有任何隨屈曲變大的差:")
elif scale:
    say("這個檔案的值不是朝 0 截斷的(差的正負號沒有跟著角度走):它是四捨五入的,誤差在半階以內。")
else:
    say("浮點數的檔案沒有這一階:差就是模型的點與這裡的正交化之間的數值誤差。")

# %% [markdown]
# **課程的 ZXY(工作簿的軸、`clinical_angles` 的正負號)正是 PiG 的髖、膝角度的定義**(模型有自己的肢段軸時,每個模型都是)。
#
# ## 3. 工作簿自己的座標系統:從 PiG 的標記點
#
# PiG 的標記點沒有課程用到的大轉子、股骨內上髁、脛骨粗隆、腓骨頭、內踝與前足兩側。標記點組檔案寫出每一個怎麼由 PiG 自己的作法建構
# (`@` 是中間的點;`|` 是依序嘗試的替代;加權和如 `+2*@KJC -1*{S}KNE` 是把外側標記點對膝關節中心鏡射):
#
# * 髖關節中心:檔案裡模型的(pyCGM2 的 `LHJC`,或 PiG 股骨的近端點 `LFEP`),沒有時用 Harrington et al. (2007) 由骨盆標記點的迴歸;
#   它代替大轉子,當大腿的頂端;
# * 膝、踝關節中心:模型的(`LKJC`/`LFEO`、`LAJC`/`LTIO`);PiG 量這兩個中心用的是膝寬、踝寬與靜態時的 KAD(膝軸校正器),檔案不帶這些量測,
#   所以直接取模型存下的中心;
# * 內上髁、內踝:外側標記點 `KNE`、`ANK` 對關節中心鏡射;
# * 足:這份動態資料沒有記錄腳跟 (`HEE` 只在靜態時),用踝關節中心代替(PiG 自己的足部長軸也是踝關節中心 → `TOE`);
#   PiG 只有一顆前足標記點,前足兩側是 `TOE` 沿內外踝的方向各移半個踝寬。

# %%
print(mset.describe())
Rg2 = {side: segment_rotations(trial.markers, side) for side in SIDES}
from_markers = {side: labdata.workbook_angles(Rg2[side], side) for side in SIDES}
ours_markers = {f"{side}{joint.capitalize()}": from_markers[side][joint] for side in SIDES for joint in JOINTS}
print("\nworkbook (from the markers) - model, in deg: flexion, adduction, rotation")
marker_rows = {}  # output name -> difference
for suffix, names in models.items():
    for key, name in names.items():
        row = marker_rows[name] = labdata.difference(ours_markers[key], points[name])
        print(f"  {name:<20} RMS {np.round(row['rms_deg'], 2).tolist()}, mean {np.round(row['mean_deg'], 2).tolist()}")
rows = {key: marker_rows[name] for key, name in models[first].items()}  # the first model's, for the text below

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
cycle_side, start, end = first_cycle(trial.markers)
percent = cycle_percent(trial.n_frames, start, end)
in_cycle = (percent >= 0) & (percent <= 100)
knee_min = np.nanmin(np.where(in_cycle, model["RKnee"][:, 0], np.nan))
say(f"下圖是右膝在{SIDE_ZH[cycle_side]}腳步態週期上的三個角度:{zh_model(first)}的、工作簿用模型的軸、工作簿用標記點。"
    + (f"(這個檔案的膝在整個週期都屈曲 ${knee_min:.0f}^\\circ$ 以上;那是檔案裡模型自己的角度。"
       "這裡只比較兩種算法,不解讀這位受試者的步態。)" if knee_min > 30 else ""))

# %% tags=["illustration"]
sets = {f"model {labdata.model_name(first)} (the file's angles)": model["RKnee"],
        "workbook, the model's axes": ours_axes.get(first, {}).get("RKnee", np.full_like(model["RKnee"], np.nan)),
        "workbook, from the markers": ours_markers["RKnee"]}
show(plot_angle_sets(percent, sets, "knee", "R",
                     title=f"right knee of {trial.name}, {SIDE_NAMES[cycle_side]} gait cycle"))

# %% [markdown]
# 哪裡相同、哪裡不同,各有原因(下一格是這個檔案的數字):
#
# * **髖**:骨盆的平面(兩個 ASIS 與 `SACR`)就是 PiG 的;大腿以髖關節中心為頂端、以外側標記點與膝關節中心
#   的連線為內外軸,正是 PiG 股骨的平面——所以兩者應該相同。
# * **膝的旋轉**:工作簿的小腿以**內外踝**決定它的冠狀面;PiG 量膝關節用的脛骨,冠狀面對齊**膝的軸**(靜態時的 KAD)。
#   兩者相差的就是**脛骨扭轉** (tibial torsion):小腿從膝到踝的扭轉,每個人、每一側都不同,整個試驗中不變——
#   一個幾乎固定的角度(RMS 與平均值幾乎相等)。屈曲與內收的小差,來自同一個小腿平面的傾斜。
# * **踝:足部的參考不同。** PiG 只有一顆前足標記點,工作簿的足部內外軸只能取內外踝的方向,所以足部相對小腿的內翻/外翻
#   **不是量出來的**:下一格算出它只是內外踝連線的傾斜;PiG 的足部則由靜態試驗另外校正(見第 4 節)。

# %%
for key, row in rows.items():
    if key.endswith("Knee"):
        rotation_mean, rotation_rms = row["mean_deg"][2], row["rms_deg"][2]
        print(f"{key}: rotation differs by {rotation_mean:+.1f} deg on average, RMS {rotation_rms:.1f}; "
              f"flexion RMS {row['rms_deg'][0]:.1f}, adduction RMS {row['rms_deg'][1]:.1f} deg")
        if sample:
            assert abs(abs(rotation_mean) - rotation_rms) < 0.2 and rotation_rms > 2
    if key.endswith("Hip"):
        print(f"{key}: RMS {np.round(row['rms_deg'], 2).tolist()} deg")
        if sample:
            assert max(row["rms_deg"]) < 0.2

# the ankle's "inversion" with one forefoot marker: the foot's medio-lateral axis is the malleolar line, so the
# angle only says how far that line tilts out of the shank's transverse plane (alpha):
# inversion = asin(tan(alpha) * (y_shank . y_foot)), nearly alpha itself for a foot near neutral
tilt = {}
for side in SIDES:
    malleoli = trial.markers[f"{side}MMA"] - trial.markers[f"{side}LMA"]
    malleoli /= np.linalg.norm(malleoli, axis=1, keepdims=True)
    y_shank, y_foot = Rg2[side]["shank"][:, :, 1], Rg2[side]["foot"][:, :, 1]
    sin_alpha = np.einsum("ni,ni->n", malleoli, y_shank)
    predicted = np.degrees(np.arcsin(sin_alpha / np.sqrt(1 - sin_alpha ** 2) * np.einsum("ni,ni->n", y_shank, y_foot)))
    inversion = from_markers[side]["ankle"][:, 1]
    tilt[side] = (np.nanmean(np.degrees(np.arcsin(sin_alpha))), np.nanmean(inversion[in_cycle]),
                  np.nanstd(inversion[in_cycle]))
    print(f"{side} ankle: the malleolar line tilts {tilt[side][0]:+.1f} deg out of the shank's transverse plane; "
          f"the workbook's inversion {tilt[side][1]:+.1f} deg (SD {tilt[side][2]:.1f} over the cycle); "
          f"asin(tan(alpha) y_shank . y_foot) gives it to {np.nanmax(np.abs(predicted - inversion)):.1e} deg")
    assert np.nanmax(np.abs(predicted - inversion)) < 1e-6  # by construction, whatever the trial

# %% jupyter={"source_hidden": true} tags=["prose", "remove-input"]
hips = [max(rows[f"{s}Hip"]["rms_deg"]) for s in SIDES if f"{s}Hip" in rows]
torsion = {s: rows[f"{s}Knee"]["mean_deg"][2] for s in SIDES if f"{s}Knee" in rows}
parts = [f"{zh_model(first)}與工作簿的座標系統:"]
if hips:
    parts.append(f"髖的 RMS 差最多 ${max(hips):.2f}^\\circ$;")
if torsion:
    parts.append("膝的旋轉平均差 " + "、".join(f"{SIDE_ZH[s]} ${v:+.0f}^\\circ$" for s, v in torsion.items()) + "(脛骨扭轉);")
parts.append("踝的「內翻」:" + "、".join(
    f"{SIDE_ZH[s]}側內外踝連線傾斜 ${round(tilt[s][0], 1) + 0.0:+.1f}^\\circ$、內翻 ${round(tilt[s][1], 1) + 0.0:+.1f}^\\circ$"
    f"(週期內的標準差 ${tilt[s][2]:.1f}^\\circ$)" for s in SIDES)
    + "——整個週期幾乎不變,因為它量的是這條線的傾斜,不是足部的動作。")
say("".join(parts))

# %% [markdown]
# ## 4. 踝關節的慣例
#
# PiG 的足部座標:近端軸 $P$ 沿著足部(由腳尖指向後方),前方軸 $A$ 朝**上**(足背)。所以工作簿的足部 $x$(朝前)是 $-P$、$y$(朝上)是 $A$
# (標記點組檔案的 `[model.frames]` 寫著 `foot = ["-P", "A", "-L"]`);足部長軸垂直於小腿長軸時背屈為 $0^\circ$,兩邊相同。
# 但是即使用模型的軸,踝的角度也**不會**一致(第 2 節表中的 `LAnkle`、`RAnkle`):
#
# * PiG 的踝角度是在**經過脛骨扭轉的脛骨**與足部之間量的(第 3 節在膝量到的扭轉,在踝這裡要轉回來);扭轉角是受試者的量測值,不存在檔案裡;
# * PiG 的足部軸由靜態試驗校正(足部的偏移角),動態檔只帶結果。
#
# 下一格把兩件事並排:模型軸算出的踝旋轉差,與第 3 節在膝量到的脛骨扭轉(在 PiG 的範例檔上,正負號相同、大小相近)。

# %%
for side in SIDES:
    if f"{side}Ankle" not in model or first not in ours_axes:
        print(f"{SIDE_NAMES[side]}: the file has no ankle angles of model {labdata.model_name(first)}")
        continue
    ankle = labdata.difference(ours_axes[first][f"{side}Ankle"], model[f"{side}Ankle"])
    torsion = rows[f"{side}Knee"]["mean_deg"][2]
    print(f"{SIDE_NAMES[side]}: ankle rotation (model's axes - model) {ankle['mean_deg'][2]:+.1f} deg on average; "
          f"knee rotation offset (markers - model, the tibial torsion) {torsion:+.1f} deg")
    if sample:
        assert np.sign(ankle["mean_deg"][2]) == np.sign(torsion)

# %% [markdown]
# 所以比較踝關節時,先確認兩邊的脛骨與足部參考相同;只比較髖與膝時,工作簿與 PiG/CGM 的 ZXY 是同一個定義。
#
# ## 5. 把這本工作簿用在你的資料上
#
# * **比較**:`python -m lib.labdata compare 你的檔案.c3d`(加 `--json` 得到一個 JSON 物件,`--markerset` 指定標記點組)。
#   它自己找出受試者字首與檔案裡**每一個**模型的輸出(PiG 的名稱,與 CGM 加了字尾的 `LHipAngles_PyCGM1`、`LHipAngles_CGM_2.4`),
#   每個輸出以它自己的名稱印出 `from_axes`、`from_markers` 兩種比較(模型有自己的肢段軸 `PELO_CGM_2.4` … 時用它的),
#   並說明有哪些無法比較(例如檔案沒有模型的角度)。下一格是它在這份檔案上的輸出。
# * **筆記本 02–06**:資料是參數。改 `course.toml` 的 `[trial]`(`dynamic`、`static`、`markerset`;這本筆記本是 `lab`),
#   或在啟動 JupyterLab 前設定環境變數,例如 `HMA_TRIAL=pig_sub_labels.c3d HMA_STATIC= HMA_MARKERSET=plugin-gait make lab`;
#   沒有靜態試驗時,習題三用試驗裡最安靜的站立片段,沒有就不扣除。只對課程資料成立的 `assert` 會略過,其餘的都是對任何資料都成立的性質;
#   文字裡的數字都從結果寫出。
# * **你的標記點組**:複製 `lib/given/markersets/plugin_gait.toml`,改成你的實驗室的名稱(例如有 `LPSI`/`RPSI`、內側標記點 `LMED`),
#   用 `--markerset 你的檔案.toml` 或 `HMA_MARKERSET=你的檔案.toml`。缺少的標記點會一次列出,並說明是哪一個標記點組、哪個標記點需要它。
#
# **自己動手**:在你複製的檔案裡把小腿的 `SHA` 從 `{S}KNE` 換成脛骨的標記棒 `{S}TIB`,重跑第 3 節:膝旋轉的固定差變大還是變小?為什麼?

# %%
print(labdata.table(report))

# %% [markdown]
# ## 參考文獻
#
# * Davis RB, Õunpuu S, Tyburski D, Gage JR (1991). A gait analysis data collection and reduction technique. *Human Movement Science* 10:575–587.
# * Kadaba MP, Ramakrishnan HK, Wootten ME (1990). Measurement of lower extremity kinematics during level walking. *J Orthop Res* 8:383–392.
# * Harrington ME, Zavatsky AB, Lawson SEM, Yuan Z, Theologis TN (2007). Prediction of the hip joint centre in adults, children, and patients
#   with cerebral palsy based on magnetic resonance imaging. *J Biomech* 40:595–602.
# * Leboeuf F, Baker R, Barré A, Reay J, Jones R, Sangeux M (2019). The conventional gait model, an open-source implementation that reproduces
#   the past but prepares for the future. *Gait & Posture* 69:235–241.
# * Baker R (2013). *Measuring Walking: A Handbook of Clinical Gait Analysis*. Mac Keith Press.
# * Grood ES, Suntay WJ (1983). A joint coordinate system for the clinical description of three-dimensional motions. *J Biomech Eng* 105:136–144.
