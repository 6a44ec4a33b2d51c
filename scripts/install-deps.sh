#!/usr/bin/env bash
# Installs the Debian packages hcpp needs, only those missing. Idempotent; needs root (or sudo).
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libgdal-dev gdal-bin libproj-dev proj-bin
  libeigen3-dev libopencv-dev
  libtorch-dev libopenblas0-pthread
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev zlib1g-dev
)
# --sanitizers (scripts/test.sh --sanitize, scripts/fuzz.sh): clang and its compiler-rt, which
# holds the ASan, UBSan and libFuzzer run-times (without recommends, clang alone lacks them).
if [ "${1:-}" = "--sanitizers" ]; then
  packages+=(clang libclang-rt-dev)
fi

missing=()
for pkg in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
  else
    echo "install-deps: missing packages (${missing[*]}) and not root: run as root or install sudo" >&2
    [ ${#missing[@]} -eq 0 ] || exit 1
  fi
fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all ${#packages[@]} packages already installed"
fi

# libtorch's linear layers go through libblas.so.3; the reference BLAS is ~40x slower than OpenBLAS.
blas=$(update-alternatives --query libblas.so.3-x86_64-linux-gnu 2>/dev/null | awk '/^Value:/ {print $2}')
if [[ "$blas" == *openblas* ]]; then
  echo "install-deps: libblas.so.3 -> $blas (OpenBLAS)"
else
  echo "install-deps: WARNING: libblas.so.3 resolves to '${blas:-unknown}', not OpenBLAS;" \
    "libtorch will be ~40x slower. Fix: apt-get install libopenblas0-pthread and" \
    "update-alternatives --set libblas.so.3-x86_64-linux-gnu <openblas path>" >&2
fi
