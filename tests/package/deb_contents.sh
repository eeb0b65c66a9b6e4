#!/usr/bin/env bash
# Test package_deb_contents (tests/package/CMakeLists.txt; docs/packaging.md), on the .deb that
# package_deb_build made: its control fields (computed dependencies), its files unpacked with
# dpkg-deb -x, the CLI's --help and --version, the man pages read by man -l, the bash completion,
# and lintian with no error (E:).
# Usage: deb_contents.sh DEB_DIR VERSION PYTHON   (PYTHON: the Python interpreter when the build has
#        the Python module, which the package must then hold and import; empty without it)
set -euo pipefail
dir=$1 version=$2 python=${3:-}
fail() { echo "FAIL: $*" >&2; exit 1; }

deb=$dir/flyloc_${version}_amd64.deb
[ -f "$deb" ] || fail "no $deb"

# Depends (extended regular expressions): dpkg-shlibdeps' libraries and the runtime group of
# scripts/install-deps.sh.
depends=$(dpkg-deb -f "$deb" Depends)
for p in libc6 'libstdc\+\+6' libopencv-core 'libgeographiclib[0-9]' 'libfmt[0-9]' $("$(dirname "$0")/../../scripts/install-deps.sh" --list runtime); do
  grep -Eq "(^|, )$p" <<<"$depends" || fail "Depends has no $p: $depends"
done
recommends=$(dpkg-deb -f "$deb" Recommends)
grep -q libopencv-dev <<<"$recommends" || fail "Recommends has no libopencv-dev: $recommends"

root=$dir/root
rm -rf "$root"
dpkg-deb -x "$deb" "$root"
flyloc=$root/usr/bin/flyloc
# (Outputs are read whole before grep -q: under pipefail a writer cut off by grep's early exit fails.)
grep -q "localize" <<<"$("$flyloc" --help)" || fail "flyloc --help does not list localize"
[ "$("$flyloc" --version)" = "flyloc $version" ] || fail "flyloc --version is not 'flyloc $version'"
grep -q ", stripped" <<<"$(file "$flyloc")" || fail "the packaged flyloc is not stripped"
set +e
"$flyloc" --completion-words nope 2>/dev/null
rc=$?
set -e
[ $rc -eq 2 ] || fail "flyloc --completion-words nope: exit $rc, not 2"

# A man page for flyloc and for every command and subcommand, readable and without groff warnings.
man1=$root/usr/share/man/man1
# At 80 columns; "cannot adjust line" (a word too long to justify, e.g. a|b|c choices) only means
# a ragged line, every other groff warning is a fault of the page.
read_man() {
  local rc=0
  MANWIDTH=80 man --warnings -l "$1" 2>"$dir/man.raw" || rc=$?
  grep -v "warning \[.*\]: cannot adjust line" "$dir/man.raw" >"$dir/man.err" || true
  return $rc
}
commands() {  # the command paths, as the CLI lists them
  local p=$1 kind name rest
  while read -r kind name rest; do
    if [ "$kind" = command ]; then echo "${p:+$p }$name"; commands "${p:+$p }$name"; fi
  done < <("$flyloc" --completion-words $p)
}
pages=(flyloc)
while read -r p; do pages+=("flyloc-${p// /-}"); done < <(commands "")
[ ${#pages[@]} -ge 10 ] || fail "only ${#pages[@]} man pages expected: ${pages[*]}"
for page in "${pages[@]}"; do
  [ -f "$man1/$page.1.gz" ] || fail "no man page $page.1.gz"
  text=$(read_man "$man1/$page.1.gz") || fail "man -l $page.1.gz"
  [ ! -s "$dir/man.err" ] || fail "man -l $page.1.gz warns: $(cat "$dir/man.err")"
  grep -q "^NAME" <<<"$text" && grep -q "^SYNOPSIS\|^DESCRIPTION" <<<"$text" || fail "$page.1.gz: $text"
done
[ "$(ls "$man1" | wc -l)" -eq ${#pages[@]} ] || fail "man pages of no command: $(ls "$man1")"
grep -q "flyloc-localize(1)" <<<"$(read_man "$man1/flyloc.1.gz")" || fail "flyloc(1) does not point at flyloc-localize(1)"
localize_page=$(read_man "$man1/flyloc-localize.1.gz")
grep -q -- "--camera" <<<"$localize_page" || fail "flyloc-localize(1) has no --camera"
name=$(grep -A1 "^NAME" <<<"$localize_page")
grep -Eq "flyloc-localize +- " <<<"$name" ||
  fail "flyloc-localize(1)'s NAME is not flyloc-localize"

# Bash completion: COMPREPLY for a few command lines (cursor on the last word).
completion=$root/usr/share/bash-completion/completions/flyloc
complete_line() {
  (cd "$dir" && bash -c '. "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _flyloc; printf "%s\n" "${COMPREPLY[@]}"' \
     _ "$completion" "$@")
}
[ "$(complete_line flyloc loc)" = localize ] || fail "completing 'flyloc loc': $(complete_line flyloc loc)"
[ "$(complete_line flyloc calibrate ca)" = camera ] || fail "completing 'flyloc calibrate ca'"
# (--came also completes --camera-mount and --camera-attitude.)
grep -qx -- --camera <<<"$(complete_line flyloc localize --came)" || fail "completing 'flyloc localize --came'"
[ "$(complete_line flyloc localize --tlog-c)" = --tlog-clock ] || fail "completing 'flyloc localize --tlog-c'"
grep -qx -- --quiet <<<"$(complete_line flyloc localize --camera x.yaml --qu)" || fail "completing after an option's value"
grep -qx families <<<"$(complete_line flyloc eval "")" || fail "completing 'flyloc eval '"
mkdir -p "$dir/cwd" && touch "$dir/cwd/flight.yaml"
files=$(cd "$dir/cwd" && bash -c '. "$1"; COMP_WORDS=(flyloc localize --camera fl); COMP_CWORD=3; _flyloc; echo "${COMPREPLY[*]}"' _ "$completion")
[ "$files" = flight.yaml ] || fail "completing a file name after --camera: '$files'"

# The Python module, imported from the unpacked package alone (docs/python.md).
if [ -n "$python" ]; then
  site=$root/usr/lib/python3/dist-packages
  [ -f "$site/flyloc/__init__.py" ] || fail "the package has no Python module in $site/flyloc"
  got=$(cd "$dir" && PYTHONPATH=$site PYTHONDONTWRITEBYTECODE=1 "$python" -c \
        'import flyloc, os; print(flyloc.__version__, os.path.dirname(flyloc.__file__))')
  [ "$got" = "$version $site/flyloc" ] || fail "import flyloc from the package: '$got'"
fi

# Debian's own checks: no error.
set +e
lintian --tag-display-limit 0 "$deb" >"$dir/lintian.log" 2>&1
rc=$?
set -e
cat "$dir/lintian.log"
if grep -q "^E:" "$dir/lintian.log" || [ $rc -ne 0 ]; then fail "lintian: errors (exit $rc)"; fi
