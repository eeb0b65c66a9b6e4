"""The package's surface: every public function documented, the result file read back as written,
the package importable as installed."""

import inspect
import pydoc

import flyloc
from conftest import run_cli


def test_every_public_name_has_a_docstring():
    for name in flyloc.__all__:
        obj = getattr(flyloc, name)
        assert inspect.getdoc(obj), name
    text = pydoc.render_doc(flyloc.localize, renderer=pydoc.plaintext)
    for keyword in ("camera", "telemetry", "detections", "method", "pixel_sigma", "Returns", "InputError"):
        assert keyword in text, keyword
    assert flyloc.__version__
    assert "auto" in flyloc.method_names() and "mle" in flyloc.method_names()


def test_read_result_gives_the_file_back(paper_run, tmp_path):
    out = tmp_path / "result.json"
    run_cli("localize", "--camera", str(paper_run / "camera.yaml"), "--telemetry", str(paper_run / "telemetry.csv"),
            "--detections", str(paper_run / "detections.txt"), "--origin", "45,7,300", "--out", str(out), "--quiet")
    result = flyloc.read_result(out)
    assert result.to_json() == out.read_text()
    assert result.origin == {"lat_deg": 45, "lon_deg": 7, "alt_m": 300}
    assert result.telemetry is None
    t = result.targets[0]
    assert t.ok and t.lat_deg is not None
    assert repr(t).startswith("Target(id=1, status='ok'")


def test_readers_shapes(paper_run):
    assert flyloc.read_detections(paper_run / "detections.txt").shape[1] == 7
    assert flyloc.read_truth(paper_run / "truth.csv").shape[1] == 9
    assert flyloc.read_frame_times(paper_run / "frames.csv").shape[1] == 2
    t = flyloc.read_telemetry(paper_run / "telemetry.csv")
    n = len(t["frame"])
    assert t["position"].shape == (n, 3) and t["R_world_cam"].shape == (n, 3, 3) and t["ypr_deg"].shape == (n, 3)
    assert t["origin"] is None and "agl_m" not in t
    c = flyloc.read_camera(paper_run / "camera.yaml")
    assert (c["width"], c["height"]) == (1280, 720)
