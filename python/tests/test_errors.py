"""Bad input arrives as flyloc.InputError (a ValueError) naming the file or argument, the line or
row, and the field, as the CLI names them."""

from pathlib import Path

import numpy as np
import pytest

import flyloc
from conftest import CUAV_TLOG, P4_RTK, run_cli


def test_input_error_is_a_value_error():
    assert issubclass(flyloc.InputError, ValueError)
    assert flyloc.InputError.__module__ == "flyloc"


def malformed_telemetry(run: Path, tmp_path: Path) -> Path:
    # Line 4 of the file (the header is line 1) gets a position that is not a number.
    lines = (run / "telemetry.csv").read_text().splitlines()
    header = lines[0].split(",")
    row = lines[3].split(",")
    row[header.index("y_m")] = "abc"
    lines[3] = ",".join(row)
    bad = tmp_path / "bad_telemetry.csv"
    bad.write_text("\n".join(lines) + "\n")
    return bad


def test_a_malformed_telemetry_row_names_file_line_and_column(paper_run, tmp_path):
    bad = malformed_telemetry(paper_run, tmp_path)
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.localize(camera=paper_run / "camera.yaml", telemetry=bad, detections=paper_run / "detections.txt")
    e = caught.value
    assert (e.source, e.line, e.field) == (str(bad), 4, "y_m")
    assert str(e).startswith(f"{bad}:4: 'y_m': ")
    # The CLI says the same (exit 2, "flyloc: <message>").
    done = run_cli("localize", "--camera", str(paper_run / "camera.yaml"), "--telemetry", str(bad),
                   "--detections", str(paper_run / "detections.txt"), check=False)
    assert done.returncode == 2
    assert str(e) in done.stderr
    # The reader alone raises the same.
    with pytest.raises(flyloc.InputError) as again:
        flyloc.read_telemetry(bad)
    assert (again.value.source, again.value.line, again.value.field) == (str(bad), 4, "y_m")


def test_a_bad_array_row_names_the_keyword_row_and_column(paper_run):
    camera = flyloc.read_camera(paper_run / "camera.yaml")
    telemetry = flyloc.read_telemetry(paper_run / "telemetry.csv")
    detections = flyloc.read_detections(paper_run / "detections.txt")

    bad = dict(telemetry, position=telemetry["position"].copy())
    bad["position"][2, 1] = np.nan  # row 3
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.localize(camera=camera, telemetry=bad, detections=detections)
    assert (caught.value.source, caught.value.line, caught.value.field) == ("<telemetry>", 3, "position")

    order = dict(telemetry, time_s=telemetry["time_s"].copy())
    order["time_s"][5] = order["time_s"][4]  # row 6 does not advance the clock
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.localize(camera=camera, telemetry=order, detections=detections)
    assert (caught.value.source, caught.value.line, caught.value.field) == ("<telemetry>", 6, "time_s")

    boxes = detections.copy()
    boxes[1, 4] = -3  # row 2: a negative width
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.localize(camera=camera, telemetry=telemetry, detections=boxes)
    assert (caught.value.source, caught.value.line, caught.value.field) == ("<detections>", 2, "bb_width")

    outside = detections.copy()
    outside[4, 2] = 5000.0  # row 5: a box far right of the 1280-px image (the pipeline's check)
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.localize(camera=camera, telemetry=telemetry, detections=outside)
    assert (caught.value.source, caught.value.line) == ("<detections>", 5)

    with pytest.raises(flyloc.InputError) as caught:
        flyloc.localize(camera=camera, telemetry=np.zeros((3, 7)), detections=detections)
    assert caught.value.source == "<telemetry>"

    with pytest.raises(flyloc.InputError) as caught:
        flyloc.localize(camera=dict(camera, fx=-1.0), telemetry=telemetry, detections=detections)
    assert (caught.value.source, caught.value.field) == ("<camera>", "fx")


def test_a_keyword_out_of_range_or_without_effect_names_the_keyword(paper_run):
    f = {"camera": paper_run / "camera.yaml", "telemetry": paper_run / "telemetry.csv",
         "detections": paper_run / "detections.txt"}
    cases = [({"pixel_sigma": -1.0}, "pixel_sigma"),
             ({"method": "nope"}, "method"),
             ({"method": "paper", "loss": "huber"}, "loss"),
             ({"loss_scale": 3.0}, "loss_scale"),
             ({"method": "mle", "agl_m": 1.5}, "agl_m"),
             ({"method": "mle", "speed_sigma_mps": 1.0}, "speed_sigma_mps"),
             ({"ground_slope_deg": 2.0}, "ground_slope_deg"),
             ({"size_prior_m": (1.7, -0.1)}, "size_prior_m"),
             ({"fps": 5.0}, "fps"),
             ({"direction": "left"}, "direction"),
             ({"gps": paper_run / "gps.csv"}, "gps"),
             ({"sync": "sometimes"}, "sync"),
             ({"pixel_sigma": "three"}, "pixel_sigma"),
             ({"target": 7}, "target"),  # no detections of it
             ({"at_frame": 99}, "at_frame"),  # no pose there
             ({"camera_mount": (0, -90, 0)}, "camera_mount"),  # no flight log
             ({"agl_from_log": True}, "agl_from_log"),
             ({"tlog_clock": "boot"}, "tlog_clock"),
             ({"dji_srt": P4_RTK}, "dji_srt")]  # a second pose source
    for extra, field in cases:
        with pytest.raises(flyloc.InputError) as caught:
            flyloc.localize(**{**f, **extra})
        assert (caught.value.source, caught.value.line, caught.value.field) == ("localize", 0, field), extra


def test_flight_log_keywords_that_cannot_take_effect_name_the_keyword(paper_run):
    f = {"camera": paper_run / "camera.yaml", "detections": paper_run / "detections.txt",
         "frame_times": paper_run / "frames.csv", "dji_srt": P4_RTK}
    cases = [({"camera_mount": (0, -20, 0)}, "camera_mount"),  # the log's gimbal gives the attitude
             ({"camera_mount": (0, -20)}, "camera_mount"),
             ({"camera_mount": (0, -120, 0), "camera_attitude": "mount"}, "camera_mount"),
             ({"camera_attitude": "sideways"}, "camera_attitude"),
             ({"agl_from_log": True, "agl_m": 1.5}, "agl_m"),
             ({"frame_times": None}, "frame_times"),
             ({"sync": "frame"}, "sync"),
             ({"dji_srt": None, "tlog": CUAV_TLOG, "tlog_clock": "later"}, "tlog_clock")]
    for extra, field in cases:
        with pytest.raises(flyloc.InputError) as caught:
            flyloc.localize(**{**f, **extra})
        assert (caught.value.source, caught.value.line, caught.value.field) == ("localize", 0, field), extra


def test_a_broken_result_file_names_the_key(paper_run, tmp_path):
    out = tmp_path / "result.json"
    run_cli("localize", "--camera", str(paper_run / "camera.yaml"), "--telemetry", str(paper_run / "telemetry.csv"),
            "--detections", str(paper_run / "detections.txt"), "--out", str(out), "--quiet")
    broken = tmp_path / "broken.json"
    broken.write_text(out.read_text().replace('"range_m": ', '"range_m": "far", "x": ', 1))
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.read_result(broken)
    assert (caught.value.source, caught.value.field) == (str(broken), "targets[0].range_m")


def test_a_missing_file_is_an_input_error(tmp_path):
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.read_detections(tmp_path / "missing.txt")
    assert caught.value.source == str(tmp_path / "missing.txt")
