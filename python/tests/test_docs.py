"""Runs every `python` block of docs/python.md as written, in order, in one namespace (the
page's examples build on each other), from the repository root, figures to Agg."""

import os
import pathlib
import re

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "python.md"


def blocks():
    text = PAGE.read_text(encoding="utf-8")
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_the_page_has_examples():
    assert len(blocks()) >= 3


def test_every_python_block_of_the_docs_runs(monkeypatch):
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace = {}
    for k, code in enumerate(blocks()):
        try:
            exec(compile(code, f"{PAGE}:block {k + 1}", "exec"), namespace)
        except Exception as e:  # the block and its error, for the reader
            raise AssertionError(f"docs/python.md block {k + 1} fails: {e!r}\n{code}") from e
    # What the blocks promise holds.
    problem = namespace["problem"]
    assert namespace["costs"].shape == (100,)
    assert namespace["grads"].shape == (100, problem.dim)
    assert list(problem.start) == list(namespace["P"][0])
    assert list(problem.goal) == list(namespace["P"][-1])
