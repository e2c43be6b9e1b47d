#!/usr/bin/env bash
# Installs every Debian package topex's build, tests and demo need, then configures and builds
# Release into build/. Safe to run again: it skips apt when everything is already installed.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libpcl-dev liboctomap-dev libtbb-dev libspdlog-dev libfmt-dev
  libqhull-dev libyaml-cpp-dev libgtest-dev libgmock-dev libcli11-dev libbenchmark-dev libassimp-dev
  python3 python3-matplotlib python3-numpy
  nlohmann-json3-dev nodejs
  libssl-dev                # SHA-256 for MAVLink message signing
  clang libclang-rt-14-dev  # the libFuzzer targets in fuzz/ (bench/fuzz.sh)
  stress-ng                 # the other process that saturates the cores (bench/overload.sh)
)
# Some nodejs builds bundle npm and conflict with Debian's npm package: ask for it only if absent.
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "setup: all packages present"
fi

# node-mavlink, the independent implementation the MAVLink codec is cross-checked against.
if [ ! -d tools/mavlink_peer/node_modules ]; then
  echo "setup: installing the MAVLink cross-check peer (npm ci in tools/mavlink_peer)"
  (cd tools/mavlink_peer && npm ci --no-audit --no-fund)
fi

werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DTOPEX_WERROR="$werror" >/dev/null
cmake --build build -j"$(nproc)"
