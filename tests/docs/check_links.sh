#!/usr/bin/env bash
# Every relative link of README.md and docs/*.md names a file or folder of the repository, and every
# Markdown image exists. External links (http, https, mailto) are not followed: tests run offline.
#   tests/docs/check_links.sh SOURCE_DIR
set -euo pipefail
src=$(cd "$1" && pwd)
cd "$src"
bad=0 checked=0
for doc in README.md docs/*.md; do
  dir=$(dirname "$doc")
  # ](target) of links and images, outside code spans is good enough: code rarely holds "](".
  while IFS= read -r target; do
    target=${target%%#*}             # an anchor within the file
    target=${target%% *}             # a title after the path
    [[ -n "$target" ]] || continue
    case "$target" in http://*|https://*|mailto:*) continue ;; esac
    checked=$((checked + 1))
    if [[ ! -e "$dir/$target" ]]; then
      echo "FAILED: $doc links to '$target', which does not exist (from $dir/)" >&2
      bad=1
    fi
  done < <(grep -o '\](\([^)]*\))' "$doc" | sed -E 's/^\]\((.*)\)$/\1/')
done
[[ $checked -gt 0 ]] || { echo "FAILED: no relative link found; is the pattern broken?" >&2; exit 1; }
[[ $bad == 0 ]] && echo "links: all $checked relative links resolve"
exit $bad
