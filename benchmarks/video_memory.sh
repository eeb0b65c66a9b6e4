#!/usr/bin/env bash
# Peak memory of `flyloc localize --video` on a long 720p video (issue #12: a 10-minute video under
# 500 MB, frames not accumulated). Renders one minute of a hovering camera watching five people
# (30 frames/s), repeats it MINUTES times into one Motion-JPEG video with matching telemetry and
# boxes (benchmarks/long_video_fixture.cpp), then runs localize under /usr/bin/time and prints the
# peak resident set size. DETECTOR=mot (default) takes the true boxes through the whole frame path
# (decode, tracking, localization) without HOG's cost; DETECTOR=hog detects (slow: ~1 s of CPU per
# full-frame scan, every 5th frame). Needs ~1.5 GB of disk per 10 minutes, in a temporary folder.
#
#   benchmarks/video_memory.sh [BUILD_DIR] [MINUTES]        (make bench-memory)
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
minutes=${2:-10}
detector=${DETECTOR:-mot}
flyloc=$build/apps/flyloc/flyloc
fixture=$build/benchmarks/flyloc_long_video_fixture
for f in "$flyloc" "$fixture"; do [[ -x $f ]] || { echo "video_memory: $f is not built" >&2; exit 2; }; done
[[ -x /usr/bin/time ]] || { echo "video_memory: /usr/bin/time is missing (Debian package time)" >&2; exit 2; }

work=$(mktemp -d "${TMPDIR:-/tmp}/flyloc-video-memory.XXXXXX")
trap 'rm -rf "$work"' EXIT
cat > "$work/scenario.json" <<'JSON'
{
  "preset": "paper-45",
  "flight": {"pattern": "hover", "num_frames": 1800, "frame_interval_s": 0.0333333333333},
  "targets": [
    {"id": 1, "motion": "linear", "position_m": [-3, 12, 0.85], "velocity_mps": [0.005, 0, 0], "reference_time_s": 0, "height_m": 1.7, "width_m": 0.6},
    {"id": 2, "motion": "linear", "position_m": [-1.5, 14, 0.85], "velocity_mps": [0, 0.004, 0], "reference_time_s": 0, "height_m": 1.7, "width_m": 0.6},
    {"id": 3, "motion": "linear", "position_m": [0, 11, 0.85], "velocity_mps": [-0.003, 0, 0], "reference_time_s": 0, "height_m": 1.7, "width_m": 0.6},
    {"id": 4, "motion": "linear", "position_m": [1.5, 13, 0.85], "velocity_mps": [0.003, 0.003, 0], "reference_time_s": 0, "height_m": 1.7, "width_m": 0.6},
    {"id": 5, "motion": "linear", "position_m": [3, 12, 0.85], "velocity_mps": [-0.004, 0, 0], "reference_time_s": 0, "height_m": 1.7, "width_m": 0.6}
  ]
}
JSON
echo "video_memory: rendering one minute (1800 frames, 1280x720)..." >&2
"$flyloc" render --scenario "$work/scenario.json" --out "$work/minute" --format jpg --quiet
echo "video_memory: repeating it into $minutes minutes..." >&2
"$fixture" "$work/minute" "$minutes" 30 "$work/long"
rm -rf "$work/minute"
args=(localize --camera "$work/long/camera.yaml" --telemetry "$work/long/telemetry.csv"
      --video "$work/long/video.avi" --agl-m 1.5 --out "$work/long/result.json")
[[ $detector == mot ]] && args+=(--detector mot --detections "$work/long/boxes.txt")
[[ $detector == mot ]] || args+=(--detector "$detector")
echo "video_memory: flyloc ${args[*]}" >&2
/usr/bin/time -v "$flyloc" "${args[@]}" > "$work/stdout" 2> "$work/time"
frames=$((minutes * 1800))
rss_kb=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$work/time")
wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$work/time")
printf 'video_memory: %d frames 1280x720 (%d min at 30 fps), detector %s: peak RSS %.0f MB, wall %s\n' \
  "$frames" "$minutes" "$detector" "$(awk "BEGIN { print $rss_kb / 1024 }")" "$wall"
