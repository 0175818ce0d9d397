"""`pronav predict` and `pronav plan`: keys, JSON, PNG and exit statuses."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from pronav_ros.cli import main as pronav

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PRONAV = Path(sys.executable).with_name("pronav")


def run_json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict[str, object]:
    assert pronav([*argv, "--json"]) == 0
    result: dict[str, object] = json.loads(capsys.readouterr().out)
    return result


def test_predict_reports_reach_final_los_length_time_and_x0(
    capsys: pytest.CaptureFixture[str],
) -> None:
    result = run_json(
        capsys,
        "predict",
        "--start",
        "20",
        "0",
        "--goal",
        "20",
        "20",
        "--N",
        "3",
        "--a",
        str(-math.pi / 3),
        "--speed",
        "2",
    )
    assert {"reaches", "final_los", "path_length", "time_to_goal", "x0"} <= set(result)
    assert result["reaches"] is True
    assert result["final_los"] == pytest.approx(math.pi / 6)
    assert result["x0"] == pytest.approx(2 * math.pi / 3)
    assert isinstance(result["path_length"], float)
    assert result["time_to_goal"] == pytest.approx(result["path_length"] / 2)
    assert result["sigma0"] == pytest.approx(math.pi / 2)


def test_predict_sigma0_defaults_to_0_2pi_and_can_be_given(
    capsys: pytest.CaptureFixture[str],
) -> None:
    args = ("predict", "--start", "10", "0", "--goal", "0", "-0.000001", "--N", "2", "--a", "0")
    assert run_json(capsys, *args)["sigma0"] == pytest.approx(math.pi, abs=1e-6)
    branch = -math.pi + math.atan2(1e-6, 10.0)  # the same LOS angle, 2 pi lower
    other = run_json(capsys, *args, "--sigma0", repr(branch))
    assert other["sigma0"] == branch and other["x0"] != pytest.approx(math.pi)
    assert pronav([*args, "--sigma0", "1.0"]) == 2
    assert "is not the LOS angle" in capsys.readouterr().err


def test_predict_singular_start_does_not_reach(capsys: pytest.CaptureFixture[str]) -> None:
    result = run_json(
        capsys, "predict", "--start", "50", "0", "--goal", "50", "50", "--N", "3", "--a", "0"
    )
    assert result["reaches"] is False and result["verdict"] == "singular"
    assert result["final_los"] is None and result["path_length"] is None
    assert result["time_to_goal"] is None


def test_predict_text_and_plot(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    png = tmp_path / "path.png"
    assert (
        pronav(
            [
                "predict",
                "--start",
                "10",
                "0",
                "--goal",
                "0",
                "0",
                "--N",
                "3.25",
                "--a",
                "0.6109",
                "--plot",
                str(png),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "reaches:      yes" in out and "final_los:" in out
    assert png.read_bytes()[:8] == PNG_MAGIC and png.stat().st_size > 10_000


def test_predict_rejects_a_navigation_constant_below_one(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert (
        pronav(["predict", "--start", "0", "0", "--goal", "1", "1", "--N", "0.5", "--a", "0"]) == 2
    )
    assert "N = 0.5 must be >= 1" in capsys.readouterr().err


def test_plan_reports_the_constant_side_final_los_and_length(
    capsys: pytest.CaptureFixture[str],
) -> None:
    result = run_json(
        capsys, "plan", "--start", "50", "0", "--goal", "50", "50", "--through", "60", "25"
    )
    assert result["N"] == pytest.approx(4.1488, abs=1e-4)
    assert result["side"] == "right"
    assert {"final_los", "path_length", "alternatives"} <= set(result)
    alternatives = result["alternatives"]
    assert isinstance(alternatives, list) and alternatives
    assert all(other["N"] > result["N"] for other in alternatives)


def test_plan_plot_draws_every_root(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    png = tmp_path / "plan.png"
    assert (
        pronav(
            [
                "plan",
                "--start",
                "50",
                "0",
                "--goal",
                "50",
                "50",
                "--through",
                "40",
                "25",
                "--plot",
                str(png),
            ]
        )
        == 0
    )
    assert "left detour" in capsys.readouterr().out
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_plan_exits_1_with_a_clear_message_when_no_constant_passes_through() -> None:
    """The installed console script, as a user runs it: B behind the start."""
    done = subprocess.run(
        [
            str(PRONAV),
            "plan",
            "--start",
            "50",
            "0",
            "--goal",
            "50",
            "50",
            "--through",
            "50",
            "-10",
            "--json",
        ],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 1
    assert done.stdout == ""
    assert (
        "no N in [1.05, 10] makes the path from (50.0, 0.0) to (50.0, 50.0) pass through "
        "(50.0, -10.0)" in done.stderr
    )
