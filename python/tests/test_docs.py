"""docs/python.md's examples run as written (every ```python block, in order, one namespace,
from the repository root)."""

import os
import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs/python.md"


def test_the_tutorial_runs(capsys):
    pytest.importorskip("distributed")
    blocks = re.findall(r"^```python\n(.*?)^```", DOC.read_text(), flags=re.S | re.M)
    assert len(blocks) >= 8
    here = os.getcwd()
    os.chdir(DOC.parents[1])
    try:
        namespace = {"__name__": "tutorial"}
        for block in blocks:
            exec(compile(block, str(DOC), "exec"), namespace)
    finally:
        os.chdir(here)
    assert namespace["result"].best_value < namespace["result"].initial_value
    assert sorted(namespace["runs"]) == [("elastic", "walk45"), ("rigid", "walk36"), ("rigid", "walk45")]
