"""``iras vision show`` and its errors."""

from __future__ import annotations

import json
import struct
import zlib

from iras.cli import main


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", data[16:24])
    idat = data[data.index(b"IDAT") + 4 :]
    raw = zlib.decompress(
        idat[: struct.unpack(">I", data[data.index(b"IDAT") - 4 : data.index(b"IDAT")])[0]]
    )
    return w, h, len(raw)


def test_show_writes_pictures_and_json(tmp_path, capsys):
    rc = main(["vision", "show", "--seed", "2", "--out", str(tmp_path), "--json"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["ok"] and out["seed"] == 2
    names = sorted(p.name for p in tmp_path.iterdir())
    assert "overhead.png" in names and "gripper_block.png" in names and "gripper_peg.png" in names
    w, h, n = _png_size(tmp_path / "gripper_peg.png")
    assert (w, h) == (640, 480) and n == h * (1 + 3 * w)
    for e in out["parts"]:
        assert e["detection"]["pose_class"] == e["truth"]["pose_class"]
        assert e["detection"]["error_mm"] < 1.0


def test_show_refuses_a_file_as_folder(tmp_path, capsys):
    f = tmp_path / "x.png"
    f.write_bytes(b"")
    assert main(["vision", "show", "--seed", "1", "--out", str(f)]) == 2
    assert "--out" in capsys.readouterr().err


def test_vision_without_subcommand_is_bad_input(capsys):
    assert main(["vision"]) == 2
    assert "iras vision train" in capsys.readouterr().err


def test_train_refuses_unknown_parts(capsys):
    assert main(["vision", "train", "--parts", "peg,washer"]) == 2
    err = capsys.readouterr().err
    assert "--parts" in err and "peg6" in err
