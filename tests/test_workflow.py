"""The course repository's publishing workflow calls the README's commands and publishes the book."""

from __future__ import annotations

import re
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def test_book_workflow_tests_builds_and_publishes():
    flow = yaml.safe_load((ROOT / ".github" / "workflows" / "book.yml").read_text(encoding="utf-8"))
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    two_commands = re.search(r"## The two commands\n\n```bash\n(.*?)```", readme, flags=re.S).group(1)
    commands = [line.split("#")[0].strip() for line in two_commands.splitlines() if line.strip()]
    assert commands == ["make book", "make test"]
    build = flow["jobs"]["build"]
    runs = [step.get("run", "").strip() for step in build["steps"]]
    uses = [step.get("uses", "") for step in build["steps"]]
    assert runs.index("make test") < runs.index("make book"), runs  # the book is published only when tests pass
    assert any(u.startswith("actions/checkout@") for u in uses)
    upload = next(s for s in build["steps"] if s.get("uses", "").startswith("actions/upload-pages-artifact@"))
    assert upload["with"]["path"] == "build/html"
    deploy = flow["jobs"]["deploy"]
    assert deploy["needs"] == "build"
    assert any(s.get("uses", "").startswith("actions/deploy-pages@") for s in deploy["steps"])
    assert flow["permissions"]["pages"] == "write" and flow["permissions"]["id-token"] == "write"
    assert "chromium" in runs[0] and "python3-venv" in runs[0]  # what .ci/run's machine has
