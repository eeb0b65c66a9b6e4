"""flyloc.simulate against `flyloc simulate`, flyloc.crlb against the theory of the bound, and the
evaluations against `flyloc eval ... --json`."""

import json

import numpy as np
import pytest

import flyloc
from conftest import run_cli


def test_simulate_gives_the_flight_the_cli_writes(tmp_path):
    run_cli("simulate", "--preset", "two-targets", "--seed", "7", "--pixel-sigma", "2", "--out", str(tmp_path / "r"),
            "--quiet")
    sim = flyloc.simulate("two-targets", seed=7, pixel_sigma=2.0)
    # The files hold shortest round-trip numbers: the readers give the simulator's doubles back.
    assert np.array_equal(sim["detections"], flyloc.read_detections(tmp_path / "r" / "detections.txt"))
    assert np.array_equal(sim["truth"], flyloc.read_truth(tmp_path / "r" / "truth.csv"))
    camera = flyloc.read_camera(tmp_path / "r" / "camera.yaml")
    assert {k: v for k, v in camera.items() if k != "distortion"} == {
        k: v for k, v in sim["camera"].items() if k != "distortion"}
    telemetry = flyloc.read_telemetry(tmp_path / "r" / "telemetry.csv")
    assert np.array_equal(telemetry["frame"], sim["telemetry"]["frame"])
    assert np.array_equal(telemetry["position"], sim["telemetry"]["position"])
    # Rotations go through a quaternion in the file.
    assert np.allclose(telemetry["R_world_cam"], sim["telemetry"]["R_world_cam"], rtol=0, atol=1e-15 * 10)
    assert json.loads((tmp_path / "r" / "scenario.json").read_text()) == sim["scenario"]
    assert sim["false_detections"].shape == (0, 2)
    assert set(sim["detections"][:, 1]) == {1.0, 2.0}
    # Every target at every frame in the truth.
    assert len(sim["truth"]) == 2 * len(sim["true_telemetry"]["frame"])


def test_simulate_from_a_scenario_dict_and_its_checks():
    base = flyloc.simulate("paper", seed=4)
    again = flyloc.simulate(scenario=base["scenario"])
    assert np.array_equal(again["detections"], base["detections"])
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.simulate("paper", pixel_sigma=-1.0)
    assert (caught.value.source, caught.value.field) == ("simulate", "pixel_sigma")
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.simulate("nope")
    assert caught.value.field == "preset"
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.simulate(scenario={"flight": {"num_frames": 1}})
    assert caught.value.source == "<scenario>" and "num_frames" in str(caught.value)
    assert "paper" in flyloc.preset_names()


def truth_at_last(sim, target=1):
    truth = sim["truth"]
    frames = sim["detections"][sim["detections"][:, 1] == target, 0]
    row = truth[(truth[:, 0] == frames.max()) & (truth[:, 1] == target)][0]
    return row[3:6], row[6:9]


def bound(sim, **kw):
    p, v = truth_at_last(sim)
    return flyloc.crlb(camera=sim["camera"], telemetry=sim["true_telemetry"], detections=sim["detections"],
                       position=p, velocity=v, **kw)


def test_crlb_is_a_covariance_and_scales_with_the_pixel_noise():
    sim = flyloc.simulate("paper-45", seed=1)
    c3 = bound(sim)
    assert c3.shape == (6, 6)
    assert np.allclose(c3, c3.T, rtol=1e-9, atol=0)
    assert np.all(np.linalg.eigvalsh((c3 + c3.T) / 2) > 0)
    # The information is a sum of J^T Sigma^-1 J with Sigma proportional to sigma^2: the bound
    # scales with sigma^2 exactly.
    c6 = bound(sim, pixel_sigma=6.0)
    assert np.allclose(c6, 4.0 * c3, rtol=1e-9, atol=0)


def test_crlb_of_fewer_frames_is_larger():
    # Information adds up over frames: dropping frames can only grow the bound (Loewner order).
    sim = flyloc.simulate("paper-45", seed=1)
    frames = sorted(set(sim["detections"][:, 0].astype(int)))
    every = bound(sim)
    some = bound(sim, frames=frames[::3] + [frames[-1]])
    scale = np.sqrt(np.outer(np.diag(some), np.diag(some)))
    assert np.min(np.linalg.eigvalsh((some - every) / scale)) > -1e-9
    assert np.trace(some[:3, :3]) > np.trace(every[:3, :3])


def test_crlb_is_singular_at_constant_drone_velocity_without_a_cue():
    # The paper's depth ambiguity (sec. 3.4): bearings from a camera at constant velocity cannot
    # range a target at constant velocity.
    sim = flyloc.simulate("constant-speed", seed=1)
    assert bound(sim) is None
    # The upright-object model's bound with the box sizes and the ground cue is regular.
    upright = bound(sim, method="ground", height_m=1.7, agl_m=1.5)
    assert upright is not None and np.all(np.linalg.eigvalsh((upright + upright.T) / 2) > 0)


def test_crlb_checks_its_keywords():
    sim = flyloc.simulate("two-targets", seed=1)
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.crlb(camera=sim["camera"], telemetry=sim["telemetry"], detections=sim["detections"],
                    position=[0, 0, 0], velocity=[0, 0, 0])
    assert (caught.value.source, caught.value.field) == ("crlb", "target")
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.crlb(camera=sim["camera"], telemetry=sim["telemetry"], detections=sim["detections"],
                    position=[0, 0, 0], velocity=[0, 0, 0], target=1, method="static")
    assert caught.value.field == "height_m"


def test_eval_families_is_the_cli_table():
    name = flyloc.family_names()[0]
    calls = []
    table = flyloc.eval_families([name], trials=2, seed=3, progress=lambda done, total: calls.append((done, total)))
    cli = json.loads(run_cli("eval", "families", "--families", name, "--trials", "2", "--seed", "3", "--json").stdout)
    assert table == cli
    assert calls == [(1, 2), (2, 2)]
    (family,) = table["families"]
    assert family["name"] == name
    for m in family["methods"]:
        assert m["trials"] == 2
        assert m["ok"] + m["unobservable"] + m["insufficient"] + m["failed"] == 2
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.eval_families(["nope"], trials=1)
    assert (caught.value.source, caught.value.field) == ("eval_families", "families")


def test_eval_tables_do_not_depend_on_the_thread_count():
    names = flyloc.family_names()[:2]
    one = flyloc.eval_families(names, trials=3, seed=4, threads=1)
    assert flyloc.eval_families(names, trials=3, seed=4, threads=2) == one
    assert flyloc.eval_paper(trials=2, seed=5, threads=1) == flyloc.eval_paper(trials=2, seed=5, threads=2)
    for call in (lambda: flyloc.eval_families(names, trials=1, threads=-1), lambda: flyloc.eval_paper(trials=1, threads=-1)):
        with pytest.raises(flyloc.InputError) as caught:
            call()
        assert caught.value.field == "threads"


def test_eval_paper_is_the_cli_table():
    table = flyloc.eval_paper(trials=1, seed=2)
    cli = json.loads(run_cli("eval", "paper", "--trials", "1", "--seed", "2", "--json").stdout)
    assert table == cli
    with pytest.raises(flyloc.InputError) as caught:
        flyloc.eval_paper(trials=0)
    assert caught.value.field == "trials"
