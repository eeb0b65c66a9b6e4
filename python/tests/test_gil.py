"""The library's long calls release the GIL: a Python thread keeps running while they run.

A counting thread runs beside the main thread, and the counter is read just before and just after
the extension's function (flyloc._flyloc.X, wrapped for the test). The main thread holds the GIL
between the two reads unless the call releases it: the switch interval is set far beyond the
test's length, so the interpreter never takes the GIL from it, and the counting thread cannot run
a bytecode meanwhile. No timing enters the assertions beyond "advanced at all". The inputs are
files, not arrays: numpy releases the GIL itself while it casts or copies an array, which would
hide a call that does not."""

import sys
import threading
import time

import pytest

import flyloc
from flyloc import _flyloc


class CountingThread:
    def __init__(self):
        self.count = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def _run(self):
        while not self._stop.is_set():
            self.count += 1
            if self.count % 1000 == 0:
                time.sleep(1e-4)  # hands the GIL back to the main thread now and then

    def __enter__(self):
        self._previous = sys.getswitchinterval()
        sys.setswitchinterval(1000.0)
        self._thread.start()
        while self.count == 0:
            time.sleep(1e-3)
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        sys.setswitchinterval(self._previous)

    def advanced_during(self, call, *args, **kwargs):
        """(call's result, whether the count advanced while it ran)."""
        before = self.count
        out = call(*args, **kwargs)
        return out, self.count > before


@pytest.fixture
def measured(monkeypatch):
    """measured(name, call, attempts): whether the thread advanced during _flyloc.<name> in any
    of `attempts` runs of call()."""
    def run(name, call, attempts):
        seen = []
        real = getattr(_flyloc, name)

        def wrapper(**kwargs):
            out, advanced = counter.advanced_during(real, **kwargs)
            seen.append(advanced)
            return out

        monkeypatch.setattr(_flyloc, name, wrapper)
        with CountingThread() as counter:
            for _ in range(attempts):
                call()
                if any(seen):
                    break
        assert seen, f"flyloc did not call _flyloc.{name}"
        return any(seen)
    return run


def test_a_python_thread_runs_during_an_eval(measured):
    assert measured("eval_families", lambda: flyloc.eval_families(["constant-speed"], trials=4), attempts=10)


def test_a_python_thread_runs_during_localize(measured, paper_run):
    call = lambda: flyloc.localize(camera=paper_run / "camera.yaml", telemetry=paper_run / "telemetry.csv",
                                   detections=paper_run / "detections.txt")
    assert measured("localize", call, attempts=50)


def test_a_python_thread_runs_during_simulate(measured):
    long_flight = flyloc.simulate("paper")["scenario"]
    long_flight["flight"]["num_frames"] = 20000  # long enough for the thread to be scheduled
    assert measured("simulate", lambda: flyloc.simulate(scenario=long_flight), attempts=20)


def test_the_check_sees_a_call_that_holds_the_gil():
    # The control: a pure-Python call of about the same length never lets the thread run.
    def busy():
        x = 0
        for i in range(200000):
            x += i
        return x

    with CountingThread() as counter:
        assert not any(counter.advanced_during(busy)[1] for _ in range(5))


def test_two_threads_localize_at_once_and_agree_with_one():
    sim = flyloc.simulate("two-targets", seed=2)
    args = {"camera": sim["camera"], "telemetry": sim["telemetry"], "detections": sim["detections"]}
    alone = {m: flyloc.localize(**args, method=m).to_json() for m in ("auto", "mle")}
    results = [None] * 4

    def work(i):
        results[i] = flyloc.localize(**args, method="auto" if i % 2 == 0 else "mle").to_json()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0] == results[2] == alone["auto"]
    assert results[1] == results[3] == alone["mle"]


def test_a_python_thread_runs_during_a_session_push(rendered):
    # A frame pushed to a Session is detected (HOG, the whole frame) with the GIL released.
    s = flyloc.Session(camera=rendered / "camera.yaml", telemetry=rendered / "telemetry.csv")
    images = sorted((rendered / "frames").glob("*.jpg"))[:5]
    seen = []
    with CountingThread() as counter:
        for k, path in enumerate(images, start=1):
            image = flyloc.read_image(path)
            seen.append(counter.advanced_during(s._s.push_frame, image, k, (k - 1) / 5.0)[1])
            if any(seen):
                break
    assert any(seen)
