#!/usr/bin/env bash
# The one place that knows flyloc's Debian package list. Installs only what is missing.
# Usage: scripts/install-deps.sh [--check]   (--check: exit 1 if something is missing, install nothing)
#        scripts/install-deps.sh --list GROUP (print one group's packages, one a line: build, dev,
#                                             runtime, test; the .deb's dependencies come from here)
set -euo pipefail

# To build flyloc (with dev below).
build=(
  build-essential cmake pkg-config
  libcli11-dev           # command line
  help2man               # the man pages, generated from the CLI's --help at build time (docs/packaging.md)
  python3-dev pybind11-dev  # the flyloc Python module (python/, docs/python.md; FLYLOC_PYTHON)
)
# The libraries flyloc's modules use: to build flyloc, and to build against an installed flyloc
# (find_package(flyloc), pkg-config flyloc). The .deb recommends them (cmake/FlylocPackage.cmake).
dev=(
  libeigen3-dev          # linear algebra
  libopencv-dev          # camera model (distortion), FileStorage YAML; later: images, video, HOG, DNN
  libgeographiclib-dev   # WGS84 <-> local ENU
  nlohmann-json3-dev     # JSON in and out
  libfmt-dev             # formatting
  libboost-dev           # Boost.Math (header-only): chi-square tail probabilities for fit tests and model choice
)
# Files the CLI reads at run time, beside its shared libraries (which dpkg-shlibdeps finds): the
# .deb depends on these (cmake/FlylocPackage.cmake).
runtime=(
  opencv-data            # Haar cascades (detection)
  opencv-doc             # vtest.avi (pedestrian sprites for the renderer, detector tests) and sample chessboards
  python3 python3-numpy  # the Python module (python/, installed in the .deb) and its arrays
)
# Tests, benchmarks, fuzzing.
test=(
  libgtest-dev libgmock-dev googletest  # tests
  libbenchmark-dev       # make bench
  libceres-dev           # benchmark-only: the Ceres peer (benchmarks/ceres_peer_bench.cpp)
  time                   # /usr/bin/time -v: peak memory in make bench-memory (benchmarks/video_memory.sh)
  chromium               # headless browser: the HTML report's end-to-end test loads it (tests/e2e/report_test.cpp)
  fonts-dejavu-core      # a font for chromium's screenshots (it pulls none with --no-install-recommends)
  gdal-bin               # ogrinfo: an independent reader of our GeoJSON and KML (tests/io/geo_output_test.cpp)
  libxml2-utils          # xmllint: validates our KML and SVG (tests/io/geo_output_test.cpp)
  clang libfuzzer-14-dev # make fuzz: libFuzzer targets for every parser (fuzz/)
  nodejs npm             # node-mavlink, the MAVLink cross tests' peer (tests/peers/, docs/mavlink.md)
  dpkg-dev lintian man-db file  # the package tests (tests/package/): dpkg-shlibdeps, lintian on the .deb, man -l, stripped?
  python3-pytest         # the Python module's tests (python/tests/, ctest label python)
)

if [ "${1:-}" = "--list" ]; then
  case "${2:-}" in
    build) printf '%s\n' "${build[@]}" ;;
    dev) printf '%s\n' "${dev[@]}" ;;
    runtime) printf '%s\n' "${runtime[@]}" ;;
    test) printf '%s\n' "${test[@]}" ;;
    *) echo "usage: $0 --list build|dev|runtime|test" >&2; exit 2 ;;
  esac
  exit 0
fi

packages=("${build[@]}" "${dev[@]}" "${runtime[@]}" "${test[@]}")

missing=()
for p in "${packages[@]}"; do
  # NodeSource's nodejs bundles npm and conflicts with Debian's npm package: an npm on PATH that
  # came with nodejs counts as installed (installing Debian's would remove that nodejs).
  if [ "$p" = npm ] && command -v npm >/dev/null 2>&1; then
    continue
  fi
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ "${1:-}" = "--check" ]; then
  echo "missing Debian packages: ${missing[*]}" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
