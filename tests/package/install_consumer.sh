#!/usr/bin/env bash
# Test package_install_consumer (tests/package/CMakeLists.txt; docs/packaging.md): install the build
# tree into a temporary prefix; check the layout; build examples/consumer against it as an outside
# project (find_package(flyloc CONFIG REQUIRED), CMAKE_PREFIX_PATH) and its main.cpp again with
# `pkg-config --cflags --libs flyloc` alone; run both on a flight simulated by the installed CLI and
# check the answer against the simulator's truth.
# Usage: install_consumer.sh BUILD_DIR SOURCE_DIR WORK_DIR LIBDIR "MODULES" VERSION
set -euo pipefail
build=$1 source=$2 work=$3 libdir=$4 modules=$5 version=$6
fail() { echo "FAIL: $*" >&2; exit 1; }

rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }

# What goes where (docs/packaging.md).
expect=(bin/flyloc include/flyloc/pipeline/run.hpp include/flyloc/core/types.hpp
        "$libdir/cmake/flyloc/flylocConfig.cmake" "$libdir/cmake/flyloc/flylocConfigVersion.cmake"
        "$libdir/cmake/flyloc/flylocTargets.cmake" "$libdir/pkgconfig/flyloc.pc"
        share/man/man1/flyloc.1.gz share/man/man1/flyloc-localize.1.gz share/man/man1/flyloc-calibrate-camera.1.gz
        share/bash-completion/completions/flyloc share/doc/flyloc/README.md share/doc/flyloc/docs/packaging.md
        share/doc/flyloc/docs/images/demo-topdown.png)
for m in $modules; do expect+=("$libdir/libflyloc_$m.a"); done
for f in "${expect[@]}"; do
  [ -f "$prefix/$f" ] || fail "not installed: $f"
done
# Debian's changelog and copyright only go into the .deb (component deb).
[ ! -e "$prefix/share/doc/flyloc/changelog.gz" ] || fail "changelog.gz installed outside the package"
# Every module is exported as flyloc::<m>, and flyloc::flyloc links them all.
targets=$(cat "$prefix/$libdir/cmake/flyloc/flylocTargets.cmake")
for m in $modules flyloc; do
  grep -q "add_library(flyloc::$m " <<<"$targets" || fail "flyloc::$m is not exported"
done
grep -q "$build\|$source" <<<"$targets" && fail "flylocTargets.cmake names the build or source tree"

"$prefix/bin/flyloc" simulate --preset paper --seed 3 --out "$work/sim" --quiet
sim=$work/sim
inputs=("$sim/camera.yaml" "$sim/telemetry.csv" "$sim/detections.txt" 1)

# The consumer with CMake, against the prefix only.
cmake -S "$source/examples/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix" >"$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "configure the consumer"; }
found=$(sed -n 's/^flyloc_DIR:PATH=//p' "$work/consumer/CMakeCache.txt")
[ "$found" = "$prefix/$libdir/cmake/flyloc" ] || fail "the consumer found flyloc in '$found', not in the prefix"
cmake --build "$work/consumer" >>"$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; fail "build the consumer"; }
answer=$("$work/consumer/flyloc_consumer" "${inputs[@]}")
echo "find_package consumer: $answer"

# The same program with pkg-config alone.
export PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig
[ "$(pkg-config --modversion flyloc)" = "$version" ] || fail "pkg-config --modversion flyloc is not $version"
flags=$(pkg-config --cflags --libs flyloc) || fail "pkg-config --cflags --libs flyloc"
# shellcheck disable=SC2086  # the flags are separate words
g++ -std=c++20 -O1 "$source/examples/consumer/main.cpp" -o "$work/consumer_pc" $flags ||
  fail "compile and link the consumer with: $flags"
answer_pc=$("$work/consumer_pc" "${inputs[@]}")
[ "$answer_pc" = "$answer" ] || fail "the pkg-config build answers '$answer_pc', the CMake build '$answer'"

# The answer near the truth: "target 1 frame F position X Y Z sigma S status ok". Bound 4 sqrt(trace P)
# of the estimate's own position covariance P: for an error e ~ N(0, P), P(|e| > 4 sqrt(trace P)) <
# 2e-4 whatever the shape of P (tests/e2e/cli_test.cpp, expect_ok_near_truth); a broken install
# (wrong library, wrong camera model) is off by far more. And sqrt(trace P) below 1 m, so that a
# vague answer cannot pass: the bound for this flight is about 0.26 m (README, the paper's
# evaluation: CRLB 0.43 m at 45 deg and 5 px, here 3 px).
read -r w1 id w2 frame w3 x y z w4 sigma w5 status <<<"$answer"
[ "$w1 $w2 $w3 $w4 $w5" = "target frame position sigma status" ] || fail "unexpected output: $answer"
[ "$id" = 1 ] && [ "$status" = ok ] || fail "not an ok estimate of target 1: $answer"
awk -F, -v f="$frame" -v x="$x" -v y="$y" -v z="$z" -v s="$sigma" '
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
  $col["frame"] == f && $col["id"] == 1 {
    dx = x - $col["x_m"]; dy = y - $col["y_m"]; dz = z - $col["z_m"]
    err = sqrt(dx * dx + dy * dy + dz * dz); found = 1
    printf "error %.3f m, sqrt(trace P) %.3f m at frame %d\n", err, s, f
    if (!(s > 0) || s > 1 || err > 4 * s) bad = 1
  }
  END { exit (found && !bad) ? 0 : 1 }' "$sim/truth.csv" || fail "the answer is not near the truth"
