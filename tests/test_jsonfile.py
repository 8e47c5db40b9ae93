"""One way to read JSON files (iras/jsonfile.py): whatever the bytes, one line naming the file."""

from __future__ import annotations

import pytest

from iras.geometry import load_part
from iras.geometry.errors import ModelFileError
from iras.jsonfile import MAX_JSON_BYTES, JsonFileError, parse_json, quote, read_json_file

BAD = [
    (b"\xff\xfe{}", "not UTF-8 text (byte 0"),
    ('{"name": "caf\u00e9"}'.encode("latin-1"), "not UTF-8 text (byte 13"),
    (b"[" * 100_000 + b"]" * 100_000, "nested deeper"),
    (b'{"a": 1,}', "invalid JSON at line 1 column 9"),
    (b"", "invalid JSON at line 1 column 1"),
    (b"[1, 2]", "top level must be an object, not list"),
]


@pytest.mark.parametrize(("raw", "says"), BAD)
def test_bad_bytes_are_one_line_naming_the_file(tmp_path, raw, says):
    p = tmp_path / "x.json"
    p.write_bytes(raw)
    with pytest.raises(JsonFileError) as e:
        read_json_file(p, dict)
    assert says in str(e.value) and str(p) in str(e.value) and "\n" not in str(e.value)
    # a part file goes through the same reader
    part = tmp_path / "part.json"
    part.write_bytes(raw)
    with pytest.raises(ModelFileError, match=says.split(" (")[0]):
        load_part(part)


def test_a_good_file_and_the_limits(tmp_path):
    p = tmp_path / "ok.json"
    p.write_text('{"a": [1, 2, {"b": "x[[["}]}', encoding="utf-8")
    assert read_json_file(p, dict) == {"a": [1, 2, {"b": "x[[["}]}
    with pytest.raises(JsonFileError, match="cannot read"):
        read_json_file(tmp_path / "missing.json")
    with pytest.raises(JsonFileError, match="larger than"):
        parse_json(b" " * (MAX_JSON_BYTES + 1), "big.json")
    assert quote("x" * 500).endswith("(502 characters)") and len(quote("x" * 500)) < 120
