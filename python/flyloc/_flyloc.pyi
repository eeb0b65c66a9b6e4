"""Type stub of the compiled part of the flyloc package (python/src/*.cpp).

Use the functions of ``flyloc`` (flyloc/__init__.py): they document the keywords, give them their
defaults and pass every one of them here explicitly, None meaning "not given". The functions here
take keywords only and return JSON text or plain dicts and arrays.
"""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np

__version__: str

class InputError(ValueError):
    """Bad input a user can fix, from a file or from an argument.

    str(error) reads like "telemetry.csv:12: 'x_m': not a number: 'abc'".
    """

    source: str
    """The file; "<keyword>" for Python data given to that keyword; or the function whose keyword
    is wrong ("localize"); "" if unknown."""
    line: int
    """The 1-based line of the file, or row of an array; 0 when the error is not about one line."""
    field: str
    """The column, key or keyword; "" if none."""

def read_camera(path: str) -> Dict[str, Any]:
    """A camera file as {width, height, fx, fy, cx, cy, distortion}."""

def read_telemetry(path: str, origin: Optional[Tuple[float, float, float]] = None) -> Dict[str, Any]:
    """A telemetry file as {frame, time_s, position, R_world_cam, ypr_deg[, agl_m], origin}."""

def read_detections(path: str) -> np.ndarray:
    """A MOT detections file as an (N, 7) array: frame, id, left, top, width, height, conf."""

def read_truth(path: str) -> np.ndarray:
    """A truth file as an (N, 9) array: frame, id, time_s, x, y, z, vx, vy, vz."""

def read_frame_times(path: str) -> np.ndarray:
    """A frames file as an (N, 2) array: frame, time_s."""

def read_result(path: str) -> str:
    """A result file read and checked by the library, written back as result JSON text."""

def method_names() -> List[str]:
    """The estimators, in the order of the library's Method enum."""

def localize(**keywords: Any) -> Tuple[str, Dict[str, Any], np.ndarray, Optional[np.ndarray]]:
    """The result JSON text, the poses used (read_telemetry's dict), the tracks localized and, with
    pixels, every detector box; see flyloc.localize."""

def report_html(**keywords: Any) -> str:
    """The localization report's HTML text; see flyloc.Result.to_html."""

def read_image(path: str) -> np.ndarray:
    """An image file as an (H, W, 3) uint8 BGR array."""

def result_output(kind: str, text: str, telemetry: Optional[Dict[str, Any]] = None) -> str:
    """The result JSON text as GeoJSON, KML or CSV text; see flyloc.Result.to_geojson."""

def simulate(**keywords: Any) -> Dict[str, Any]:
    """camera, telemetry, true_telemetry, detections, truth, false_detections, scenario_json; see
    flyloc.simulate."""

def crlb(**keywords: Any) -> Optional[np.ndarray]:
    """The (6, 6) bound, or None when the information is singular; see flyloc.crlb."""

def preset_names() -> List[str]:
    """The simulator's named scenarios."""

def eval_families(**keywords: Any) -> str:
    """The families table as JSON text (flyloc.eval.families/1); see flyloc.eval_families."""

def eval_paper(**keywords: Any) -> str:
    """The paper evaluation as JSON text; see flyloc.eval_paper."""

def family_names() -> List[str]:
    """The evaluation families, in the order they run."""

class Session:
    """flyloc.Session's engine; use flyloc.Session."""
    def __init__(self, **keywords: Any) -> None: ...
    def push_pose(self, frame: int, time_s: float, position: Any, ypr_deg: Any = ..., R_world_cam: Any = ...,
                  quaternion: Any = ..., agl_m: Optional[float] = ...) -> List[str]: ...
    def push_position(self, time_s: float, position: Any, agl_m: Optional[float] = ...) -> List[str]: ...
    def push_attitude(self, time_s: float, ypr_deg: Any = ..., R_world_cam: Any = ...,
                      quaternion: Any = ...) -> List[str]: ...
    def push_frame(self, image: np.ndarray, frame: int, time_s: float) -> List[str]: ...
    def push_detections(self, frame: int, time_s: float, detections: Any = ...) -> List[str]: ...
    def close_poses(self) -> List[str]: ...
    def finish(self) -> Tuple[str, Dict[str, Any], np.ndarray, Optional[np.ndarray]]: ...
    @property
    def frames_posed(self) -> int: ...
    @property
    def frames_waiting(self) -> int: ...
