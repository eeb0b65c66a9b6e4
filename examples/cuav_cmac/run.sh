#!/usr/bin/env bash
# A real flight end to end (README, "From a flight log"): three frames of CanberraUAV's QuadPlane
# looking down on a runway (tridge/cuav's test data, in ../shared/data/flightlogs/datasets/
# cuav_cmac_2016-11-12/), posed from the flight's own tlog at the frames' capture times, with a
# runway marking picked by hand in each frame and the ground cue from the log's height above home.
# The report draws the frames with the picked point: check it against the marking yourself.
#   examples/cuav_cmac/run.sh [DATA_DIR] [OUT_DIR]      (FLYLOC: the binary, default build's)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
data=${1:-$here/../../../shared/data/flightlogs/datasets/cuav_cmac_2016-11-12}
out=${2:-cuav_cmac}
flyloc=${FLYLOC:-$here/../../build/apps/flyloc/flyloc}
python=/usr/bin/python3  # Debian's (a pyenv python3 may come first on PATH)
mkdir -p "$out/frames"

# The camera: cuav's OpenCV calibration (params.json: K, D) as a flyloc camera file.
"$python" - "$data/ChameleonArecort_params.json" >"$out/camera.yaml" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
k = ", ".join(repr(x) for row in p["K"] for x in row)
d = ", ".join(repr(row[0]) for row in p["D"])
print(f"""%YAML:1.0
---
image_width: {p['xresolution']}
image_height: {p['yresolution']}
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ {k} ]
distortion_coefficients: !!opencv-matrix
   rows: {len(p['D'])}
   cols: 1
   dt: d
   data: [ {d} ]""")
PY

# The frames, numbered 1, 2, 3 in time order, and their capture times: the file name is the UTC
# time (raw + YYYYMMDDhhmmss + hundredths + Z), which matches the tlog's receive stamps (its
# README: the vehicle's own clock is 67 days off).
echo "frame,time_s" >"$out/frames.csv"
n=0
for f in "$data"/raw*Z.png; do
  n=$((n + 1))
  ln -sf "$f" "$out/frames/frame_$n.png"
  s=$(basename "$f" .png); s=${s#raw}; s=${s%Z}
  t=$(date -u -d "${s:0:4}-${s:4:2}-${s:6:2} ${s:8:2}:${s:10:2}:${s:12:2}" +%s)
  echo "$n,$t.${s:14:2}" >>"$out/frames.csv"
done

# The crossing of the upper cross bar with the dashed centre line, picked by hand in each frame
# (px, about +-2): a 2 px box whose bottom is the ground contact (MOTChallenge rows).
cat >"$out/picked.txt" <<'MOT'
1,1,513.9,152.5,2,2,1,-1,-1,-1
2,1,565.7,346.6,2,2,1,-1,-1,-1
3,1,591.5,575.3,2,2,1,-1,-1,-1
MOT

# Straight down, the image's top toward the nose (the frames show the runway sliding toward the
# image's bottom as the aircraft flies on); 18 px of noise: the log's attitude is good to about
# 1 deg, which is 18 px at f = 1050 px.
"$flyloc" localize --camera "$out/camera.yaml" --tlog "$data/flight.tlog" \
  --images "$out/frames/*.png" --frame-times "$out/frames.csv" --detector mot --detections "$out/picked.txt" \
  --camera-mount 0,-90,0 --agl-from-log --pixel-sigma 18 \
  --out "$out/result.json" --geojson "$out/result.geojson" --report "$out/report.html" "${@:3}"
