"""flyloc: position, velocity and an honest error bar for a moving object seen by one camera on a
flying drone (Yow & Kim 2020, corrected and extended).

The functions here call the C++ library (the compiled ``flyloc._flyloc``); they take file paths or
numpy arrays and return plain Python objects and numpy arrays. A walk-through: docs/python.md.

- Readers of the fixed formats (docs/formats.md): :func:`read_camera`, :func:`read_telemetry`,
  :func:`read_detections`, :func:`read_truth`, :func:`read_frame_times`, :func:`read_result`.
- :func:`localize`: what ``flyloc localize`` does, returning a :class:`Result` whose
  :meth:`Result.to_json` is the result file the command writes.
- :class:`Session`: the same run frame by frame, for a live camera: poses, images or detections
  pushed as they arrive, each push answering with ``flyloc localize --stream``'s estimate lines.
- :func:`simulate`: what ``flyloc simulate`` simulates, as arrays.
- :func:`crlb`: the Cramer-Rao bound of a target's state on its observations.
- :func:`eval_families`, :func:`eval_paper`: the evaluations of ``flyloc eval``, as dicts.

Bad input raises :class:`InputError` (a ``ValueError``) naming the file or argument, the line or
row, and the field. The long calls release the GIL: other Python threads run meanwhile.

Conventions (docs/notation.md): world = local ENU (x east, y north, z up), metres; camera = OpenCV
optical (x right, y down, z forward); pixels with (0, 0) at the centre of the top-left pixel.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _flyloc
from ._flyloc import InputError

__version__: str = _flyloc.__version__

__all__ = [
    "InputError",
    "Result",
    "Session",
    "Target",
    "crlb",
    "eval_families",
    "eval_paper",
    "family_names",
    "localize",
    "method_names",
    "preset_names",
    "read_camera",
    "read_detections",
    "read_frame_times",
    "read_image",
    "read_result",
    "read_telemetry",
    "read_truth",
    "simulate",
]

PathLike = Union[str, "os.PathLike[str]"]
#: A camera: a camera file (OpenCV YAML or the paper's model), or a dict
#: ``{width, height, fx, fy, cx, cy[, distortion]}`` as :func:`read_camera` returns it.
CameraArg = Union[PathLike, Mapping[str, Any]]
#: Telemetry, one camera pose per frame: a telemetry file, a dict as :func:`read_telemetry`
#: returns it, or an (N, 8) array ``frame, time_s, x_m, y_m, z_m, yaw_deg, pitch_deg, roll_deg``.
TelemetryArg = Union[PathLike, Mapping[str, Any], np.ndarray]
#: Detections: a MOT file, or an (N, 7) array ``frame, id, left, top, width, height, conf``
#: (N, 6 without conf; N, 10 as MOT rows), pixels.
DetectionsArg = Union[PathLike, np.ndarray, Sequence[Sequence[float]]]
Geodetic = Tuple[float, float, float]


def _input_error(source: str, line: int, field: str, message: str) -> InputError:
    """An InputError as the library makes them (what() = 'source:line: 'field': message')."""
    text = source + (f":{line}" if line > 0 else "")
    text = (text + ": " if text else "") + (f"'{field}': " if field else "") + message
    error = InputError(text)
    error.source, error.line, error.field = source, line, field
    return error


def _path_or(value: Any) -> Any:
    """A path as str (the extension reads it), anything else unchanged."""
    return os.fspath(value) if isinstance(value, (str, os.PathLike)) else value


def _telemetry_arg(value: Any, keyword: str = "telemetry") -> Any:
    if value is None or isinstance(value, (str, os.PathLike)):
        return _path_or(value)
    if isinstance(value, Mapping):
        return dict(value)
    array = np.asarray(value, dtype=float)
    if array.ndim != 2 or array.shape[1] != 8:
        raise _input_error(f"<{keyword}>", 0, "",
                           "must be a telemetry file's path, a dict as read_telemetry returns, or an (N, 8) "
                           f"array frame, time_s, x_m, y_m, z_m, yaw_deg, pitch_deg, roll_deg; not shape {array.shape}")
    return {"frame": array[:, 0], "time_s": array[:, 1], "position": array[:, 2:5], "ypr_deg": array[:, 5:8]}


def _array_or_path(value: Any) -> Any:
    if value is None or isinstance(value, (str, os.PathLike)):
        return _path_or(value)
    return np.asarray(value, dtype=float)


def _matrix(value: Any) -> Optional[np.ndarray]:
    return None if value is None else np.array(value, dtype=float)


@dataclass(eq=False)
class Target:
    """The estimate of one target, as one entry of the result JSON's ``targets``
    (docs/formats.md, "Result JSON"). World frame ENU, metres, seconds.

    When ``status`` is not ``"ok"`` the state is not a number anyone should use: ``position``,
    ``velocity``, the covariances and ``range_m`` are None.
    """

    id: int  #: target id (the detections' id)
    status: str  #: "ok", "unobservable", "insufficient" or "failed"
    message: str  #: a sentence a user can read, always set
    method: str  #: the estimator ("auto", "mle", "paper", ...)
    frame: int  #: the reference frame: the state is given at its time
    time_s: float  #: the reference time, s
    position: Optional[np.ndarray]  #: (3,) position at time_s, m (JSON position_m)
    velocity: Optional[np.ndarray]  #: (3,) velocity, m/s (JSON velocity_mps)
    position_cov: Optional[np.ndarray]  #: (3, 3) covariance of position, m^2 (JSON position_cov_m2)
    velocity_cov: Optional[np.ndarray]  #: (3, 3) covariance of velocity, m^2/s^2 (state_cov's lower block)
    state_cov: Optional[np.ndarray]  #: (6, 6) covariance of (position, velocity)
    range_m: Optional[float]  #: distance from the camera at the reference frame, m
    frames_used: List[int]  #: the frames the estimate used
    lat_deg: Optional[float]  #: position in WGS84, when the world origin is known
    lon_deg: Optional[float]
    alt_m: Optional[float]
    iterations: int  #: iterations of an iterative method, else 0
    cost: float  #: final 0.5 x sum of squared whitened residuals (likelihood methods), else 0
    detections: int  #: detections of this id that had a pose
    model: str  #: "static", "constant_velocity", "ground_constant_velocity" or "ground_constant_turn"
    cues: Dict[str, float]  #: each cue of the likelihood and its share of the information
    size_m: Optional[Dict[str, float]]  #: {"value", "sigma"}: the object's height, when estimated
    turn_rate_deg_s: Optional[Dict[str, float]]  #: {"value", "sigma"}, model ground_constant_turn only
    rejected_frames: List[int]  #: frames the robust fit left out
    fit: Optional[Dict[str, Any]]  #: the chi-square test of the residuals {chi2, dof, p_value, noise_scale, loss}
    covariance_first_order: bool  #: True: the covariance is a first-order guess (paper, stereo, parallel, linear)
    json: Dict[str, Any]  #: this target's object of the result JSON, as parsed

    @property
    def ok(self) -> bool:
        """True when the status is "ok" (the state and its covariance are meaningful)."""
        return self.status == "ok"

    @classmethod
    def from_json(cls, j: Mapping[str, Any]) -> "Target":
        """A target from its object of a result JSON (keys of later versions may be absent)."""
        state_cov = _matrix(j.get("state_cov"))
        position_cov = _matrix(j.get("position_cov_m2"))
        return cls(
            id=int(j["id"]), status=j["status"], message=j["message"], method=j["method"],
            frame=int(j["frame"]), time_s=float(j["time_s"]),
            position=_matrix(j.get("position_m")), velocity=_matrix(j.get("velocity_mps")),
            position_cov=position_cov,
            velocity_cov=None if state_cov is None else state_cov[3:, 3:].copy(),
            state_cov=state_cov, range_m=j.get("range_m"), frames_used=list(j.get("frames_used", [])),
            lat_deg=j.get("lat_deg"), lon_deg=j.get("lon_deg"), alt_m=j.get("alt_m"),
            iterations=int(j.get("iterations", 0)), cost=float(j.get("cost", 0.0)),
            detections=int(j.get("detections", 0)), model=j.get("model") or "constant_velocity",
            cues=dict(j.get("cues") or {}), size_m=j.get("size_m"), turn_rate_deg_s=j.get("turn_rate_deg_s"),
            rejected_frames=list(j.get("rejected_frames", [])), fit=j.get("fit"),
            covariance_first_order=bool(j.get("covariance_first_order", False)), json=dict(j))

    def __repr__(self) -> str:
        if not self.ok:
            return f"Target(id={self.id}, status={self.status!r}, message={self.message!r})"
        return (f"Target(id={self.id}, status='ok', method={self.method!r}, model={self.model!r}, frame={self.frame}, "
                f"position={np.array2string(self.position, precision=2)}, range_m={self.range_m:.2f})")


@dataclass(eq=False)
class Result:
    """A localization result (result JSON schema ``flyloc.localization/1``, docs/formats.md).

    ``to_json()`` is the text ``flyloc localize --out`` writes for the same inputs (the library's
    writer), so a result can be saved, reported (``flyloc report``) and read back.
    """

    targets: List[Target]  #: one per target id, ordered by id
    origin: Optional[Dict[str, float]]  #: {lat_deg, lon_deg, alt_m} of the world origin, when known
    assumptions: Optional[Dict[str, Any]]  #: what the run assumed: method, pixel noise, sources, ...
    telemetry: Optional[Dict[str, Any]]  #: localize only: the camera pose used for each frame (read_telemetry's dict)
    text: str  #: the result JSON
    tracks: Optional[np.ndarray] = None  #: localize only: the detections localized, (N, 7), ids = target ids
    raw_detections: Optional[np.ndarray] = None  #: localize on pixels: every detector box, (N, 7), id -1

    @classmethod
    def from_json(cls, text: str, telemetry: Optional[Dict[str, Any]] = None) -> "Result":
        """A result from result JSON text."""
        j = json.loads(text)
        return cls(targets=[Target.from_json(t) for t in j["targets"]], origin=j.get("origin"),
                   assumptions=j.get("assumptions"), telemetry=telemetry, text=text)

    def to_json(self) -> str:
        """The result JSON text (deterministic: the same inputs give the same bytes)."""
        return self.text

    def to_dict(self) -> Dict[str, Any]:
        """The result JSON, parsed."""
        return json.loads(self.text)

    def to_geojson(self) -> str:
        """The result as RFC 7946 GeoJSON text, what ``flyloc localize --geojson`` writes: each
        answered target's point, 95 % horizontal ellipse and track, the drone's path (from
        ``telemetry``). Needs a geodetic origin (the result's, or the telemetry's); InputError
        otherwise."""
        return _flyloc.result_output("geojson", self.text, self.telemetry)

    def to_kml(self) -> str:
        """The result as KML 2.2 text (``--kml``); needs a geodetic origin as to_geojson."""
        return _flyloc.result_output("kml", self.text, self.telemetry)

    def to_csv(self) -> str:
        """One row per target (``--csv``; docs/formats.md)."""
        return _flyloc.result_output("csv", self.text, None)

    def to_html(self, *, camera: Optional[CameraArg] = None, video: Optional[PathLike] = None,
                images: Optional[str] = None, fps: Optional[float] = None, truth: Optional[PathLike] = None,
                title: Optional[str] = None, subtitle: Optional[str] = None) -> str:
        """The localization report (docs/report.md), the HTML ``flyloc localize --report`` writes:
        the map with each target's estimate, ellipse and track, the residuals, and with ``camera``
        and ``video`` or ``images`` (fps for images, default 5) the frames with the tracks' and
        the detector's boxes; ``truth`` (a truth file) adds the errors. Self-contained; write it
        to a file and open it in a browser."""
        return _flyloc.report_html(
            text=self.text, telemetry=self.telemetry, camera=_path_or(camera), tracks=self.tracks,
            raw_detections=self.raw_detections, video=None if video is None else os.fspath(video),
            images=None if images is None else os.fspath(images), fps=fps,
            truth=None if truth is None else os.fspath(truth), title=title, subtitle=subtitle)

    def target(self, id: int) -> Target:
        """The target with this id; KeyError if there is none."""
        for t in self.targets:
            if t.id == id:
                return t
        raise KeyError(id)

    def __repr__(self) -> str:
        return f"Result({len(self.targets)} targets: {self.targets!r})"


def read_image(path: PathLike) -> np.ndarray:
    """Reads an image file (PNG, JPEG, ... as OpenCV decodes them) as an (H, W, 3) uint8 array of
    BGR pixels: what :meth:`Session.push_frame` takes, without an image library in Python."""
    return _flyloc.read_image(os.fspath(path))


def read_camera(path: PathLike) -> Dict[str, Any]:
    """Reads a camera file (OpenCV YAML or the paper's ``R_px`` model; docs/formats.md).

    Returns ``{"width", "height", "fx", "fy", "cx", "cy", "distortion"}`` (pixels; distortion in
    OpenCV's order as an array, empty for none): what :func:`localize` accepts as ``camera``.
    """
    return _flyloc.read_camera(os.fspath(path))


def read_telemetry(path: PathLike, origin: Optional[Geodetic] = None) -> Dict[str, Any]:
    """Reads a telemetry file (one camera pose per frame; docs/formats.md, "Telemetry").

    Returns a dict of arrays, N rows: ``frame`` (int64), ``time_s``, ``position`` (N, 3) ENU m,
    ``R_world_cam`` (N, 3, 3) (camera axes as world columns), ``ypr_deg`` (N, 3) yaw, pitch, roll,
    ``agl_m`` (N,) when the file has the column, and ``origin`` (lat_deg, lon_deg, alt_m) or None.
    :func:`localize` accepts it as ``telemetry`` (R_world_cam is used, the exact pose).

    ``origin``: the ENU origin for lat/lon positions (default: the first row's).
    """
    return _flyloc.read_telemetry(os.fspath(path), origin)


def read_detections(path: PathLike) -> np.ndarray:
    """Reads MOTChallenge detections: an (N, 7) array ``frame, id, left, top, width, height, conf``
    in file order (pixels; id -1: unassociated)."""
    return _flyloc.read_detections(os.fspath(path))


def read_truth(path: PathLike) -> np.ndarray:
    """Reads a simulator truth file: an (N, 9) array ``frame, id, time_s, x, y, z, vx, vy, vz``
    (ENU m and m/s)."""
    return _flyloc.read_truth(os.fspath(path))


def read_frame_times(path: PathLike) -> np.ndarray:
    """Reads a frames file: an (N, 2) array ``frame, time_s`` (the camera clock)."""
    return _flyloc.read_frame_times(os.fspath(path))


def read_result(path: PathLike) -> Result:
    """Reads a result file (``flyloc.localization/1``), checked by the library's reader: a missing
    or mistyped key raises InputError naming its path (``targets[1].range_m``). Keys a file of an
    earlier version lacks get their defaults, as ``flyloc report`` reads them."""
    return Result.from_json(_flyloc.read_result(os.fspath(path)))


def method_names() -> List[str]:
    """The estimators, for ``method=``: paper, stereo, parallel, linear, mle, static,
    bearing-angle, ground, auto (docs/method.md)."""
    return list(_flyloc.method_names())


def localize(*, camera: CameraArg, detections: Optional[DetectionsArg] = None,
             images: Optional[str] = None,
             video: Optional[str] = None,
             detector: Optional[str] = None,
             min_height_px: Optional[float] = None,
             model: Optional[PathLike] = None,
             full_frame: Optional[bool] = None,
             telemetry: Optional[TelemetryArg] = None,
             gps: Optional[Union[PathLike, np.ndarray]] = None,
             attitude: Optional[Union[PathLike, np.ndarray]] = None,
             baselines: Optional[PathLike] = None,
             ulog: Optional[PathLike] = None,
             tlog: Optional[PathLike] = None,
             dataflash: Optional[PathLike] = None,
             dji_srt: Optional[PathLike] = None,
             tlog_clock: Optional[str] = None,
             camera_mount: Optional[Tuple[float, float, float]] = None,
             camera_attitude: Optional[str] = None,
             agl_from_log: Optional[bool] = None,
             direction: Optional[str] = None,
             wind_mps: Optional[float] = None,
             frame_times: Optional[Union[PathLike, np.ndarray]] = None,
             fps: Optional[float] = None,
             first_frame_time_s: Optional[float] = None,
             sync: Optional[str] = None,
             time_offset_s: Optional[float] = None,
             origin: Optional[Geodetic] = None,
             method: str = "auto",
             pixel_sigma: float = 3.0,
             frames: Optional[Sequence[int]] = None,
             at_frame: Optional[int] = None,
             target: Optional[int] = None,
             loss: Optional[str] = None,
             loss_scale: Optional[float] = None,
             max_range_sigma_ratio: float = 1.0,
             agl_m: Optional[float] = None,
             size_prior_m: Optional[Tuple[float, float]] = None,
             ground_slope_deg: Optional[float] = None,
             speed_sigma_mps: Optional[float] = None,
             velocity_change_sigma_mps: Optional[float] = None,
             manoeuvre_windows: Optional[bool] = None) -> Result:
    """Localizes every target of the detections: ``flyloc localize`` as a function.

    The same inputs give the same result as the command (``Result.to_json()`` is the file
    ``flyloc localize --out`` writes); the keywords are its flags (docs/cli.md, "localize"), and a
    keyword that cannot take effect with the others raises InputError naming it, as a flag does.

    Inputs (each a file path or numpy data; docs/python.md, "Inputs"):
      camera: a camera file, or a dict as read_camera returns.
      detections: a MOT file, or an (N, 7) array frame, id, left, top, width, height, conf. Or
        pixels instead (docs/python.md, "Pixels"):
      images: a glob pattern of image files (frame numbers from the names), timed by frame_times
        or fps (default 5); or video: a video file, a camera device or a stream URL, on its own
        clock. detector: "hog" (default; people min_height_px tall and up, default 60), "haar",
        "dnn" (model: an ONNX file) or "mot" (replays detections); the boxes are tracked and every
        confirmed track localized. full_frame: search every frame whole (default: the tracks'
        predicted regions between full searches).
      Camera poses, one of:
        telemetry: a pose per frame: a telemetry file, a dict as read_telemetry returns, or an
          (N, 8) array frame, time_s, x_m, y_m, z_m, yaw_deg, pitch_deg, roll_deg. Matched to the
          detections by frame number; with sync="time" (and frame_times or fps) interpolated at
          the frame times.
        gps and attitude: streams at their own rates, interpolated at the frame times (give
          frame_times or fps): files, or arrays (N, 4) time_s, x, y, z and (N, 5) time_s, qw,
          qx, qy, qz (or (N, 4) time_s, yaw_deg, pitch_deg, roll_deg).
        baselines: a paper-style baselines file; direction "left" (default) or "right";
          wind_mps: a tail wind that corrects them.
        ulog, tlog, dataflash or dji_srt: a flight log (PX4 ULog, MAVLink tlog, ArduPilot
          DataFlash .bin, DJI video subtitles; docs/formats.md, "Flight logs"), interpolated at
          the frame times (give frame_times or fps; time_offset_s = camera minus log clock).
          tlog_clock: "receive" (default; the ground station's stamps) or "boot". The camera's
          attitude: camera_attitude "auto" (default: the log's gimbal when it has one), "gimbal"
          or "mount" (the body attitude and camera_mount = (yaw, pitch, roll) deg on the
          airframe, yaw clockwise, pitch up). agl_from_log: the log's height above home as the
          camera's height above the ground (the ground cue).
      frame_times: a frames file or an (N, 2) array frame, time_s (the camera clock); or fps
        (and first_frame_time_s, default 0): time = first + (frame - 1) / fps.
      time_offset_s: camera clock minus telemetry clock, s.
      origin: (lat_deg, lon_deg, alt_m) of the ENU origin (the targets then get lat/lon).

    Estimation (docs/method.md):
      method: "auto" (default), "static", "bearing-angle", "ground", "mle", "linear", "paper",
        "stereo" or "parallel".
      pixel_sigma: the pixel noise the covariances assume, px (default 3).
      frames: the frames to use (default: the method's choice); at_frame: report the state at
        this frame (default: the last used); target: only this id.
      loss: "none" (default), "huber" or "cauchy" (likelihood methods); loss_scale (sigmas).
      max_range_sigma_ratio: "unobservable" when the 1-sigma range error exceeds this fraction of
        the range (default 1).
      agl_m: the camera's height above the ground, m (the ground cue; or an agl_m telemetry
        column); size_prior_m: (mean, sigma) of the object's height; ground_slope_deg: 1-sigma of
        the ground's slope (default 1.15).
      speed_sigma_mps, velocity_change_sigma_mps, manoeuvre_windows: auto's allowances for a
        motion its model test cannot see and its manoeuvre windows (defaults 2.5, 0.5, True).

    Returns a Result: ``result.targets`` (one Target per id: status, position, velocity,
    position_cov 3x3, ...), ``result.assumptions``, ``result.telemetry`` (the poses used),
    ``result.tracks`` (the detections localized, (N, 7), ids = target ids), with pixels
    ``result.raw_detections`` (every box the detector gave, id -1), and ``result.to_json()``
    (``to_geojson()``, ``to_kml()``, ``to_csv()``: the files of --geojson, --kml, --csv). A target the data cannot determine has status "unobservable" with a
    message, not an exception.

    Raises InputError for bad input: a malformed file (its path, line and column), bad array data
    (source "<telemetry>", the row counted from 1, the column), or a keyword that is out of range
    or cannot take effect (source "localize", the keyword as field).

    The GIL is released while the library localizes.
    """
    text, poses, tracks, raw = _flyloc.localize(
        camera=_path_or(camera), detections=_array_or_path(detections),
        images=None if images is None else os.fspath(images), video=None if video is None else os.fspath(video),
        detector=detector, min_height_px=min_height_px, model=_path_or(model), full_frame=full_frame,
        telemetry=_telemetry_arg(telemetry), gps=_array_or_path(gps), attitude=_array_or_path(attitude),
        baselines=_path_or(baselines), ulog=_path_or(ulog), tlog=_path_or(tlog), dataflash=_path_or(dataflash),
        dji_srt=_path_or(dji_srt), tlog_clock=tlog_clock,
        camera_mount=None if camera_mount is None else list(camera_mount), camera_attitude=camera_attitude,
        agl_from_log=agl_from_log, direction=direction, wind_mps=wind_mps,
        frame_times=_array_or_path(frame_times), fps=fps, first_frame_time_s=first_frame_time_s,
        sync=sync, time_offset_s=time_offset_s, origin=origin,
        method=method, pixel_sigma=pixel_sigma, frames=None if frames is None else list(frames),
        at_frame=at_frame, target=target, loss=loss, loss_scale=loss_scale,
        max_range_sigma_ratio=max_range_sigma_ratio, agl_m=agl_m,
        size_prior_m=None if size_prior_m is None else list(size_prior_m),
        ground_slope_deg=ground_slope_deg, speed_sigma_mps=speed_sigma_mps,
        velocity_change_sigma_mps=velocity_change_sigma_mps, manoeuvre_windows=manoeuvre_windows)
    result = Result.from_json(text, telemetry=poses)
    result.tracks = tracks
    result.raw_detections = raw
    return result


class Session:
    """One run frame by frame (the library's RunSession; docs/python.md, "Live"): push poses and
    frames (numpy images, detected and tracked) or detections as they arrive; each push returns the
    estimates of the frames it posed, as ``flyloc localize --stream`` writes them (dicts of schema
    ``flyloc.estimate/1``: frame, time_s, id, status, position, velocity, covariance, ...), and
    ``finish()`` returns the :class:`Result` :func:`localize` gives for the same inputs.

    Args:
      camera: a camera file or a dict (read_camera's).
      telemetry: poses known up front (a file, dict or array as for localize); more may be pushed.
      sync: "frame" (default: a frame takes the pose of its frame number) or "time" (poses
        interpolated at the frame's time minus time_offset_s).
      streams: True: the poses come as two streams at their own rates, positions (push_position)
        and attitudes (push_attitude), as an autopilot sends them, interpolated at the frame times
        (sync "time"); gps and attitude (as for localize) give their first samples up front and
        imply it.
      origin: (lat_deg, lon_deg, alt_m) of the ENU origin.
      pixels: True (default): push_frame with images, through detector ("hog", "haar", "dnn" with
        model), min_height_px and full_frame as for localize; False: push_detections.
      window_frames, solve_every: the stream's window (default 200 frames) and how often a
        target is re-solved (default every frame).
      method, pixel_sigma, target, loss, ...: localize's estimation keywords.

    A frame waits (at most 64) until the poses cover it; close_poses() says no more poses will
    come. Bad input raises InputError as localize does. The GIL is released during each push.
    """

    def __init__(self, *, camera: CameraArg, telemetry: Optional[TelemetryArg] = None,
                 sync: Optional[str] = None, time_offset_s: Optional[float] = None,
                 streams: Optional[bool] = None, gps: Optional[Union[PathLike, np.ndarray]] = None,
                 attitude: Optional[Union[PathLike, np.ndarray]] = None,
                 origin: Optional[Geodetic] = None, pixels: bool = True,
                 detector: Optional[str] = None, min_height_px: Optional[float] = None,
                 model: Optional[PathLike] = None, full_frame: Optional[bool] = None,
                 window_frames: Optional[int] = None, solve_every: Optional[int] = None,
                 method: str = "auto", pixel_sigma: float = 3.0, target: Optional[int] = None,
                 loss: Optional[str] = None, loss_scale: Optional[float] = None,
                 max_range_sigma_ratio: float = 1.0, agl_m: Optional[float] = None,
                 size_prior_m: Optional[Tuple[float, float]] = None, ground_slope_deg: Optional[float] = None,
                 speed_sigma_mps: Optional[float] = None, velocity_change_sigma_mps: Optional[float] = None,
                 manoeuvre_windows: Optional[bool] = None) -> None:
        self._s = _flyloc.Session(
            camera=_path_or(camera), telemetry=_telemetry_arg(telemetry), sync=sync, time_offset_s=time_offset_s,
            streams=streams, gps=_array_or_path(gps), attitude=_array_or_path(attitude),
            origin=origin, pixels=pixels, detector=detector, min_height_px=min_height_px, model=_path_or(model),
            full_frame=full_frame, window_frames=window_frames, solve_every=solve_every, method=method,
            pixel_sigma=pixel_sigma, frames=None, at_frame=None, target=target, loss=loss, loss_scale=loss_scale,
            max_range_sigma_ratio=max_range_sigma_ratio, agl_m=agl_m,
            size_prior_m=None if size_prior_m is None else list(size_prior_m), ground_slope_deg=ground_slope_deg,
            speed_sigma_mps=speed_sigma_mps, velocity_change_sigma_mps=velocity_change_sigma_mps,
            manoeuvre_windows=manoeuvre_windows)

    def push_pose(self, frame: int, time_s: float, position: Sequence[float], *,
                  ypr_deg: Optional[Sequence[float]] = None, R_world_cam: Optional[np.ndarray] = None,
                  quaternion: Optional[Sequence[float]] = None, agl_m: Optional[float] = None) -> List[Dict[str, Any]]:
        """The camera's pose at a frame (world ENU position, m; one attitude: ypr_deg (yaw, pitch,
        roll of the camera, as telemetry.csv), R_world_cam or quaternion (qw, qx, qy, qz)); agl_m:
        its height above the ground (the ground cue). Poses come in frame and time order."""
        # (Passed as given: the module checks each one's shape and numbers and names it.)
        return _lines(self._s.push_pose(frame, time_s, position, ypr_deg=ypr_deg, R_world_cam=R_world_cam,
                                        quaternion=quaternion, agl_m=agl_m))

    def push_position(self, time_s: float, position: Sequence[float], *, agl_m: Optional[float] = None
                      ) -> List[Dict[str, Any]]:
        """A sample of the position stream (streams=True): the camera's world ENU position, m, at
        time_s on the telemetry clock, and optionally its height above the ground."""
        return _lines(self._s.push_position(time_s, position, agl_m=agl_m))

    def push_attitude(self, time_s: float, *, ypr_deg: Optional[Sequence[float]] = None,
                      R_world_cam: Optional[np.ndarray] = None, quaternion: Optional[Sequence[float]] = None
                      ) -> List[Dict[str, Any]]:
        """A sample of the attitude stream (streams=True): one of ypr_deg, R_world_cam or
        quaternion (qw, qx, qy, qz), as push_pose takes them."""
        return _lines(self._s.push_attitude(time_s, ypr_deg=ypr_deg, R_world_cam=R_world_cam, quaternion=quaternion))

    def push_frame(self, image: np.ndarray, frame: int, time_s: float) -> List[Dict[str, Any]]:
        """An (H, W, 3) uint8 BGR image (OpenCV's order; the camera's size), its frame number and
        capture time; frames come in order."""
        return _lines(self._s.push_frame(image, frame, time_s))

    def push_detections(self, frame: int, time_s: float, detections: Optional[DetectionsArg] = None
                        ) -> List[Dict[str, Any]]:
        """The detections of one frame ((N, 7) frame, id, left, top, width, height, conf; the ids
        are the targets), or None for a frame with none."""
        return _lines(self._s.push_detections(frame, time_s, _array_or_path(detections)))

    def close_poses(self) -> List[Dict[str, Any]]:
        """No more poses will come: waiting frames are posed now, or InputError."""
        return _lines(self._s.close_poses())

    def finish(self) -> Result:
        """Closes the poses and answers once over everything pushed: localize()'s Result."""
        text, poses, tracks, raw = self._s.finish()
        result = Result.from_json(text, telemetry=poses)
        result.tracks = tracks
        result.raw_detections = raw
        return result

    @property
    def frames_posed(self) -> int:
        """Frames pushed and posed so far."""
        return int(self._s.frames_posed)

    @property
    def frames_waiting(self) -> int:
        """Frames pushed that wait for their pose."""
        return int(self._s.frames_waiting)


def _lines(lines: List[str]) -> List[Dict[str, Any]]:
    return [json.loads(line) for line in lines]


def preset_names() -> List[str]:
    """The simulator's named scenarios, for ``simulate(preset=...)`` (docs/simulator.md)."""
    return list(_flyloc.preset_names())


def simulate(preset: str = "paper", *, scenario: Optional[Union[PathLike, Mapping[str, Any]]] = None,
             seed: Optional[int] = None, pixel_sigma: Optional[float] = None, dropout: Optional[float] = None,
             direction_deg: Optional[float] = None, depth_m: Optional[float] = None,
             speed_mps: Optional[float] = None, toward: bool = False, brief: bool = False,
             origin: Optional[Geodetic] = None) -> Dict[str, Any]:
    """Simulates a flight at the measurement level: ``flyloc simulate`` as a function
    (docs/simulator.md). Deterministic for the scenario and seed.

    Args:
      preset: a named scenario (preset_names(); default "paper": the paper's flight, the target
        10 m ahead at frame 21 walking 1.4 m/s at 45 deg).
      scenario: a scenario JSON file or the same as a dict (schema flyloc.scenario/1) instead.
      seed: the random seed (default: the scenario's).
      pixel_sigma: detection noise, px; dropout: probability of a missed detection.
      direction_deg, depth_m, speed_mps, toward, brief: the paper presets' geometry (the
        target's direction from the flight line, its depth at frame 21, its speed, walking toward
        the flight line, the AR.Drone's 11.11 m/s profile).
      origin: (lat_deg, lon_deg, alt_m): ties the ENU world to WGS84.

    Returns a dict: ``camera`` (read_camera's dict), ``telemetry`` (the reported poses, as
    read_telemetry returns; with pose noise if the scenario has some), ``true_telemetry``,
    ``detections`` (N, 7), ``truth`` (N, 9: frame, id, time_s, x, y, z, vx, vy, vz; every target
    at every frame), ``false_detections`` (K, 2: frame, id of the false boxes) and ``scenario``
    (the scenario as a dict, every field explicit). ``camera``, ``telemetry`` and ``detections``
    go straight into :func:`localize`.

    The GIL is released while the library simulates.
    """
    path = json_text = None
    if isinstance(scenario, (str, os.PathLike)):
        path = os.fspath(scenario)
    elif scenario is not None:
        json_text = json.dumps(scenario)
    out = _flyloc.simulate(preset=preset, scenario_path=path, scenario_json=json_text, seed=seed,
                           pixel_sigma=pixel_sigma, dropout=dropout, direction_deg=direction_deg, depth_m=depth_m,
                           speed_mps=speed_mps, toward=toward, brief=brief, origin=origin)
    out["scenario"] = json.loads(out.pop("scenario_json"))
    return out


def crlb(*, camera: CameraArg, telemetry: TelemetryArg, detections: DetectionsArg,
         position: Sequence[float], velocity: Sequence[float], time_s: Optional[float] = None,
         target: Optional[int] = None, pixel_sigma: float = 3.0, frames: Optional[Sequence[int]] = None,
         method: str = "mle", height_m: Optional[float] = None, agl_m: Optional[float] = None,
         size_prior_m: Optional[Tuple[float, float]] = None, min_rcond: float = 1e-12) -> Optional[np.ndarray]:
    """The Cramer-Rao lower bound of a target's (position, velocity) on its observations
    (docs/method.md, "Likelihood"; docs/math.md).

    The observations are the target's detections with their camera poses and pixel noise
    ``pixel_sigma`` (as localize builds them); the bound is evaluated at the true state
    ``position`` (3,) at ``time_s`` and constant ``velocity`` (3,) (ENU m, m/s). No estimator runs.

    Args:
      camera, telemetry, detections: as for localize (telemetry: a pose per frame).
      time_s: the time of ``position`` (default: the last observation's).
      target: the id (default: the detections' only id).
      frames: use only these frames.
      method: the model the bound is for: "mle" (default; also "linear", "paper", ...): the
        constant-velocity bearing model; "static", "bearing-angle", "ground" or "auto": the
        upright-object model that method fits (docs/math.md sec. 11), with the box sizes, which
        needs ``height_m`` (the object's height), and uses ``agl_m`` (the ground cue) and
        ``size_prior_m``; that bound is at the last observation's time.
      min_rcond: the bearing model's information counts as singular below this reciprocal
        condition number (Jacobi-scaled).

    Returns the (6, 6) covariance bound of (position, velocity), or None when the information is
    singular: the geometry cannot determine the state (e.g. a drone at constant velocity and a
    moving target without a cue, the paper's depth ambiguity).

    The GIL is released while the bound is computed.
    """
    return _flyloc.crlb(camera=_path_or(camera), telemetry=_telemetry_arg(telemetry),
                        detections=_array_or_path(detections), position=list(map(float, position)),
                        velocity=list(map(float, velocity)), time_s=time_s, target=target, pixel_sigma=pixel_sigma,
                        frames=None if frames is None else list(frames), method=method, height_m=height_m,
                        agl_m=agl_m, size_prior_m=None if size_prior_m is None else list(size_prior_m),
                        min_rcond=min_rcond)


def family_names() -> List[str]:
    """The evaluation families of :func:`eval_families`, in the order they run."""
    return list(_flyloc.family_names())


def eval_families(families: Optional[Sequence[str]] = None, *, trials: int = 100, seed: int = 1,
                  pixel_sigma: float = 3.0, threads: int = 0,
                  progress: Optional[Callable[[int, int], None]] = None) -> Dict[str, Any]:
    """Every method side by side on families of simulated flights, with the CRLB of the model each
    fits: ``flyloc eval families`` (docs/cli.md, "eval families"; docs/simulator.md, "Evaluation
    families").

    Args:
      families: the families to run (family_names(); default: all).
      trials: trials per family; seed: the random seed; pixel_sigma: the detection noise, px.
      threads: run the trials on this many threads (0: every core); the table is the same for any
        count.
      progress: called as progress(done, total) after each trial (with the GIL).

    Returns the table as ``flyloc eval families --json`` writes it, parsed: ``{"schema",
    "options", "families": [{"name", "description", "agl", "methods": [{"method", "trials", "ok",
    "unobservable", "rmse_m", "coverage95", "nees_mean", "crlb_m", ...}]}]}`` (NaN as None).

    The GIL is released while the evaluation runs; Ctrl-C stops it after the current trial.
    """
    return json.loads(_flyloc.eval_families(families=None if families is None else list(families), trials=trials,
                                            seed=seed, pixel_sigma=pixel_sigma, threads=threads, progress=progress))


def eval_paper(*, trials: int = 200, seed: int = 1, pixel_sigma: float = 5.0, depth_m: float = 10.0,
               speed_mps: float = 1.4, brief: bool = False, wind_mps: float = 1.0, gust_mps: float = 0.1,
               threads: int = 0, progress: Optional[Callable[[int, int], None]] = None) -> Dict[str, Any]:
    """The paper's evaluation (Tables 2-8) as a seeded Monte Carlo: ``flyloc eval paper``
    (docs/cli.md, "eval paper").

    Args: as the command's flags: trials per case, seed, pixel_sigma (px), depth_m of the moving
    target at frame 21, speed_mps, brief (the AR.Drone's profile), wind_mps and gust_mps (the wind
    rows); threads (0: every core; the tables are the same for any count); progress(done, total)
    after each trial.

    Returns the tables as ``flyloc eval paper --json`` writes them, parsed.

    The GIL is released while the evaluation runs; Ctrl-C stops it after the current trial.
    """
    return json.loads(_flyloc.eval_paper(trials=trials, seed=seed, pixel_sigma=pixel_sigma, depth_m=depth_m,
                                         speed_mps=speed_mps, brief=brief, wind_mps=wind_mps, gust_mps=gust_mps,
                                         threads=threads, progress=progress))
