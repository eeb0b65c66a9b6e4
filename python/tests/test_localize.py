"""flyloc.localize against `flyloc localize`: the same files give the same result JSON, numpy data
gives the result the files give, and Target mirrors the result JSON's fields."""

import math
from pathlib import Path

import numpy as np
import pytest

import flyloc
from conftest import CUAV_TLOG, P4_RTK, assert_same, load, run_cli


def cli_result(tmp_path: Path, *args: str) -> Path:
    out = tmp_path / "result.json"
    run_cli("localize", *args, "--out", str(out), "--quiet")
    return out


def files(run: Path) -> dict:
    return {"camera": run / "camera.yaml", "detections": run / "detections.txt"}


# (CLI flags, the same as flyloc.localize keywords), on the paper-45 flight's files.
CASES = {
    "telemetry auto": (["--telemetry", "telemetry.csv"], {"telemetry": "telemetry.csv"}),
    "telemetry mle, origin": (["--telemetry", "telemetry.csv", "--method", "mle", "--origin", "45,7,300"],
                              {"telemetry": "telemetry.csv", "method": "mle", "origin": (45, 7, 300)}),
    "paper method, pixel sigma": (["--telemetry", "telemetry.csv", "--method", "paper", "--pixel-sigma", "2"],
                                  {"telemetry": "telemetry.csv", "method": "paper", "pixel_sigma": 2.0}),
    "cues and loss": (["--telemetry", "telemetry.csv", "--method", "ground", "--agl-m", "1.5", "--size-prior-m",
                       "1.7,0.1", "--loss", "huber", "--loss-scale", "3", "--at-frame", "30"],
                      {"telemetry": "telemetry.csv", "method": "ground", "agl_m": 1.5, "size_prior_m": (1.7, 0.1),
                       "loss": "huber", "loss_scale": 3.0, "at_frame": 30}),
    "auto options": (["--telemetry", "telemetry.csv", "--speed-sigma-mps", "1", "--velocity-change-sigma-mps", "0",
                      "--no-manoeuvre-windows", "--max-range-sigma", "0.5"],
                     {"telemetry": "telemetry.csv", "speed_sigma_mps": 1.0, "velocity_change_sigma_mps": 0.0,
                      "manoeuvre_windows": False, "max_range_sigma_ratio": 0.5}),
    "frames": (["--telemetry", "telemetry.csv", "--method", "mle", "--frames", "1,5,10,20,30,40"],
               {"telemetry": "telemetry.csv", "method": "mle", "frames": [1, 5, 10, 20, 30, 40]}),
    "streams": (["--gps", "gps.csv", "--attitude", "attitude.csv", "--frame-times", "frames.csv"],
                {"gps": "gps.csv", "attitude": "attitude.csv", "frame_times": "frames.csv"}),
    "telemetry by time, fps": (["--telemetry", "telemetry.csv", "--sync", "time", "--fps", "5"],
                               {"telemetry": "telemetry.csv", "sync": "time", "fps": 5.0}),
    "baselines": (["--baselines", "baselines.csv", "--method", "mle"], {"baselines": "baselines.csv", "method": "mle"}),
    # Flight logs as the pose source: the paper flight's detections posed from real logs (the
    # answer means nothing; the CLI and the module must agree on it and on its pose notes).
    "dji srt, gimbal, agl from log": (["--dji-srt", str(P4_RTK), "--frame-times", "frames.csv", "--agl-from-log"],
                                      {"dji_srt": P4_RTK, "frame_times": "frames.csv", "agl_from_log": True}),
    "dji srt, mount": (["--dji-srt", str(P4_RTK), "--frame-times", "frames.csv", "--camera-attitude", "mount",
                        "--camera-mount", "0,-20,0", "--method", "static"],
                       {"dji_srt": P4_RTK, "frame_times": "frames.csv", "camera_attitude": "mount",
                        "camera_mount": (0, -20, 0), "method": "static"}),
    "tlog, boot clock, offset": (["--tlog", str(CUAV_TLOG), "--tlog-clock", "boot", "--camera-mount", "0,-90,0",
                                  "--frame-times", "frames.csv", "--time-offset-s=-100"],
                                 {"tlog": CUAV_TLOG, "tlog_clock": "boot", "camera_mount": (0, -90, 0),
                                  "frame_times": "frames.csv", "time_offset_s": -100.0}),
}


def in_run(run: Path, value):
    return str(run / value) if isinstance(value, str) and value.endswith(".csv") else value


@pytest.mark.parametrize("case", sorted(CASES))
def test_result_equals_the_cli_result(paper_run, tmp_path, case):
    flags, keywords = CASES[case]
    flags = [str(paper_run / f) if f.endswith(".csv") else f for f in flags]
    path = cli_result(tmp_path, "--camera", str(paper_run / "camera.yaml"), "--detections",
                      str(paper_run / "detections.txt"), *flags)
    result = flyloc.localize(camera=str(paper_run / "camera.yaml"), detections=str(paper_run / "detections.txt"),
                             **{k: in_run(paper_run, v) for k, v in keywords.items()})
    expected = load(path)
    assert_same(result.to_dict(), expected)
    # The same writer on the same inputs: the same bytes.
    assert result.to_json() == path.read_text()
    assert len(result.targets) == len(expected["targets"]) >= 1
    for target, j in zip(result.targets, expected["targets"]):
        check_target_mirrors_json(target, j)


def check_target_mirrors_json(t: flyloc.Target, j: dict) -> None:
    assert (t.id, t.status, t.message, t.method, t.frame, t.time_s) == (
        j["id"], j["status"], j["message"], j["method"], j["frame"], j["time_s"])
    assert t.ok == (j["status"] == "ok")
    assert (t.frames_used, t.iterations, t.cost, t.detections, t.model, t.cues, t.size_m, t.rejected_frames,
            t.fit, t.covariance_first_order) == (
        j["frames_used"], j["iterations"], j["cost"], j["detections"], j["model"], j["cues"], j["size_m"],
        j["rejected_frames"], j["fit"], j["covariance_first_order"])
    assert t.turn_rate_deg_s == j.get("turn_rate_deg_s")
    assert (t.lat_deg, t.lon_deg, t.alt_m) == (j.get("lat_deg"), j.get("lon_deg"), j.get("alt_m"))
    if not t.ok:
        assert t.position is None and t.velocity is None and t.position_cov is None and t.state_cov is None
        assert t.range_m is None and j["position_m"] is None
        return
    assert t.range_m == j["range_m"]
    assert t.position.shape == (3,) and t.velocity.shape == (3,)
    assert t.position.tolist() == j["position_m"] and t.velocity.tolist() == j["velocity_mps"]
    assert t.position_cov.shape == (3, 3) and t.position_cov.tolist() == j["position_cov_m2"]
    assert t.state_cov.shape == (6, 6) and t.state_cov.tolist() == j["state_cov"]
    assert t.velocity_cov.tolist() == [row[3:] for row in j["state_cov"][3:]]


def test_the_paper_target_is_localized_near_its_truth(paper_run):
    # Not a regression number: the truth must lie inside the estimate's 99.9 % ellipsoid.
    result = flyloc.localize(**files(paper_run), telemetry=paper_run / "telemetry.csv")
    t = result.target(1)
    assert t.ok, t.message
    truth = flyloc.read_truth(paper_run / "truth.csv")
    row = truth[(truth[:, 0] == t.frame) & (truth[:, 1] == 1)][0]
    e = t.position - row[3:6]
    chi2_3dof_999 = 16.266  # 99.9 % quantile of chi-square with 3 degrees of freedom
    assert e @ np.linalg.solve(t.position_cov, e) < chi2_3dof_999
    assert result.assumptions["method"] == "auto" and result.assumptions["pixel_sigma_px"] == 3.0
    # The poses used, one per frame with a detection.
    assert set(result.telemetry["frame"].tolist()) >= set(t.frames_used)


def without_sources(result: flyloc.Result) -> dict:
    d = result.to_dict()
    d["assumptions"].pop("sources")
    return d


def test_numpy_inputs_give_the_result_of_the_files(paper_run, tmp_path):
    by_files = flyloc.localize(**files(paper_run), telemetry=paper_run / "telemetry.csv", origin=(45, 7, 300))
    camera = flyloc.read_camera(paper_run / "camera.yaml")
    telemetry = flyloc.read_telemetry(paper_run / "telemetry.csv", origin=(45, 7, 300))
    detections = flyloc.read_detections(paper_run / "detections.txt")
    by_arrays = flyloc.localize(camera=camera, telemetry=telemetry, detections=detections)
    # Exactly: the arrays hold the doubles the readers made.
    assert without_sources(by_arrays) == without_sources(by_files)
    assert by_arrays.assumptions["sources"] == [{"role": "camera", "name": "<camera>"},
                                                {"role": "telemetry", "name": "<telemetry>"},
                                                {"role": "detections", "name": "<detections>"}]
    assert by_arrays.targets[0].lat_deg is not None  # the origin travelled in the dict


def test_telemetry_array_gives_the_result_of_its_csv(paper_run, tmp_path):
    # An (N, 8) array frame, time_s, x, y, z, yaw, pitch, roll, and the same numbers as a telemetry
    # file with those columns (Python's repr is the shortest round-trip form, as the C++ reader
    # parses it): the same rotations from the same angles, so the same result.
    t = flyloc.read_telemetry(paper_run / "telemetry.csv")
    array = np.column_stack([t["frame"], t["time_s"], t["position"], t["ypr_deg"]])
    csv = tmp_path / "ypr.csv"
    csv.write_text("frame,time_s,x_m,y_m,z_m,yaw_deg,pitch_deg,roll_deg\n" +
                   "".join(f"{int(r[0])}," + ",".join(repr(float(v)) for v in r[1:]) + "\n" for r in array))
    cli = load(cli_result(tmp_path, "--camera", str(paper_run / "camera.yaml"), "--telemetry", str(csv),
                          "--detections", str(paper_run / "detections.txt")))
    result = flyloc.localize(**files(paper_run), telemetry=array)
    cli["assumptions"].pop("sources")
    assert without_sources(result) == cli
    # And within rounding of the quaternion file's result.
    assert_same(without_sources(result), without_sources(flyloc.localize(**files(paper_run),
                                                                         telemetry=paper_run / "telemetry.csv")),
                rel=1e-9)


def test_telemetry_columns_with_quaternions_give_the_result_of_the_file(paper_run, tmp_path):
    # The file's own columns: a dict with quaternion (N, 4) is read as the reader reads qw..qz.
    header = (paper_run / "telemetry.csv").read_text().splitlines()[0].split(",")
    rows = np.loadtxt(paper_run / "telemetry.csv", delimiter=",", skiprows=1)
    col = {name: rows[:, i] for i, name in enumerate(header)}
    telemetry = {"frame": col["frame"], "time_s": col["time_s"],
                 "position": np.column_stack([col["x_m"], col["y_m"], col["z_m"]]),
                 "quaternion": np.column_stack([col["qw"], col["qx"], col["qy"], col["qz"]]),
                 "agl_m": col["z_m"]}  # the camera's height above flat ground at z = 0
    csv = tmp_path / "with_agl.csv"
    csv.write_text("\n".join([",".join(header + ["agl_m"])] +
                               [line + f",{z!r}" for line, z in zip((paper_run / "telemetry.csv").read_text()
                                                                     .splitlines()[1:], col["z_m"].tolist())]) + "\n")
    by_file = flyloc.localize(**files(paper_run), telemetry=csv)
    by_dict = flyloc.localize(**files(paper_run), telemetry=telemetry)
    assert without_sources(by_dict) == without_sources(by_file)
    assert by_dict.assumptions["ground"] == "telemetry"
    with pytest.raises(flyloc.InputError) as caught:  # the height given twice
        flyloc.localize(**files(paper_run), telemetry=telemetry, agl_m=1.5)
    assert caught.value.field == "agl_m"


def test_stream_arrays_give_the_result_of_the_stream_files(paper_run):
    by_files = flyloc.localize(**files(paper_run), gps=paper_run / "gps.csv", attitude=paper_run / "attitude.csv",
                               frame_times=paper_run / "frames.csv")
    gps = np.loadtxt(paper_run / "gps.csv", delimiter=",", skiprows=1, usecols=(0, 1, 2, 3))
    attitude = np.loadtxt(paper_run / "attitude.csv", delimiter=",", skiprows=1, usecols=(0, 1, 2, 3, 4))
    frames = np.loadtxt(paper_run / "frames.csv", delimiter=",", skiprows=1)
    by_arrays = flyloc.localize(camera=flyloc.read_camera(paper_run / "camera.yaml"),
                                detections=flyloc.read_detections(paper_run / "detections.txt"),
                                gps=gps, attitude=attitude, frame_times=frames)
    assert without_sources(by_arrays) == without_sources(by_files)
    assert [s["name"] for s in by_arrays.assumptions["sources"]] == [
        "<camera>", "<gps>", "<attitude>", "<frame_times>", "<detections>"]


def test_simulated_arrays_localize_like_the_simulated_files(paper_run):
    # flyloc.simulate gives the flight `flyloc simulate` wrote; localized from memory (exact
    # rotations) it answers as from the files (rotations through quaternions) up to rounding.
    sim = flyloc.simulate("paper-45", seed=3)
    from_memory = flyloc.localize(camera=sim["camera"], telemetry=sim["telemetry"], detections=sim["detections"])
    from_files = flyloc.localize(**files(paper_run), telemetry=paper_run / "telemetry.csv")
    assert_same(without_sources(from_memory), without_sources(from_files), rel=1e-9)


def test_several_targets_and_one_target(two_targets_run):
    f = files(two_targets_run)
    every = flyloc.localize(**f, telemetry=two_targets_run / "telemetry.csv", method="mle")
    assert [t.id for t in every.targets] == [1, 2]
    one = flyloc.localize(**f, telemetry=two_targets_run / "telemetry.csv", method="mle", target=2)
    assert [t.id for t in one.targets] == [2]
    assert one.targets[0].json == every.targets[1].json
    with pytest.raises(KeyError):
        every.target(3)


def test_an_unobservable_target_is_a_status_not_an_exception(tmp_path):
    # The drone at constant velocity: the paper's depth ambiguity (sec. 3.4), for mle.
    sim = flyloc.simulate("constant-speed", seed=1)
    result = flyloc.localize(camera=sim["camera"], telemetry=sim["telemetry"], detections=sim["detections"],
                             method="mle")
    t = result.targets[0]
    assert t.status == "unobservable" and "constant velocity" in t.message
    assert t.position is None and t.position_cov is None and not t.ok
    assert math.isfinite(t.time_s)
