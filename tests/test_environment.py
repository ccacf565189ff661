"""The pip requirements and the conda environment list the same packages and versions."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONDA_NAMES = {"matplotlib-base": "matplotlib"}  # conda-forge's Qt-free build of matplotlib
SPEC = re.compile(r"^([A-Za-z0-9_.\-]+)\s*(==\s*[^\s;#]+)$")


def parse(lines) -> dict[str, str]:
    out = {}
    for line in lines:
        line = line.split("#", 1)[0].strip()
        if not line or line.startswith("-"):
            continue
        m = SPEC.match(line)
        assert m, f"not pinned with '==': {line!r}"
        out[CONDA_NAMES.get(m.group(1).lower(), m.group(1).lower())] = m.group(2).replace(" ", "")
    return out


def test_requirements_and_environment_agree():
    pip = parse((ROOT / "requirements.txt").read_text().splitlines())
    env = yaml.safe_load((ROOT / "environment.yml").read_text())
    assert env["channels"] == ["conda-forge"]
    conda_specs, pip_section = [], []
    for dep in env["dependencies"]:
        if isinstance(dep, dict):
            pip_section.extend(dep["pip"])
        elif not re.match(r"^(python|pip)\b", dep):
            conda_specs.append(dep)
    conda = parse(conda_specs + pip_section)
    assert conda == pip, f"only pip: {pip.keys() - conda.keys()}, only conda: {conda.keys() - pip.keys()}"
    assert "-e ." in pip_section


def test_design_card_packages_are_pinned():
    pip = parse((ROOT / "requirements.txt").read_text().splitlines())
    for name in ("numpy", "sympy", "ezc3d", "matplotlib", "ipywidgets", "nbval", "jupytext"):
        assert name in pip


def test_constraints_cover_requirements():
    pins = parse((ROOT / "requirements.txt").read_text().splitlines())
    pins |= parse((ROOT / "requirements-hub.txt").read_text().splitlines())  # the local class (tools/hub.py)
    lock = parse((ROOT / "constraints.txt").read_text().splitlines())
    norm = lambda name: name.replace("_", "-")  # noqa: E731
    lock = {norm(k): v for k, v in lock.items()}
    for name, spec in pins.items():
        assert lock.get(norm(name)) == spec, f"{name}: requirements {spec}, constraints {lock.get(norm(name))}"


def test_the_environment_imports_nbformat_without_compiling_grammars():
    """env.mk removes rfc3987-syntax (jsonschema's IRI grammars, 1.4 s in every process importing nbformat)."""
    import importlib.util
    import subprocess
    import sys

    assert importlib.util.find_spec("rfc3987_syntax") is None, "run make env: env.mk removes rfc3987-syntax"
    loaded = subprocess.run([sys.executable, "-c", "import sys, nbformat; print('lark' in sys.modules)"],
                            capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == "False"
