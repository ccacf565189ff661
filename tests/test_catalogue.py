"""The check catalogue (lib/given/catalogue.py, tools/check_cases.py) and the self-check (lib/given/selfcheck.py)."""

from __future__ import annotations

import json
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import lib.joints as joints
import lib.rotations as rotations
import lib.segments as segments
from lib.given import catalogue, course, messages, selfcheck
from lib.given.rotation_tools import SEQUENCES
from lib.rotations import Ang2Rot
from tests.mistakes_more import MORE_OWN_MISTAKES
from tests.mistakes_own import OWN_MISTAKES
from tests.planted import MORE_MISTAKES, MORE_SAYS, PLANTED, SAYS

#: How the check lines name a difference and its units, in the edition's language (lib/given/messages)
DIFFERENCE = messages.t("judge.difference").split("{")[0].strip()  # "max difference", "最大差異"
UNITS = (messages.t("unit.mm"), messages.t("unit.deg"),
         messages.t("judge.difference_entries").rsplit("}", 1)[1].strip(" ()()"))  # "matrix entries"


def says_its_unit(why: str) -> bool:
    """Every difference a check line states is followed by its unit before the next clause."""
    return all(any(unit in re.split("[;;]", part)[0] for unit in UNITS) for part in why.split(DIFFERENCE)[1:])


ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))  # tools/ is a folder of scripts, not a package
import check_cases  # noqa: E402

MODULES = {"lib/rotations.py": rotations, "lib/segments.py": segments, "lib/joints.py": joints}
#: module name -> the module (the spec maps each function to one: lib.given.course.FUNCTIONS)
BY_NAME = {"lib.rotations": rotations, "lib.segments": segments, "lib.joints": joints}


@pytest.fixture(scope="module")
def built():
    return check_cases.build(hidden=False)


@pytest.fixture(scope="module")
def built_hidden():
    """Every check with its hidden calls (this installation's secret): built once, read by the tests here."""
    return check_cases.build(hidden=True)


def _same(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype.kind != b.dtype.kind:
        return False
    if a.dtype.kind in "fc":  # the stored data may come from another CPU's sin/cos kernels
        return bool(np.allclose(a, b, rtol=1e-9, atol=1e-12, equal_nan=True))
    return bool(np.array_equal(a, b))


def _flat(value, out, key=""):
    """Every array and plain value of a call, by a path key."""
    if isinstance(value, dict):
        for k, v in value.items():
            _flat(v, out, f"{key}.{k}")
    elif isinstance(value, (list, tuple)):
        for k, v in enumerate(value):
            _flat(v, out, f"{key}[{k}]")
    else:
        out[key] = value
    return out


def _digest_parts(d):
    """A call's stored digests as plain values (the projections compared as floats)."""
    return None if d is None else {"tags": d.tags, "shapes": d.shapes, "seed": d.seed, "mask": d.mask,
                                   "proj": d.proj}


def test_the_stored_public_checks_are_what_check_cases_builds(built):
    stored = catalogue.load_checks()
    assert [c.id for c in stored] == [c.id for c in built] == list(course.CHECK_IDS)
    for s, b in zip(stored, built):
        assert (s.function, s.exercise, s.points, s.what) == (b.function, b.exercise, b.points, b.what)
        assert len(s.calls) == len(b.calls), s.id
        for k, (cs, cb) in enumerate(zip(s.calls, b.calls)):
            assert (cs.label, cs.judge, cs.output, cs.error_tag) == (cb.label, cb.judge, cb.output, cb.error_tag)
            fs = _flat([cs.args, cs.kwargs, cs.data, _digest_parts(cs.digests())], {})
            fb = _flat([cb.args, cb.kwargs, cb.data, _digest_parts(cb.digests())], {})
            assert fs.keys() == fb.keys(), (s.id, k)
            for key in fs:
                value_s, value_b = fs[key], fb[key]
                if isinstance(value_b, np.ndarray):
                    assert _same(value_s, value_b), f"{s.id} call {k} {key}: run 'make check-data' and commit"
                else:
                    assert value_s == value_b, (s.id, k, key)


def test_the_spec_points_and_exercises(built):
    ids = list(course.CHECK_IDS)
    assert len(ids) == len(set(ids))
    assert {c.function for c in course.CHECKS} == set(catalogue.FUNCTIONS)
    assert {c.exercise for c in course.CHECKS} == set(course.EXERCISES)
    assert set(check_cases.BUILDERS) == set(ids)  # every check has its builder, registered by id
    spec = course.current()
    for function, points in spec.points.items():  # a function's points are split over its graded checks
        graded = [c.id for c in course.CHECKS if c.function == function and not c.advisory]
        assert sum(spec.points_of(i) for i in graded) == pytest.approx(points), function
    assert all(spec.points_of(c.id) == 0 for c in course.CHECKS if c.id.endswith(("-gaps", "-branch")))
    assert sum(c.points for c in built) == pytest.approx(spec.graded_total)


def test_a_check_s_data_follows_its_id_not_its_position():
    """Seeds are hashes of the check id: moving or dropping a check changes no other check's data."""
    spec = course.current()
    assert spec.public_seed_of("rot2ang-12") == course.seed_of(f"public:{spec.public_seed}", "rot2ang-12")
    assert len({spec.public_seed_of(i) for i in course.CHECK_IDS}) == len(course.CHECK_IDS)
    assert course.seed_of("a" * 32, "rot2ang-12") != course.seed_of("b" * 32, "rot2ang-12")


def test_two_installations_grade_on_different_hidden_data(monkeypatch):
    # the one check looked at, built alone: a check's data follows its id, not the others (the test above)
    monkeypatch.setattr(check_cases.lib_course, "CHECKS", [c for c in course.CHECKS if c.id == "rot2ang-12"])
    one = {c.id: c for c in check_cases.build(hidden=True, secret="first-course-secret-0001")}
    two = {c.id: c for c in check_cases.build(hidden=True, secret="second-course-secret-002")}
    hidden_one = [c for c in one["rot2ang-12"].calls if c.hidden]
    hidden_two = [c for c in two["rot2ang-12"].calls if c.hidden]
    assert hidden_one and len(hidden_one) == len(hidden_two)
    assert not np.allclose(hidden_one[0].args[0], hidden_two[0].args[0])
    public_one = [c for c in one["rot2ang-12"].calls if not c.hidden]
    public_two = [c for c in two["rot2ang-12"].calls if not c.hidden]
    assert np.array_equal(public_one[0].args[0], public_two[0].args[0])  # the public part is the same


def test_course_toml_errors_name_the_key(tmp_path):
    bad = tmp_path / "course.toml"
    bad.write_text("[points]\nRot2ang = 4\n", encoding="utf-8")
    with pytest.raises(ValueError, match=r"names no handout function: Rot2ang"):
        course.load(bad)
    bad.write_text("[deadline]\ndue = 2026-12-31T23:59:00\n", encoding="utf-8")
    with pytest.raises(ValueError, match="time zone"):
        course.load(bad)
    bad.write_text("[limits]\nnotebook_seconds = -1\n", encoding="utf-8")
    with pytest.raises(ValueError, match="notebook_seconds must be a positive number"):
        course.load(bad)


def test_points_are_one_edit_in_course_toml(tmp_path):
    """Doubling Rot2Ang's points in course.toml: its checks and the total follow, nothing else changes."""
    text = course.COURSE_FILE.read_text(encoding="utf-8").replace("Rot2Ang = 4", "Rot2Ang = 8")
    edited = tmp_path / "course.toml"
    edited.write_text(text, encoding="utf-8")
    spec, before = course.load(edited), course.current()
    assert spec.graded_total == before.graded_total + 4
    assert spec.points_of("rot2ang-12") == pytest.approx(2 * before.points_of("rot2ang-12"), abs=1e-4)
    stored = catalogue.load_checks(spec=spec)
    assert sum(c.points for c in stored) == pytest.approx(spec.graded_total)


def test_late_policy():
    from datetime import datetime, timedelta

    late = course.LatePolicy(datetime.fromisoformat("2026-12-31T23:59:00+08:00"), 10, 10, 7)
    on_time = datetime.fromisoformat("2026-12-31T16:05:00+00:00")  # 00:05 in Taipei: within the grace
    assert late.late_by(on_time) is None and late.factor(None) == 1
    two_hours = late.late_by(datetime.fromisoformat("2027-01-01T02:09:00+08:00"))
    assert two_hours == timedelta(hours=2) and late.factor(two_hours) == pytest.approx(0.9)
    assert late.late_by(datetime.fromisoformat("2027-01-01T02:09:00+08:00"), extension_hours=24) is None
    assert late.factor(timedelta(days=8)) == 0
    with pytest.raises(ValueError, match="time zone"):
        late.late_by(datetime(2027, 1, 1))


def test_every_function_has_public_checks():
    by_function = selfcheck.public_checks()
    assert set(by_function) == set(catalogue.FUNCTIONS)


def test_the_reference_passes_every_public_and_hidden_check(built_hidden):
    for check in built_hidden:
        module = BY_NAME[catalogue.FUNCTIONS[check.function]]
        result = catalogue.run_check(check, getattr(module, check.function))
        assert result.passed, (check.id, result.why)


def test_hidden_parts_add_calls_with_other_inputs(built, built_hidden):
    hidden = {c.id: c for c in built_hidden}
    for check in built:
        extra = hidden[check.id].calls[len(check.calls):]
        assert extra, f"{check.id} has no hidden calls"  # the 0-point checks too: their data follow the secret
        assert all(c.label.startswith("hidden") for c in extra)


@pytest.mark.parametrize("tag, function, path, source", PLANTED, ids=[f"{p[0]}-{p[1]}" for p in PLANTED])
def test_a_planted_mistake_is_named(tag, function, path, source, monkeypatch):
    module = MODULES[path]
    namespace = dict(vars(module))
    exec(compile(source, path, "exec"), namespace)  # the wrapper, defined over the correct function
    monkeypatch.setattr(module, function, namespace[function])
    outcomes = selfcheck.run(function)
    failed = [o for o in outcomes if not o.passed]
    assert failed and tag in {o.tag for o in failed}, [(o.what, o.why, o.tag) for o in failed]
    assert all(f"[{o.tag}]" in o.hint for o in failed if o.tag)
    # the sentence is this mistake's, and true of it; every difference says its unit
    hints = {o.hint for o in failed if o.tag == tag}
    assert all(SAYS[tag, function] in h for h in hints), hints
    assert all(says_its_unit(o.why) for o in failed), [o.why for o in failed]


def test_every_planted_mistake_has_its_sentence():
    assert set(SAYS) == {(tag, function) for tag, function, _, _ in PLANTED}


def _patched(monkeypatch, module, name, func):
    monkeypatch.setattr(module, name, func)
    return {o.tag for o in selfcheck.run(name) if not o.passed}


def test_more_diagnoses(monkeypatch):
    import sympy as sp

    ok_formula, ok_a2r, ok_fix = rotations.RotFormula, rotations.Ang2Rot, rotations.RotAngConvFix
    theta_symbols = lambda seq: ok_formula(seq).subs(  # noqa: E731
        {sp.Symbol(f"t{k + 1}"): sp.Symbol(f"theta{k + 1}") for k in range(len(seq))}, simultaneous=True)
    assert "symbol-names" in _patched(monkeypatch, rotations, "RotFormula", theta_symbols)
    sign = lambda seq: ok_formula(seq).subs(sp.Symbol("t1"), -sp.Symbol("t1"))  # noqa: E731
    assert "elemental-sign-1" in _patched(monkeypatch, rotations, "RotFormula", sign)
    assert "transposed" in _patched(monkeypatch, rotations, "RotFormula", lambda seq: ok_formula(seq).T)
    monkeypatch.setattr(rotations, "RotFormula", ok_formula)
    # RotAngConvFix returning the Euler angles' matrices, and the Euler columns not reversed
    assert "fixed-vs-euler" in _patched(monkeypatch, rotations, "RotAngConvFix",
                                        lambda x, seq: rotations.RotAngConvert(x, seq))
    assert "columns-not-reversed" in _patched(monkeypatch, rotations, "RotAngConvFix",
                                              lambda x, seq: rotations.Rot2Ang(x, seq[::-1]) if np.ndim(x) == 3
                                              else ok_a2r(x, seq[::-1]))
    monkeypatch.setattr(rotations, "RotAngConvFix", ok_fix)
    ok_g2l, ok_pelvis = segments.CoordG2L, segments.CoordPelvis
    wrong_side = lambda R, V, P: np.einsum("...ij,...j->...i", R, np.asarray(P) - V)  # noqa: E731
    assert "transposed" in _patched(monkeypatch, segments, "CoordG2L", wrong_side)
    late = lambda R, V, P: np.einsum("...ji,...j->...i", R, P) - V  # noqa: E731
    assert "origin" in _patched(monkeypatch, segments, "CoordG2L", late)
    monkeypatch.setattr(segments, "CoordG2L", ok_g2l)

    def lasi_origin(P, side):
        R, V, local = ok_pelvis(P, side)
        return R, np.asarray(P["LASI"]), local

    assert "origin-only" in _patched(monkeypatch, segments, "CoordPelvis", lasi_origin)
    assert "transposed" in _patched(monkeypatch, segments, "CoordPelvis",
                                    lambda P, side: (np.swapaxes(ok_pelvis(P, side)[0], 1, 2),) + ok_pelvis(P, side)[1:])


def test_not_implemented_and_crashes(monkeypatch):
    def stub(*args, **kwargs):
        raise NotImplementedError("Rot2Ang is part of HW2")

    monkeypatch.setattr(rotations, "Rot2Ang", stub)
    outcomes = selfcheck.run("Rot2Ang")
    assert outcomes and all(o.tag == "not-implemented" and "NotImplementedError" in o.why for o in outcomes)
    monkeypatch.setattr(rotations, "Rot2Ang", lambda R, seq, **kwargs: 1 / 0)
    outcomes = selfcheck.run("Rot2Ang")
    assert all("ZeroDivisionError" in o.why and not o.passed for o in outcomes)
    monkeypatch.setattr(rotations, "Rot2Ang", lambda R, seq, **kwargs: "angles")
    assert all(messages.say("normalize.numeric", kind="str", dtype="<U6") in o.why for o in selfcheck.run("Rot2Ang"))


def test_check_prints_one_line_per_check_and_the_public_caveat(capsys, monkeypatch):
    selfcheck.check("JointAngOffset")
    out = capsys.readouterr().out.splitlines()
    assert out[0] == selfcheck.header("JointAngOffset", selfcheck.run("JointAngOffset"))
    assert messages.read("selfcheck.header", out[0]) == {"name": "JointAngOffset", "passed": "3", "total": "3"}
    assert [line.split()[0] for line in out[1:4]] == [messages.t("selfcheck.pass")] * 3
    assert DIFFERENCE in out[1] and out[4] == messages.t("selfcheck.function_passed") and "不代表滿分" in out[4]
    monkeypatch.setattr(rotations, "JointAngOffset", lambda Rs, Rd, method=1: Rd @ Rs.T if method == 1 else Rs.T @ Rd)
    selfcheck.check("JointAngOffset")
    out = capsys.readouterr().out
    assert f"  {messages.t('selfcheck.fail')}  Rc1 = Rs.T @ Rd" in out and "[offset-order]" in out and "不代表滿分" not in out
    for check in catalogue.load_checks():  # the expected answer is never printed: no number of it appears
        for call in check.calls:
            assert not any(str(v) in out for v in np.ravel(call.data.get("expected", []))[:3]
                           if isinstance(v, float) and abs(v) > 1e-3)
    with pytest.raises(ValueError, match="RotFormula.*'rot2ang'"):  # what it expects, what it got
        selfcheck.check("rot2ang")


def test_make_check_summary_line(capsys):
    assert selfcheck.main([]) == 0
    lines = capsys.readouterr().out.splitlines()
    total = sum(len(v) for v in selfcheck.public_checks().values())
    assert messages.say("selfcheck.summary", passed=total, total=total) in lines
    assert messages.read("selfcheck.summary", "\n".join(lines)) == {"passed": str(total), "total": str(total)}
    # the header check("RotFormula") prints too
    assert messages.read("selfcheck.header", lines[0]) == {"name": "RotFormula", "passed": "4", "total": "4"}


def test_angle_metric_is_the_rebuild_error_to_a_factor_of_two():
    """The ``angles`` judge measures angle differences as the matrix they rebuild: compare with Ang2Rot."""
    rng = np.random.default_rng(7)
    low, high = np.inf, 0.0
    for seq in SEQUENCES:
        base = 0.0 if seq[0] == seq[2] else 90.0
        delta = np.concatenate([[0.0], 10.0 ** -rng.uniform(0, 12, 200), rng.uniform(0, 80, 100)])
        R = Ang2Rot(np.column_stack([rng.uniform(-180, 180, delta.size), base - delta,
                                     rng.uniform(-180, 180, delta.size)]), seq)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            data = check_cases.angle_data(R, seq)
        for scale in (1e-9, 1e-6, 1e-3, 1.0, 10.0):  # degrees
            got = data["expected"] + rng.normal(size=(len(R), 3)) * scale
            metric = catalogue._angles_error(got, data)
            rebuild = np.abs(Ang2Rot(got, seq) - R).max(axis=(1, 2))
            keep = (rebuild > 1e-13) & (metric > 1e-13)
            ratio = metric[keep] / rebuild[keep]
            low, high = min(low, ratio.min()), max(high, ratio.max())
        # a valid answer with another lock convention (t3 = 0 below |cos t2| = 1e-7): passes, as its matrix does
        alt = data["expected"].copy()
        near = data["cond"] < 1e-7
        alt[near, 0] += data["lock_sign"][near] * alt[near, 2]
        alt[near, 2] = 0.0
        assert catalogue._angles_error(alt, data).max() <= catalogue.ATOL
        assert np.abs(Ang2Rot(alt, seq) - R).max() <= catalogue.ATOL
    assert 0.5 <= low and high <= 2.5, (low, high)


def test_check_data_holds_no_solution_code():
    """The public data are arrays and descriptions: no line of a solution body is in them."""
    from tests.test_student import split_lines

    text = catalogue.PUBLIC.with_suffix(".json").read_text(encoding="utf-8")
    meta = json.loads(text)
    assert {"atol", "mistakes", "checks"} == set(meta)
    for path in course.FILES:
        source = (ROOT / path).read_text(encoding="utf-8")
        module = MODULES[path]
        secret, elsewhere = split_lines(source, set(module.__exercises__) | set(module.__solution_only__))
        assert not [line for line in secret - elsewhere if line in text]


@pytest.mark.parametrize("tag, function, path, source", MORE_MISTAKES,
                         ids=[f"{p[0]}-{p[1]}-{k}" for k, p in enumerate(MORE_MISTAKES)])
def test_more_mistakes_are_named_or_their_first_frame_is(tag, function, path, source, monkeypatch):
    """Mistakes beyond the planted list: the tag only where a modelled mistake reproduces the result; otherwise
    the failure names the first failing frame; a sentence never points to instructor-only material."""
    module = MODULES[path]
    namespace = dict(vars(module))
    exec(compile(source, path, "exec"), namespace)
    monkeypatch.setattr(module, function, namespace[function])
    failed = [o for o in selfcheck.run(function) if not o.passed]
    assert failed, f"{function}: the mistake went unnoticed"
    tags = {o.tag for o in failed}
    if tag is None:
        assert tags == {None}, [(o.what, o.why, o.tag) for o in failed]
    else:
        assert tag in tags, [(o.what, o.why, o.tag) for o in failed]
        assert all(MORE_SAYS[tag] in o.hint for o in failed if o.tag == tag)
    for o in failed:
        if o.tag is None and DIFFERENCE in o.why:  # where the first wrong frame is, and how many are wrong
            assert messages.pattern("judge.first_frame", whole=False).search(o.why), o.why
        assert "§5" not in (o.hint or "")  # notebook 01 §5 is not in the student edition


def test_no_sentence_points_to_instructor_only_material():
    assert not [t for t, text in catalogue.TAGS.items() if "§5" in text]


def test_a_kept_nan_frame_is_not_called_a_nan_mistake(monkeypatch):
    """A joint mistake on the gap check (whose expected result has its NaN frame) is named as that mistake, not
    as a NaN frame left in: only NaN where the expected result has none is [nan-frames]."""
    import lib.joints as joints

    def missing_transpose(Rg2):
        return {j: np.asarray(Rg2[p]) @ np.asarray(Rg2[d]) for j, (p, d) in joints.JOINTS.items()}

    monkeypatch.setattr(joints, "joint_rotations", missing_transpose)
    failed = {o.id: o.tag for o in selfcheck.run("joint_rotations") if not o.passed}
    assert failed == {"joints-course": "missing-transpose", "joints-gaps": "missing-transpose"}, failed


def _replaced(monkeypatch, path, function, source):
    module = MODULES[path]
    namespace = dict(vars(module))
    exec(compile(source, path, "exec"), namespace)
    monkeypatch.setattr(module, function, namespace[function])


@pytest.mark.parametrize("true, checked, replaced, path, source", OWN_MISTAKES + MORE_OWN_MISTAKES,
                         ids=[f"{p[1]}-{k}" for k, p in enumerate(OWN_MISTAKES + MORE_OWN_MISTAKES)])
def test_mistakes_written_as_code_get_a_true_diagnosis_and_no_false_one(true, checked, replaced, path, source,
                                                                         monkeypatch):
    """Student-style code with one realistic mistake (tests/mistakes_own.py): a modelled mistake that the model
    reproduces is named, and nothing else is; a mistake outside the model gets no mistake's name (an observation,
    a fact about the result, may still be said)."""
    _replaced(monkeypatch, path, replaced, source)
    failed = [o for o in selfcheck.run(checked) if not o.passed]
    assert failed, f"{checked}: the mistake went unnoticed"
    given = {t for o in failed for t in o.tags if t not in catalogue.OBSERVED}
    assert given <= true, [(o.id, o.tags) for o in failed]
    if true:
        assert given & true, [(o.id, o.why, o.tags) for o in failed]
        assert all(o.reproduced for o in failed if set(o.tags) & true)  # the case it was reproduced on is named


def test_every_diagnosis_is_an_observation_or_a_modelled_mistake():
    """No tag the judges could give from a heuristic: each is a fact measured on the result (OBSERVED) or a
    mistake of the error model (tools/error_model.py), and every mistake of the model has its sentence."""
    import error_model

    modelled = {m for function in error_model.MODEL for flags in error_model.mistakes(function) for m in flags}
    simple = {m.split(":", 1)[1] if m.split(":", 1)[0] in error_model.MODEL else m for m in modelled}
    simple = {m for m in simple if not m.startswith("pair:")}
    assert simple <= set(catalogue.TAGS), sorted(simple - set(catalogue.TAGS))
    assert set(catalogue.TAGS) == simple | set(catalogue.OBSERVED), sorted(set(catalogue.TAGS) - simple)
    for function in error_model.MODEL:
        for flags in error_model.mistakes(function):
            assert catalogue.known_tag(error_model.tag_of(flags))
            assert catalogue.sentence(function, error_model.tag_of(flags))
    source = (ROOT / "lib" / "given" / "catalogue.py").read_text(encoding="utf-8")
    judges = source[source.index("def _judge_matrices"):source.index("JUDGES = {")]
    said = set(re.findall(r'Verdict\([^)]*?"([a-z-]+)"\)', judges)) | set(re.findall(r', "([a-z-]+)", unit=', judges))
    assert said <= set(catalogue.OBSERVED), said - set(catalogue.OBSERVED)


SAMPLED = ["Ang2Rot", "Rot2Ang", "RotAngConvert", "RotAngConvFix", "JointAngOffset", "joint_rotations",
           "static_joint_rotations", "largest_difference", "CoordPelvis", "CoordThigh", "CoordShank", "CoordFoot",
           "CoordG2L", "CoordL2G"]


@pytest.mark.parametrize("function", SAMPLED)
def test_each_modelled_mistake_as_the_function_is_diagnosed_as_itself(function, monkeypatch):
    """Every single mistake of the model, run as the student's function (the model's own rewrite, on every
    input), is diagnosed by the self-check as that mistake (or one that gives the same results everywhere):
    each sentence the self-check can say is proven by a reproduction, and the stored digests recognise it."""
    import error_model

    module = BY_NAME[catalogue.FUNCTIONS[function]]
    singles = [flags for flags in error_model.mistakes(function) if len(flags) == 1]
    missed = []
    for flags in singles:
        monkeypatch.setattr(module, function, error_model.rewrite(function, flags))
        failed = [o for o in selfcheck.run(function) if not o.passed]
        if not failed:
            continue  # the mistake changes nothing the public checks look at
        tags = {t for o in failed for t in o.tags}
        if error_model.tag_of(flags) not in tags:
            missed.append((flags, sorted(tags)[:4]))
    assert not missed, missed


def test_a_callee_that_passes_its_own_checks_is_not_blamed():
    """``Rot2Ang:column-order`` on RotAngConvFix describes the result in Rot2Ang's terms; where Rot2Ang passes all
    of its own checks the hint says the mistake is in RotAngConvFix, not in Rot2Ang."""
    from lib.given.catalogue import Outcome, note_upstream

    def failed(tags):
        return Outcome("convfix", "RotAngConvFix", "習題二", 1, "what", False, "max difference", tags[0], tags=tags,
                       reproduced="matrices")

    sound = "Rot2Ang 自己的檢查都通過了:錯在 RotAngConvFix 怎麼用它,不在 Rot2Ang 裡。"
    blamed = failed(["Rot2Ang:column-order"])
    note_upstream([blamed], {"Rot2Ang": 0, "Ang2Rot": 0})
    assert (blamed.tags, blamed.upstream, blamed.sound) == (["Rot2Ang:column-order"], {}, ("Rot2Ang", "Ang2Rot"))
    assert sound in blamed.hint and "Ang2Rot 自己" not in blamed.hint  # only the callee the diagnosis names
    fails = failed(["Rot2Ang:column-order"])
    note_upstream([fails], {"Rot2Ang": 2, "Ang2Rot": 0})
    assert fails.upstream == {"Rot2Ang": 2} and sound not in fails.hint and "先修好它" in fails.hint
