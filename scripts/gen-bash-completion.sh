#!/usr/bin/env bash
# The bash completion of flyloc, at build time (apps/flyloc/CMakeLists.txt; docs/packaging.md):
# the commands, subcommands and options that `flyloc --completion-words` lists, written into one
# static script (completing runs nothing). After an option that takes a value it completes file
# names.
# Usage: scripts/gen-bash-completion.sh FLYLOC OUT
set -euo pipefail
flyloc=$1 out=$2
# shellcheck source=cli-commands.sh
. "$(dirname "$0")/cli-commands.sh"
flyloc_commands "$flyloc"

mkdir -p "$(dirname "$out")"
{
  cat <<'HEAD'
# bash completion for flyloc. Generated from `flyloc --completion-words` by
# scripts/gen-bash-completion.sh when flyloc is built: edit the CLI, not this file.

# _flyloc_words KIND PATH: the commands, flags (options without a value) or options (with a value)
# that may follow the command path PATH ("", "localize", "calibrate camera", ...).
_flyloc_words() {
  case "$1:$2" in
HEAD
  for p in "${cli_paths[@]}"; do
    # shellcheck disable=SC2086
    words=$("$flyloc" --completion-words $p)
    for kind in command flag option; do
      list=$(awk -v k="$kind" '$1 == k { printf "%s%s", sep, $2; sep = " " }' <<<"$words")
      if [ -n "$list" ]; then echo "    \"$kind:$p\") echo \"$list\" ;;"; fi
    done
  done
  cat <<'TAIL'
  esac
}

_flyloc() {
  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD - 1]} path="" i w
  # The command path so far: the words before the cursor that name a command of the path before
  # them (an option's value is skipped).
  for ((i = 1; i < COMP_CWORD; i++)); do
    w=${COMP_WORDS[i]}
    if [[ " $(_flyloc_words option "$path") " == *" $w "* ]]; then
      ((i++))
    elif [[ " $(_flyloc_words command "$path") " == *" $w "* ]]; then
      path=${path:+$path }$w
    fi
  done
  if [[ COMP_CWORD -gt 1 && " $(_flyloc_words option "$path") " == *" $prev "* ]]; then
    compopt -o filenames 2>/dev/null
    mapfile -t COMPREPLY < <(compgen -f -- "$cur")
  elif [[ $cur == -* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "$(_flyloc_words flag "$path") $(_flyloc_words option "$path")" -- "$cur")
  else
    mapfile -t COMPREPLY < <(compgen -W "$(_flyloc_words command "$path")" -- "$cur")
  fi
}
complete -F _flyloc flyloc
TAIL
} >"$out.tmp"
mv "$out.tmp" "$out"
