#!/usr/bin/env bash
# Fails when a library includes a header of a layer it must not depend on.
# Usage: check_layering.sh [ROOT]   (ROOT defaults to the repository root)
#
# Layers (ALLOWED below; README.md, "Folder map"): robot and fluid include nothing of
# ours but themselves; scenes only tools (tools/config); engine robot, fluid, scenes and
# tools; controller robot and tools. experiments may use everything and tools/ nothing of
# ours (neither is checked here). BANNED_3P keeps Bullet, FCL, OSMesa and the others out
# of the libraries that must not see them. Files under <lib>/tools/ and <lib>/bench/ are
# programs, not the library: they may also use tools/config and third parties.
set -uo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}

declare -A ALLOWED=(
  [robot]="robot"
  [fluid]="fluid"
  [scenes]="scenes tools"
  [engine]="engine robot fluid scenes tools"
  [controller]="controller robot tools"
)
# Third-party headers a layer must not see (regex on the include path).
declare -A BANNED_3P=(
  [robot]='^(btBulletDynamicsCommon|btBulletCollisionCommon|Bullet|bullet|fcl|GL|opencv2|yaml-cpp|nlohmann)/?'
  [fluid]='^(btBulletDynamicsCommon|btBulletCollisionCommon|Bullet|bullet|fcl|GL|opencv2|yaml-cpp|nlohmann)/?'
  [scenes]='^(btBulletDynamicsCommon|btBulletCollisionCommon|Bullet|bullet|fcl|GL|opencv2)/?'
  [controller]='^(btBulletDynamicsCommon|btBulletCollisionCommon|Bullet|bullet|fcl|GL)/?'
)
OURS='robot|fluid|scenes|engine|controller|experiments|tools|notebooks_export'

status=0
for lib in "${!ALLOWED[@]}"; do
  [ -d "$root/$lib" ] || continue
  while IFS= read -r -d '' f; do
    rel=${f#"$root/"}
    case "$rel" in "$lib"/tools/*|"$lib"/bench/*) program=1 ;; *) program=0 ;; esac
    while IFS= read -r line; do
      inc=$(sed -nE 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]([^>"]+)[>"].*/\1/p' <<<"$line")
      [ -n "$inc" ] || continue
      top=${inc%%/*}
      if [[ "$inc" == */* && "$top" =~ ^($OURS)$ ]]; then
        ok=0
        for a in ${ALLOWED[$lib]}; do [ "$top" = "$a" ] && ok=1; done
        [ "$program" = 1 ] && [ "$top" = tools ] && ok=1
        [ "$program" = 1 ] && [ "$top" = "$lib" ] && ok=1
        if [ "$ok" = 0 ]; then
          echo "layering: $rel includes \"$inc\": $lib/ may use only: ${ALLOWED[$lib]}" >&2
          status=1
        fi
      elif [ "$program" = 0 ] && [ -n "${BANNED_3P[$lib]:-}" ] && [[ "$inc" =~ ${BANNED_3P[$lib]} ]]; then
        echo "layering: $rel includes <$inc>: $lib/ must not depend on that third party" >&2
        status=1
      fi
    done < <(grep -E '^[[:space:]]*#[[:space:]]*include' "$f")
  done < <(find "$root/$lib" -type f \( -name '*.h' -o -name '*.hpp' -o -name '*.cpp' -o -name '*.cc' \) -print0)
done
[ "$status" = 0 ] && echo "layering: ok"
exit $status
