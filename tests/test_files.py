"""Files are written whole or not at all (iras/files.py)."""

from __future__ import annotations

import os

import pytest

from iras.files import WriteFailed, write_atomic


def test_a_file_is_replaced_whole_and_no_temporary_is_left(tmp_path):
    p = tmp_path / "deep" / "er" / "f.json"
    write_atomic(p, "old\n")
    write_atomic(p, b"new bytes")
    assert p.read_bytes() == b"new bytes"
    assert sorted(x.name for x in p.parent.iterdir()) == ["f.json"]


def test_a_failed_write_keeps_the_old_file_and_says_where(tmp_path, monkeypatch):
    p = tmp_path / "f.txt"
    write_atomic(p, "old")

    def full(*_a, **_k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", full)
    with pytest.raises(WriteFailed) as e:
        write_atomic(p, "new")
    assert p.read_text() == "old"
    assert str(p) in str(e.value) and "No space left" in str(e.value)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["f.txt"]


def test_a_folder_that_is_a_file_is_refused(tmp_path):
    (tmp_path / "blocker").write_text("x")
    with pytest.raises(WriteFailed, match="blocker"):
        write_atomic(tmp_path / "blocker" / "f.txt", "data")
