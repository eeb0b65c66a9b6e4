"""flyloc.localize on pixels (images with a detector and the tracker) and the Result's GeoJSON,
KML and CSV, against `flyloc localize --images` and `--geojson/--kml/--csv` on the same files."""

from pathlib import Path

import numpy as np
import pytest

import flyloc
from conftest import assert_same, load, run_cli


def cli(tmp_path: Path, *args: str) -> Path:
    out = tmp_path / "cli.json"
    run_cli("localize", *args, "--out", str(out), "--quiet")
    return out


# (CLI flags, the same as keywords) on the rendered frames.
PIXEL_CASES = {
    "hog": ([], {}),
    "mot replay": (["--detector", "mot", "--detections", "true_boxes.txt"],
                   {"detector": "mot", "detections": "true_boxes.txt"}),
    "mot replay, full frame, mle": (["--detector", "mot", "--detections", "true_boxes.txt", "--full-frame",
                                     "--method", "mle"],
                                    {"detector": "mot", "detections": "true_boxes.txt", "full_frame": True,
                                     "method": "mle"}),
}


@pytest.mark.parametrize("case", sorted(PIXEL_CASES))
def test_pixels_give_the_cli_result(rendered, tmp_path, case):
    flags, keywords = PIXEL_CASES[case]
    flags = [str(rendered / f) if f.endswith(".txt") else f for f in flags]
    keywords = {k: str(rendered / v) if isinstance(v, str) and v.endswith(".txt") else v for k, v in keywords.items()}
    tracks_out = tmp_path / "tracks.txt"
    path = cli(tmp_path, "--camera", str(rendered / "camera.yaml"), "--telemetry", str(rendered / "telemetry.csv"),
               "--images", str(rendered / "frames" / "*.jpg"), "--detections-out", str(tracks_out), *flags)
    result = flyloc.localize(camera=rendered / "camera.yaml", telemetry=rendered / "telemetry.csv",
                             images=str(rendered / "frames" / "*.jpg"), **keywords)
    assert result.to_json() == path.read_text()
    assert_same(result.to_dict(), load(path))
    assert any(t.ok for t in result.targets), [t.message for t in result.targets]
    # The tracks are the detections the CLI writes with --detections-out; the raw boxes include them.
    expected = flyloc.read_detections(tracks_out)
    assert result.tracks.shape == expected.shape and result.tracks.shape[1] == 7
    np.testing.assert_allclose(result.tracks, expected, rtol=0, atol=5e-4)  # the file's 3 decimals
    assert result.raw_detections is not None and len(result.raw_detections) >= len(result.tracks)
    assert set(result.raw_detections[:, 1]) == {-1}


def test_a_video_gives_the_cli_result(rendered, tmp_path):
    path = cli(tmp_path, "--camera", str(rendered / "camera.yaml"), "--telemetry", str(rendered / "telemetry.csv"),
               "--video", str(rendered / "flight.avi"), "--detector", "mot", "--detections",
               str(rendered / "true_boxes.txt"))
    result = flyloc.localize(camera=rendered / "camera.yaml", telemetry=rendered / "telemetry.csv",
                             video=rendered / "flight.avi", detector="mot", detections=rendered / "true_boxes.txt")
    assert result.to_json() == path.read_text()
    assert any(t.ok for t in result.targets)
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.localize(camera=rendered / "camera.yaml", telemetry=rendered / "telemetry.csv",
                        video=rendered / "flight.avi", fps=5.0)
    assert (caught.value.source, caught.value.field) == ("localize", "fps")


def test_images_timed_by_frame_times_interpolate_the_telemetry(rendered, tmp_path):
    # The images at 10 frames/s on the telemetry's clock: with sync='time' the poses are interpolated
    # at those times, as the CLI's --frame-times --sync time.
    # (f - 1) / 10, not (f - 1) * 0.1: the same doubles as the file's decimals, so that both runs
    # get the same input bits.
    frame_times = np.array([[f, (f - 1) / 10] for f in range(1, 17)])
    times_file = tmp_path / "frames.csv"
    times_file.write_text("frame,time_s\n" + "".join(f"{int(f)},{t:.1f}\n" for f, t in frame_times))
    path = cli(tmp_path, "--camera", str(rendered / "camera.yaml"), "--telemetry", str(rendered / "telemetry.csv"),
               "--images", str(rendered / "frames" / "*.jpg"), "--frame-times", str(times_file), "--sync", "time",
               "--detector", "mot", "--detections", str(rendered / "true_boxes.txt"))
    result = flyloc.localize(camera=rendered / "camera.yaml", telemetry=rendered / "telemetry.csv",
                             images=str(rendered / "frames" / "*.jpg"), frame_times=frame_times, sync="time",
                             detector="mot", detections=rendered / "true_boxes.txt")
    assert_same(result.to_dict()["targets"], load(path)["targets"])


def test_pixel_keywords_that_cannot_take_effect_name_the_keyword(rendered, paper_run):
    images = str(rendered / "frames" / "*.jpg")
    f = {"camera": rendered / "camera.yaml", "telemetry": rendered / "telemetry.csv", "images": images}
    cases = [({"video": str(rendered / "x.mp4")}, "images"),  # both
             ({"detector": "hog", "images": None, "detections": rendered / "true_boxes.txt"}, "detector"),
             ({"full_frame": True, "images": None, "detections": rendered / "true_boxes.txt"}, "full_frame"),
             ({"model": "m.onnx"}, "model"),  # not dnn
             ({"detector": "mot", "min_height_px": 40.0}, "min_height_px"),
             ({"detector": "mot"}, "detections"),  # nothing to replay
             ({"detections": rendered / "true_boxes.txt"}, "detections"),  # and the detector's own boxes
             ({"detector": "yolo"}, "detector"),
             ({"min_height_px": -5.0}, "min_height_px"),
             ({"frame_times": np.array([[1, 0.0]])}, "frame_times"),  # without sync='time'
             ({"fps": 10.0, "frame_times": np.array([[1, 0.0]]), "sync": "time"}, "fps"),
             ({"images": str(rendered / "none" / "*.jpg")}, "images"),  # no file matches
             ({"telemetry": None, "gps": paper_run / "gps.csv", "attitude": paper_run / "attitude.csv"}, "gps"),
             ({"time_offset_s": 0.5}, "time_offset_s")]  # poses by frame number
    for extra, field in cases:
        with pytest.raises(flyloc.InputError) as caught:
            flyloc.localize(**{**f, **extra})
        assert (caught.value.source, caught.value.line, caught.value.field) == ("localize", 0, field), extra


def test_geojson_kml_and_csv_are_the_cli_files(paper_run, tmp_path):
    out = {kind: tmp_path / f"r.{kind}" for kind in ("geojson", "kml", "csv")}
    run_cli("localize", "--camera", str(paper_run / "camera.yaml"), "--telemetry", str(paper_run / "telemetry.csv"),
            "--detections", str(paper_run / "detections.txt"), "--origin", "45,7,300", "--out", str(tmp_path / "r.json"),
            "--geojson", str(out["geojson"]), "--kml", str(out["kml"]), "--csv", str(out["csv"]), "--quiet")
    result = flyloc.localize(camera=paper_run / "camera.yaml", telemetry=paper_run / "telemetry.csv",
                             detections=paper_run / "detections.txt", origin=(45, 7, 300))
    assert result.to_geojson() == out["geojson"].read_text()
    assert result.to_kml() == out["kml"].read_text()
    assert result.to_csv() == out["csv"].read_text()
    # A result read back has no poses: GeoJSON still has the targets (the result's own origin).
    back = flyloc.Result.from_json(result.to_json())
    assert '"FeatureCollection"' in back.to_geojson()


def test_geojson_without_an_origin_is_an_input_error(rendered):
    result = flyloc.localize(camera=rendered / "camera.yaml", telemetry=rendered / "telemetry.csv",
                             images=str(rendered / "frames" / "*.jpg"), detector="mot",
                             detections=rendered / "true_boxes.txt")
    with pytest.raises(flyloc.InputError) as caught:
        result.to_geojson()
    assert "geodetic origin" in str(caught.value)
    assert result.to_csv().startswith("id,status,method,")


def test_the_report_has_the_frames_the_tracks_and_the_truth(rendered, tmp_path):
    images = str(rendered / "frames" / "*.jpg")
    result = flyloc.localize(camera=rendered / "camera.yaml", telemetry=rendered / "telemetry.csv", images=images)
    html = result.to_html(camera=rendered / "camera.yaml", images=images, truth=rendered / "truth.csv",
                          subtitle="from Python")
    assert html.startswith("<!DOCTYPE html>") and "from Python" in html
    assert "class='topdown'" in html
    assert html.count("data:image/jpeg;base64,") == 16  # a thumbnail per frame
    assert "depth error" in html  # the truth's errors
    # The CLI's report of the same run has the same frames and the same map.
    run_cli("localize", "--camera", str(rendered / "camera.yaml"), "--telemetry", str(rendered / "telemetry.csv"),
            "--images", images, "--truth", str(rendered / "truth.csv"), "--report", str(tmp_path / "cli.html"),
            "--out", str(tmp_path / "r.json"), "--quiet")
    cli_html = (tmp_path / "cli.html").read_text()
    topdown = lambda h: h[h.index("class='topdown'"):h.index("</svg>", h.index("class='topdown'"))]
    assert topdown(html) == topdown(cli_html)
    assert html.count("data:image/jpeg;base64,") == cli_html.count("data:image/jpeg;base64,")
    # Without the frames: the map and the residuals only; frames need the camera.
    assert "data:image/jpeg" not in result.to_html()
    with pytest.raises(flyloc.InputError) as caught:
        result.to_html(images=images)
    assert (caught.value.source, caught.value.field) == ("to_html", "camera")
