"""doc/python.md runs: its ```python blocks, in order, in one namespace."""

import re


def test_tutorial_runs(source_dir, tmp_path, monkeypatch):
    text = (source_dir / "doc/python.md").read_text()
    blocks = re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    ns = {"__name__": "__tutorial__", "CLUNK_SOURCE_DIR": str(source_dir)}
    for i, b in enumerate(blocks):
        exec(compile(b, f"doc/python.md block {i + 1}", "exec"), ns)
