"""The iras-demo/1 format: a written demonstration reads back; each defect names its line and field."""

from __future__ import annotations

import json

import numpy as np
import pytest

from iras.learning.demo_format import DemoFormatError, validate, write

HEADER = {
    "format": "iras-demo/1",
    "rate_hz": 100.0,
    "channels": ["thumb", "index"],
    "hand": {"side": "right", "pinch_point_wrist": [0.1, 0.0, -0.02]},
    "scene": {
        "parts": [
            {
                "instance": "peg",
                "model": "peg",
                "pose_class": "peg_bottom",
                "x": 0.7,
                "y": 0.1,
                "theta": 0.3,
            }
        ],
        "fixtures": [{"name": "clamp", "opening": 0.08}],
    },
}
SAMPLE = {"t": 0.0, "wrist": [1.0, 0.0, 0.3, 1.0, 0.0, 0.0, 0.0], "flex": [10.0, 12.0]}


def _file(tmp_path, header=HEADER, samples=None):
    samples = (
        samples if samples is not None else [SAMPLE, {**SAMPLE, "t": 0.01}, {**SAMPLE, "t": 0.02}]
    )
    p = tmp_path / "d.jsonl"
    p.write_text("\n".join(json.dumps(x) for x in [header, *samples]) + "\n")
    return p


def test_a_written_demonstration_reads_back(clamp_demo, clamp_file):
    demo, info = clamp_demo
    back = validate(clamp_file)
    assert back.parts == demo.parts and back.channels == demo.channels
    assert len(back.t) == len(demo.t) == info["samples"]
    lost = ~np.all(np.isfinite(back.wrist), axis=1)
    assert lost.sum() == (~np.all(np.isfinite(demo.wrist), axis=1)).sum() > 0  # null wrists kept
    ok = ~lost
    assert np.allclose(back.wrist[ok, :3], demo.wrist[ok, :3], atol=1e-6)
    assert np.all(np.diff(back.t) > 0)
    assert back.source["scenario"] == "peg_in_block_clamp"


def test_a_small_file_validates(tmp_path):
    d = validate(_file(tmp_path))
    assert d.rate_hz == 100.0 and d.parts[0].model == "peg" and d.flex.shape == (3, 2)


@pytest.mark.parametrize(
    ("edit", "line", "field", "says"),
    [
        (lambda h, s: h.update(format="iras-demo/9"), 1, "format", "iras-demo/1"),
        (lambda h, s: h.update(rate_hz=0), 1, "rate_hz", "> 0"),
        (
            lambda h, s: h["scene"]["parts"][0].update(model="gear"),
            1,
            "scene.parts[0].model",
            "gear",
        ),
        (
            lambda h, s: h["scene"]["parts"][0].update(pose_class="peg_top"),
            1,
            "scene.parts[0].pose_class",
            "peg_top",
        ),
        (
            lambda h, s: h["scene"]["parts"][0].update(x=float("nan")),
            1,
            "scene.parts[0].x",
            "finite",
        ),
        (
            lambda h, s: h["scene"]["fixtures"][0].update(name="vise"),
            1,
            "scene.fixtures[0].name",
            "vise",
        ),
        (lambda h, s: s[2].update(t=0.005), 4, "t", "strictly increase"),
        (lambda h, s: s[1].update(wrist=[1, 0, 0.3, 0.9, 0, 0, 0]), 3, "wrist", "quaternion norm"),
        (lambda h, s: s[1].update(flex=[1.0]), 3, "flex", "2 numbers"),
        (lambda h, s: s[0].update(speed=3), 2, "speed", "unknown sample key"),
    ],
)
def test_each_defect_names_its_line_and_field(tmp_path, edit, line, field, says):
    header = json.loads(json.dumps(HEADER))
    samples = [dict(SAMPLE), {**SAMPLE, "t": 0.01}, {**SAMPLE, "t": 0.02}]
    edit(header, samples)
    with pytest.raises(DemoFormatError) as e:
        validate(_file(tmp_path, header, samples))
    assert e.value.line == line and e.value.field == field
    assert says in str(e.value) and f"d.jsonl:{line}" in str(e.value)
    assert e.value.exit_code == 2


def test_bad_json_and_missing_file_are_format_errors(tmp_path):
    p = tmp_path / "x.jsonl"
    p.write_text(json.dumps(HEADER) + "\n{not json\n")
    with pytest.raises(DemoFormatError, match=r"x.jsonl:2: field \(line\): not JSON"):
        validate(p)
    with pytest.raises(DemoFormatError, match="cannot be read"):
        validate(tmp_path / "missing.jsonl")


def test_write_rounds_but_keeps_dropouts(tmp_path, clamp_demo):
    demo, _ = clamp_demo
    p = tmp_path / "again.jsonl"
    write(demo, p)
    lines = p.read_text().splitlines()
    assert json.loads(lines[0])["format"] == "iras-demo/1"
    assert any(json.loads(x)["wrist"] is None for x in lines[1:])
