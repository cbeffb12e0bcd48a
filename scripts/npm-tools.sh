#!/usr/bin/env bash
# Installs the Node tools the export tests run (docs/exports.md "Tests"): the Khronos glTF validator and three.js
# (its IESLoader), pinned, into build/npm-tools (never committed). Installs Debian's nodejs and npm first when no
# `node`/`npm` is on the PATH. Idempotent: does nothing when the pinned versions are already there.
# Usage: scripts/npm-tools.sh [DIR]   (default build/npm-tools)
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build/npm-tools}"
packages=(gltf-validator@2.0.0-dev.3.10 three@0.187.0)

if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  SUDO=; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  echo "npm-tools: installing Debian's nodejs and npm"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-remove --no-install-recommends nodejs npm
fi

have() {  # package@version installed in $dir?
  local name="${1%@*}" version="${1##*@}"
  [[ -f "$dir/node_modules/$name/package.json" ]] &&
    grep -q "\"version\": *\"$version\"" "$dir/node_modules/$name/package.json"
}
missing=()
for p in "${packages[@]}"; do have "$p" || missing+=("$p"); done
if ((${#missing[@]} == 0)); then
  echo "npm-tools: ${packages[*]} present in $dir"
  exit 0
fi
mkdir -p "$dir"
echo "npm-tools: installing ${missing[*]} into $dir (node $(node --version))"
npm install --prefix "$dir" --no-audit --no-fund --no-save --loglevel=error "${packages[@]}"
for p in "${packages[@]}"; do
  have "$p" || { echo "npm-tools: $p did not install into $dir" >&2; exit 1; }
done
echo "npm-tools: done"
