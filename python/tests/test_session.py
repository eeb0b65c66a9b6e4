"""flyloc.Session, a run frame by frame: pushed poses and detections (or images) answer with the
estimate lines `flyloc localize --stream` writes for the same files, and finish() is localize()'s
result."""

import json
from pathlib import Path

import numpy as np
import pytest

import flyloc
from conftest import assert_same, run_cli


def stream_lines(*args: str) -> list:
    done = run_cli("localize", *args, "--stream", "--quiet")
    return [json.loads(line) for line in done.stdout.splitlines()]


def pose_rows(telemetry: dict):
    for i, frame in enumerate(telemetry["frame"]):
        yield int(frame), float(telemetry["time_s"][i]), telemetry["position"][i], telemetry["R_world_cam"][i]


def test_pushed_detections_give_the_stream_lines_and_the_batch_result(paper_run):
    camera, tel, det = paper_run / "camera.yaml", paper_run / "telemetry.csv", paper_run / "detections.txt"
    expected = stream_lines("--camera", str(camera), "--telemetry", str(tel), "--detections", str(det))
    telemetry = flyloc.read_telemetry(tel)
    detections = flyloc.read_detections(det)
    s = flyloc.Session(camera=camera, pixels=False)
    lines = []
    # Each pose, then that frame's detections: the frame is posed at once (sync by frame number).
    for frame, time_s, position, R in pose_rows(telemetry):
        lines += s.push_pose(frame, time_s, position, R_world_cam=R)
        lines += s.push_detections(frame, time_s, detections[detections[:, 0] == frame])
    assert len(lines) == len(expected) > 0
    for got, want in zip(lines, expected):
        assert_same(got, want)
    assert s.frames_posed == len(telemetry["frame"]) and s.frames_waiting == 0
    result = s.finish()
    batch = flyloc.localize(camera=camera, telemetry=tel, detections=det)
    assert_same(result.to_dict()["targets"], batch.to_dict()["targets"])
    with pytest.raises(flyloc.InputError) as caught:
        s.push_detections(99, 9.9, None)
    assert caught.value.field == "push_detections"


def test_frames_wait_for_their_pose(paper_run):
    # Detections pushed before their poses wait; the poses then answer for them.
    telemetry = flyloc.read_telemetry(paper_run / "telemetry.csv")
    detections = flyloc.read_detections(paper_run / "detections.txt")
    s = flyloc.Session(camera=paper_run / "camera.yaml", pixels=False)
    rows = list(pose_rows(telemetry))
    for frame, time_s, _, _ in rows[:5]:
        assert s.push_detections(frame, time_s, detections[detections[:, 0] == frame]) == []
    assert s.frames_waiting == 5 and s.frames_posed == 0
    answered = []
    for frame, time_s, position, R in rows[:5]:
        answered += s.push_pose(frame, time_s, position, R_world_cam=R)
    assert s.frames_waiting == 0 and s.frames_posed == 5
    assert [line["frame"] for line in answered] == sorted(line["frame"] for line in answered)
    assert {line["frame"] for line in answered} <= set(range(1, 6))


def test_pushed_images_give_the_stream_lines(rendered):
    camera, tel = rendered / "camera.yaml", rendered / "telemetry.csv"
    images = sorted((rendered / "frames").glob("*.jpg"))
    expected = stream_lines("--camera", str(camera), "--telemetry", str(tel), "--images",
                            str(rendered / "frames" / "*.jpg"))
    s = flyloc.Session(camera=camera, telemetry=tel)  # HOG for 60-px people, the poses up front
    lines = []
    for k, path in enumerate(images, start=1):
        image = flyloc.read_image(path)
        assert image.shape == (720, 1280, 3) and image.dtype == np.uint8
        lines += s.push_frame(image, k, (k - 1) / 5.0)
    assert len(lines) == len(expected) > 0
    for got, want in zip(lines, expected):
        assert_same(got, want)
    batch = flyloc.localize(camera=camera, telemetry=tel, images=str(rendered / "frames" / "*.jpg"))
    result = s.finish()
    assert_same(result.to_dict()["targets"], batch.to_dict()["targets"])  # (the sources' names differ)
    np.testing.assert_array_equal(result.tracks, batch.tracks)


def test_bad_pushes_are_input_errors(rendered, paper_run):
    camera = rendered / "camera.yaml"
    s = flyloc.Session(camera=camera)
    with pytest.raises(flyloc.InputError) as caught:
        s.push_frame(np.zeros((10, 10, 3), np.uint8), 1, 0.0)  # not the camera's size
    with pytest.raises(flyloc.InputError) as caught:
        s.push_frame(np.zeros((720, 1280), np.uint8), 1, 0.0)
    assert caught.value.field == "image"
    with pytest.raises(flyloc.InputError) as caught:
        s.push_detections(1, 0.0, None)  # a session on pixels
    assert caught.value.field == "pixels"
    with pytest.raises(flyloc.InputError) as caught:
        s.push_pose(1, 0.0, (0, 0, float("nan")), ypr_deg=(0, 0, 0))
    with pytest.raises(flyloc.InputError) as caught:
        s.push_pose(1, 0.0, (0, 0, 1))  # no attitude
    s.push_pose(2, 0.4, (0, 0, 1), ypr_deg=(0, 0, 0))
    with pytest.raises(flyloc.InputError) as caught:
        s.push_pose(1, 0.6, (0, 0, 1), ypr_deg=(0, 0, 0))  # frames in order
    assert caught.value.field == "frame"
    s.close_poses()
    with pytest.raises(flyloc.InputError) as caught:
        s.push_pose(3, 0.6, (0, 0, 1), ypr_deg=(0, 0, 0))
    assert caught.value.field == "push_pose"
    s.finish()
    with pytest.raises(flyloc.InputError) as caught:
        s.finish()
    assert caught.value.field == "finish"
    for keywords, field in [({"pixels": False, "detector": "hog"}, "detector"),
                            ({"detector": "mot"}, "detector"),
                            ({"sync": "later"}, "sync"),
                            ({"time_offset_s": 1.0}, "time_offset_s"),
                            ({"window_frames": 0}, "window_frames"),
                            ({"solve_every": 0}, "solve_every"),
                            ({"method": "nope"}, "method")]:
        with pytest.raises(flyloc.InputError) as caught:
            flyloc.Session(camera=camera, **keywords)
        assert (caught.value.source, caught.value.field) == ("Session", field), (keywords, str(caught.value))


def test_pushed_position_and_attitude_streams_give_the_stream_lines(paper_run):
    # An autopilot's positions (10 Hz) and attitudes (50 Hz) pushed apart, in time order, with each
    # frame's detections at its capture time: the lines and the result of the stream files.
    camera, det = paper_run / "camera.yaml", paper_run / "detections.txt"
    files = ["--gps", str(paper_run / "gps.csv"), "--attitude", str(paper_run / "attitude.csv"),
             "--frame-times", str(paper_run / "frames.csv")]
    expected = stream_lines("--camera", str(camera), "--detections", str(det), *files)
    gps = np.loadtxt(paper_run / "gps.csv", delimiter=",", skiprows=1, usecols=(0, 1, 2, 3))
    attitude = np.loadtxt(paper_run / "attitude.csv", delimiter=",", skiprows=1, usecols=(0, 1, 2, 3, 4))
    frames = np.loadtxt(paper_run / "frames.csv", delimiter=",", skiprows=1)
    detections = flyloc.read_detections(det)
    s = flyloc.Session(camera=camera, pixels=False, streams=True)
    pushes = [(t, 0, row) for t, *row in gps] + [(t, 1, row) for t, *row in attitude] + \
             [(t, 2, int(f)) for f, t in frames]
    lines = []
    for t, kind, what in sorted(pushes, key=lambda p: (p[0], p[1])):
        if kind == 0:
            lines += s.push_position(t, what)
        elif kind == 1:
            lines += s.push_attitude(t, quaternion=what)
        else:
            lines += s.push_detections(what, t, detections[detections[:, 0] == what])
    lines += s.close_poses()
    assert s.frames_waiting == 0 and s.frames_posed == len(frames)
    assert len(lines) == len(expected) > 0
    for got, want in zip(lines, expected):
        assert_same(got, want)
    batch = flyloc.localize(camera=camera, detections=det, gps=paper_run / "gps.csv",
                            attitude=paper_run / "attitude.csv", frame_times=paper_run / "frames.csv")
    assert_same(s.finish().to_dict()["targets"], batch.to_dict()["targets"])


def test_stream_pushes_are_checked(paper_run):
    camera = paper_run / "camera.yaml"
    s = flyloc.Session(camera=camera, pixels=False)
    for push in (lambda: s.push_position(0.0, (0, 0, 1)), lambda: s.push_attitude(0.0, ypr_deg=(0, 0, 0))):
        with pytest.raises(flyloc.InputError) as caught:
            push()
        assert caught.value.field == "streams"
    s = flyloc.Session(camera=camera, pixels=False, gps=paper_run / "gps.csv", attitude=paper_run / "attitude.csv")
    with pytest.raises(flyloc.InputError) as caught:  # before the file's last sample
        s.push_position(0.5, (0, 0, 1))
    assert caught.value.field == "time_s"
    with pytest.raises(flyloc.InputError) as caught:
        s.push_attitude(99.0, ypr_deg=(0, float("nan"), 0))
    with pytest.raises(flyloc.InputError) as caught:
        s.push_attitude(99.0)  # no attitude given
    # Values of the wrong shape or kind name their keyword (not a TypeError from a conversion).
    for keywords, field in [({"quaternion": [[1, 0, 0, 0]]}, "quaternion"), ({"quaternion": 1.0}, "quaternion"),
                            ({"quaternion": "x"}, "quaternion"), ({"quaternion": (1, 0, 0)}, "quaternion"),
                            ({"ypr_deg": "x"}, "ypr_deg"), ({"R_world_cam": [1, 0, 0]}, "R_world_cam")]:
        with pytest.raises(flyloc.InputError) as caught:
            s.push_attitude(99.0, **keywords)
        assert caught.value.field == field, (keywords, str(caught.value))
    for position in (5.0, "x", [[0, 0, 1]]):
        with pytest.raises(flyloc.InputError) as caught:
            s.push_position(99.0, position)
        assert caught.value.field == "position", (position, str(caught.value))
    with pytest.raises(flyloc.InputError) as caught:
        s.push_position(99.0, (0, 0, 1), agl_m=-1.0)
    assert caught.value.field == "agl_m"
    s.close_poses()
    with pytest.raises(flyloc.InputError) as caught:
        s.push_position(100.0, (0, 0, 1))
    assert caught.value.field == "push_position"
    for keywords, field in [({"gps": paper_run / "gps.csv"}, "gps"),
                            ({"streams": True, "telemetry": paper_run / "telemetry.csv"}, "telemetry"),
                            ({"streams": True, "sync": "frame"}, "sync"),
                            ({"streams": False, "gps": paper_run / "gps.csv", "attitude": paper_run / "attitude.csv"},
                             "streams")]:
        with pytest.raises(flyloc.InputError) as caught:
            flyloc.Session(camera=camera, pixels=False, **keywords)
        assert (caught.value.source, caught.value.field) == ("Session", field), (keywords, str(caught.value))
