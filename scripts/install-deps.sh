#!/usr/bin/env bash
# Installs every Debian 12 package the project needs to build, test and run.
# Idempotent: when everything is already installed it changes nothing and asks no mirror.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache git pkg-config
  libeigen3-dev liboctomap-dev libompl-dev libfcl-dev libpcl-dev
  libembree-dev libassimp-dev libgeographiclib-dev
  libproj-dev proj-data libzip-dev unzip libxml2-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcpp-httplib-dev chromium
)
# The report page is bundled with node at build time; a node from elsewhere (with its own
# npm) is fine, else Debian's.
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  echo "install-deps: installing ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# Node packages, once per change of each lock file: three.js, esbuild and playwright-core for
# the report page (web/); laz-perf, an independent LAZ decoder the LAZ tests compare with
# (tests/file_formats/laz/, a test-time tool only).
root="$(cd "$(dirname "$0")/.." && pwd)"
for dir in "$root/web" "$root/tests/file_formats/laz"; do
  if [ "$dir/node_modules/.package-lock.json" -nt "$dir/package-lock.json" ]; then
    echo "install-deps: ${dir#"$root"/}/node_modules up to date"
  else
    echo "install-deps: npm ci in ${dir#"$root"/}/"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
  fi
done
