"""The cell's declared accuracy as input: ``--noise SPEC`` and ``--uncertainty`` of ``iras run``
and ``iras batch``, a scenario's ``noise`` object (docs/noise.md)."""

from __future__ import annotations

import json

import pytest

from iras.commands.run import merge_noise
from iras.errors import InvalidValue
from iras.harness.scenario import load_scenario
from iras.interfaces.noise import NoiseSpec, parse_noise
from tests.cli_helpers import run_cli


def _scenario(tmp_path, noise) -> str:
    d = load_scenario("peg_in_block_clamp").to_json()
    d.pop("rules")
    d["noise"] = noise
    p = tmp_path / "noisy.json"
    p.write_text(json.dumps(d))
    return str(p)


def test_scenario_noise_key(tmp_path):
    sc = load_scenario(_scenario(tmp_path, {"camera_xy_mm": 2, "clamp_theta_deg": 0.5}))
    assert sc.noise == parse_noise("camera_xy_mm=2,clamp_theta_deg=0.5")
    assert sc.to_json()["noise"] == {"camera_xy_mm": 2.0, "clamp_theta_deg": 0.5}
    assert load_scenario("peg_in_block_clamp").noise.is_default


@pytest.mark.parametrize(
    ("noise", "words"),
    [
        ({"camera_xy": 2}, ["camera_xy", "not a key"]),
        ({"clamp_xy_mm": -1}, ["clamp_xy_mm", ">= 0"]),
        ({"blur_px": "x"}, ["blur_px", "number"]),
        ([1, 2], ["noise"]),
    ],
)
def test_scenario_noise_refused_naming_file_and_key(tmp_path, noise, words):
    path = _scenario(tmp_path, noise)
    with pytest.raises(InvalidValue) as e:
        load_scenario(path)
    msg = str(e.value)
    assert "noisy.json" in msg
    for w in words:
        assert w in msg, msg


def test_cli_noise_overrides_the_keys_it_names():
    base = parse_noise("camera_xy_mm=2,clamp_xy_mm=1")
    got = merge_noise(base, "clamp_xy_mm=0,pixel_sigma=4")
    assert got.camera_xy_m == pytest.approx(0.002) and got.clamp_xy_m == 0.0
    assert got.pixel_sigma == 4.0 and got.blur_px is None
    assert merge_noise(base, None) is base and merge_noise(base, "") is base


@pytest.mark.parametrize(
    ("spec", "words"),
    [
        ("camera_xy=2", ["camera_xy", "not a key"]),
        ("clamp_xy_mm", ["not key=value"]),
        ("clamp_xy_mm=-1", ["clamp_xy_mm", ">= 0"]),
        ("grasp_turn_deg=nan", ["grasp_turn_deg", "finite"]),
        ("pixel_sigma=abc", ["pixel_sigma", "number"]),
    ],
)
@pytest.mark.parametrize("command", [["run", "--seed", "0"], ["batch", "--trials", "2"]])
def test_cli_refuses_bad_specs(spec, words, command):
    res = run_cli(*command, "--noise", spec, "--json")
    assert res.returncode == 2, res.stderr
    assert "Traceback" not in res.stderr + res.stdout
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("iras: error: "), res.stderr
    assert "--noise" in lines[0], lines[0]
    for w in words:
        assert w in lines[0], lines[0]
    assert json.loads(res.stdout)["ok"] is False


def test_cli_refuses_bad_uncertainty():
    res = run_cli("run", "--uncertainty", "maybe")
    assert res.returncode == 2 and "--uncertainty" in res.stderr
    assert "Traceback" not in res.stderr


def test_run_json_reports_noise_drawn_and_uncertainty():
    res = run_cli(
        *[
            "run",
            "--seed",
            "1",
            "--sensor",
            "truth",
            "--json",
            "--noise",
            "camera_xy_mm=2,clamp_xy_mm=1,clamp_theta_deg=0.5",
            "--uncertainty",
            "off",
        ]
    )
    out = json.loads(res.stdout)
    assert out["noise"] == "camera_xy_mm=2,clamp_xy_mm=1,clamp_theta_deg=0.5"
    assert out["uncertainty"] is False
    clamp = out["noise_drawn"]["fixtures"]["clamp"]
    assert 0 < abs(clamp["x_m"]) <= 0.001 and abs(clamp["theta_rad"]) <= 0.5 * 3.14159 / 180
    assert isinstance(out["noise_drawn"]["grasps"], list)


def test_default_noise_runs_the_episode_of_before():
    """With the default NoiseSpec the episode is the one without noise: same trace."""
    from iras.harness.episode import EpisodeRunner

    r = EpisodeRunner("peg_in_block_clamp", sensor="truth")
    a = r.run(2)
    r2 = EpisodeRunner("peg_in_block_clamp", sensor="truth", noise=NoiseSpec())
    b = r2.run(2)
    steps = [[(e["name"], e["args"]) for e in r.executed] for r in (a, b)]
    assert steps[0] == steps[1] and a.success == b.success
    assert a.final_error == b.final_error and a.thrown == b.thrown
    assert a.sim_time_s == b.sim_time_s
