#!/usr/bin/env bash
# Shared by ./scripts/run and ./scripts/test: install what is missing from scripts/packages.txt, then configure and build.
set -euo pipefail
HWM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

hwm_install_packages() {
  local missing=()
  while read -r pkg; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done < "$HWM_ROOT/scripts/packages.txt"
  if ((${#missing[@]})); then
    echo "hwm: installing missing Debian packages: ${missing[*]}"
    local sudo=""
    [[ $(id -u) -ne 0 ]] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

# hwm_build DIR BUILD_TYPE [extra cmake args...]   (HWM_BUILD_TARGETS: build only these targets)
hwm_build() {
  local dir="$1" type="$2"; shift 2
  cmake -S "$HWM_ROOT" -B "$dir" -DCMAKE_BUILD_TYPE="$type" "$@" >/dev/null
  # shellcheck disable=SC2086  # a space-separated target list
  cmake --build "$dir" -j"$(nproc)" ${HWM_BUILD_TARGETS:+--target $HWM_BUILD_TARGETS}
}
