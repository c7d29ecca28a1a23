"""The README's Python examples run as printed, from the repository root."""

import contextlib
import io
import os
import re


def test_readme_python_blocks_run(source_dir, monkeypatch):
    text = (source_dir / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "the README has a Python example"
    monkeypatch.chdir(source_dir)  # its paths are relative to the repository root
    for i, code in enumerate(blocks):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            exec(compile(code, f"README.md python block {i + 1}", "exec"), {"__name__": "__readme__"})
        assert out.getvalue().strip(), f"block {i + 1} printed nothing"
