#!/usr/bin/env bash
# Renders every scene in scenes/ (and a few variants that exercise other render-plan
# stages) with two relray binaries and compares the EXR files byte for byte. Used to show
# that a refactor changes no pixel and no metadata:
#   bash tools/compare-renders.sh OLD_BINARY NEW_BINARY [spp]
# Exits 1 if any pair differs. --reproducible makes the files byte-comparable.
set -euo pipefail
old=$1
new=$2
spp=${3:-2}
repo=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d /tmp/relray-compare.XXXXXX)
trap 'rm -rf "$work"' EXIT
variants=(
  ""
  "--set camera.velocity.beta=0"
  "--set camera.velocity.rapidity=12"
  "--set camera.velocity.beta=0.9 --set camera.velocity.direction=[0,0,-1]"
  "--set render.effects={\"aberration\":true,\"doppler\":false,\"searchlight\":true}"
  "--set render.spectral.method=\"exact\""
  "--set output.aovs=[\"doppler\",\"depth\",\"world_direction\",\"normal\",\"object_id\",\"stderr\"]"
  "--set output.aovs=[]"
)
# At 1 spp the stderr AOV is refused (no sample variance): the AOV variant goes without it.
if [ "$spp" -lt 2 ]; then
  variants[6]="--set output.aovs=[\"doppler\",\"depth\",\"world_direction\",\"normal\",\"object_id\"]"
fi
fail=0
n=0
for scene in "$repo"/scenes/*.json; do
  # (scenes/ also holds worldline profiles: only scene files are rendered)
  grep -q '"relray-scene/1"' "$scene" || continue
  for i in "${!variants[@]}"; do
    v=${variants[$i]}
    name=$(basename "$scene" .json)-$i
    # shellcheck disable=SC2086
    "$old" render "$scene" --spp "$spp" --reproducible -o "$work/$name-old.exr" $v >/dev/null 2>"$work/err-old" || { echo "old failed: $name"; cat "$work/err-old"; fail=1; continue; }
    # shellcheck disable=SC2086
    "$new" render "$scene" --spp "$spp" --reproducible -o "$work/$name-new.exr" $v >/dev/null 2>"$work/err-new" || { echo "new failed: $name"; cat "$work/err-new"; fail=1; continue; }
    n=$((n + 1))
    if cmp -s "$work/$name-old.exr" "$work/$name-new.exr"; then
      echo "same    $name ($v)"
    else
      fail=1
      # Say what differs: the pixels (idiff, zero tolerance) and/or which attributes.
      if idiff -fail 0 -warn 0 "$work/$name-old.exr" "$work/$name-new.exr" >/dev/null 2>&1; then
        px="pixels identical"
      else
        px="PIXELS DIFFER ($(idiff -fail 0 -warn 0 "$work/$name-old.exr" "$work/$name-new.exr" 2>&1 | grep -m1 'pixels' | sed 's/^ *//' || true))"
      fi
      attrs=$(diff <(iinfo -v "$work/$name-old.exr" | tail -n +2) <(iinfo -v "$work/$name-new.exr" | tail -n +2) |
        sed -n 's/^[<>] *\([^ ]*\): .*/\1/p' | sort -u | tr '\n' ' ' || true)
      echo "DIFFER  $name ($v): $px; attributes differing: ${attrs:-none}"
    fi
  done
done
echo "compared $n renders: $([ $fail -eq 0 ] && echo all byte-identical || echo SOME DIFFER)"
exit $fail
