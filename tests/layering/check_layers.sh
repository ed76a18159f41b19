#!/usr/bin/env bash
# Checks the module rules of docs/architecture.md ("Module map") against the sources and the build:
#   check_layers.sh includes SOURCE_DIR  every #include "m/..." in src/<module>/ names the module itself or one
#                                        it may use (its row of the table, and what those use in turn), and
#                                        CMakeLists.txt links each module to exactly the modules of its row
#   check_layers.sh sql SOURCE_DIR       no SQL statement is written outside src/store/
# Prints one line per violation (file:line: problem) and exits 1 if there is any, 0 otherwise.
set -euo pipefail
mode=${1:?usage: check_layers.sh includes|sql SOURCE_DIR}
root=${2:?usage: check_layers.sh includes|sql SOURCE_DIR}
doc=$root/docs/architecture.md

# "module dep dep ..." per row of the table between the module-map markers.
table() {
  awk '/<!-- module-map/ {on = 1; next} /<!-- \/module-map/ {on = 0} on && /^\| *[a-z]/ {
         split($0, c, "|"); m = c[2]; d = c[3]; gsub(/^ +| +$/, "", m); gsub(/^ +| +$/, "", d)
         if (m == "module") next
         if (d == "-") d = ""
         print m " " d }' "$doc"
}

if [[ $mode == sql ]]; then
  # A statement keyword followed by what follows it in SQL, in upper case as every statement here is written.
  pattern='(SELECT [^;]* FROM |INSERT INTO |INSERT OR |UPDATE [a-z_]+ SET |DELETE FROM |CREATE (TABLE|INDEX|VIEW|TRIGGER) |DROP TABLE |PRAGMA [a-z_]+|ATTACH DATABASE |SELECT (count|max|min|sum|avg|json_|coalesce)\(|^ *SELECT [a-z]|db_?\.prepare\()'
  found=$(cd "$root" && grep -rnE "$pattern" src --include='*.cpp' --include='*.hpp' | grep -v '^src/store/' || true)
  if [[ -n $found ]]; then
    echo "SQL outside src/store/ (put it behind a typed function in store/):"
    echo "$found"
    exit 1
  fi
  exit 0
fi

[[ $mode == includes ]] || { echo "check_layers.sh: unknown mode '$mode'" >&2; exit 2; }
declare -A direct
while read -r m deps; do direct[$m]="$deps"; done < <(table)
[[ ${#direct[@]} -gt 0 ]] || { echo "$doc: no module map table found"; exit 1; }

# Everything a module may include: its row, and recursively what those rows name.
closure() {
  local -A seen=()
  local stack=(${direct[$1]}) m
  while ((${#stack[@]})); do
    m=${stack[-1]}; unset 'stack[-1]'
    [[ -n ${seen[$m]:-} ]] && continue
    seen[$m]=1
    stack+=(${direct[$m]:-})
  done
  echo "${!seen[@]}"
}

status=0
for dir in "$root"/src/*/; do
  m=$(basename "$dir")
  if [[ -z ${direct[$m]+x} ]]; then
    echo "src/$m: a module missing from the module map of docs/architecture.md"; status=1; continue
  fi
  allowed=" $m $(closure "$m") "
  while IFS=: read -r file line dep; do
    if [[ $allowed != *" $dep "* ]]; then
      echo "${file#"$root"/}:$line: module '$m' includes '$dep/', which its row of the module map does not allow"
      status=1
    fi
  done < <(grep -rnoE '^\s*#\s*include\s*"[a-z_]+/' "$dir" | sed -E 's/#\s*include\s*"//; s/\/$//; s/:\s*/:/2')
done

# The build's links: volperf_module(<m> [MODULES ...] [PRIVATE_MODULES ...] ...) in CMakeLists.txt, one call
# possibly spread over several lines. Each must name exactly the modules of the table's row.
while read -r m deps; do
  want=$(tr ' ' '\n' <<<"$deps" | sed '/^$/d' | sort | tr '\n' ' ')
  have=$(awk -v m="$m" '
      $0 ~ "^volperf_module\\(" m "[ )]" {on = 1}
      on {line = line " " $0; if ($0 ~ /\)/) {on = 0}}
      END {print line}' "$root/CMakeLists.txt" |
    sed -E 's/^ *volperf_module\([a-z_]+//; s/\).*//' |
    awk '{mods = 0; for (i = 1; i <= NF; ++i) {
            if ($i == "MODULES" || $i == "PRIVATE_MODULES" || $i == "WHOLE_MODULES") {mods = 1; continue}
            if ($i ~ /^[A-Z_]+$/) {mods = 0; continue}
            if (mods) print $i }}' | sort | tr '\n' ' ')
  if [[ $want != "$have" ]]; then
    echo "CMakeLists.txt: volperf_module($m) links '${have% }' but the module map says '${want% }'"
    status=1
  fi
done < <(table)
exit $status
