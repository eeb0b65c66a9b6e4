#!/usr/bin/env bash
# Man pages from the CLI's own help, at build time (apps/flyloc/CMakeLists.txt; docs/packaging.md):
# flyloc(1) and flyloc-<command>[-<subcommand>](1) for every command, by help2man on
# `flyloc [COMMAND...] --help`, gzipped (gzip -9n: no timestamp, as Debian wants).
# Usage: scripts/gen-man-pages.sh FLYLOC OUT_DIR SUMMARY   -> OUT_DIR/man1/*.1.gz, OUT_DIR/stamp
set -euo pipefail
flyloc=$1 out=$2 summary=$3
# shellcheck source=cli-commands.sh
. "$(dirname "$0")/cli-commands.sh"
flyloc_commands "$flyloc"
version=$("$flyloc" --version)
version=${version#flyloc }

page_of() { local p=$1; echo "flyloc${p:+-${p// /-}}"; }
parent_of() { case "$1" in *" "*) echo "${1% *}" ;; *) echo "" ;; esac; }
tmp=$out/man1.tmp
rm -rf "$tmp"
mkdir -p "$tmp"
for p in "${cli_paths[@]}"; do
  page=$(page_of "$p")
  desc=${cli_desc[/$p]:-$summary}
  # SEE ALSO: flyloc(1) and the parent from a command; the commands one level below.
  see=()
  if [ -n "$p" ]; then
    see+=(flyloc)
    parent=$(parent_of "$p")
    if [ -n "$parent" ]; then see+=("$(page_of "$parent")"); fi
  fi
  for q in "${cli_paths[@]}"; do
    if [ -n "$q" ] && [ "$(parent_of "$q")" = "$p" ]; then see+=("$(page_of "$q")"); fi
  done
  {
    echo "[NAME]"
    echo "$page \\- ${desc//\\/\\\\}"
    echo "[SEE ALSO]"
    for ((k = 0; k < ${#see[@]}; k++)); do
      # \% keeps a page name from being hyphenated at a line end.
      if [ $((k + 1)) -lt ${#see[@]} ]; then echo ".BR \\%${see[$k]} (1),"; else echo ".BR \\%${see[$k]} (1)"; fi
    done
    echo ".PP"
    echo "Every flag in full, the file formats and the methods: docs/cli.md, docs/formats.md and"
    echo "docs/method.md in flyloc's documentation folder (share/doc/flyloc)."
  } >"$tmp/$page.h2m"
  args=(--no-info --section=1 --source="flyloc $version" --include="$tmp/$page.h2m" --output="$tmp/$page.1")
  if [ -n "$p" ]; then
    # help2man runs "FLYLOC localize --help"; the version is flyloc's (commands have no --version).
    args+=(--help-option="$p --help" --version-string="$version")
  fi
  help2man "${args[@]}" "$flyloc"
  gzip -9n -c "$tmp/$page.1" >"$tmp/$page.1.gz"
  rm "$tmp/$page.1" "$tmp/$page.h2m"
done
rm -rf "$out/man1"
mv "$tmp" "$out/man1"
touch "$out/stamp"
