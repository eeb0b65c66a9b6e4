# Sourced by gen-man-pages.sh and gen-bash-completion.sh: every command path of the CLI, from the
# CLI itself (`flyloc --completion-words`, apps/flyloc/completion_words.cpp).
#   flyloc_commands FLYLOC: fills cli_paths ("" for flyloc itself, "localize", ..., "calibrate
#   camera", breadth first) and cli_desc[/path] (each command's one-line description; the key
#   has a "/" in front, as bash has no empty key).
declare -a cli_paths
declare -A cli_desc
flyloc_commands() {
  local flyloc=$1 i=0 p words kind name rest
  cli_paths=("")
  while [ "$i" -lt "${#cli_paths[@]}" ]; do
    p=${cli_paths[$i]}
    # shellcheck disable=SC2086  # the path's words are separate arguments
    words=$("$flyloc" --completion-words $p)
    while read -r kind name rest; do
      if [ "$kind" = command ]; then
        cli_paths+=("${p:+$p }$name")
        cli_desc["/${p:+$p }$name"]=$rest
      fi
    done <<<"$words"
    i=$((i + 1))
  done
}
