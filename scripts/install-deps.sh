#!/usr/bin/env bash
# Installs every Debian (bookworm) package that snapplan's build, tests and benchmarks need.
# Run as root (or through sudo). Safe to run again.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libeigen3-dev libsuitesparse-dev nlohmann-json3-dev libcli11-dev coinor-libipopt-dev libnlopt-cxx-dev libfcl-dev
  cyclonedds-dev cyclonedds-tools  # the service types: idlc is in -tools, which -dev only recommends
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format                # CI: scripts/check-format.sh
  clang libclang-rt-14-dev    # tests: the fuzz targets (libFuzzer, sanitizers; tests/fuzz/)
  openssl                     # tests: a test CA and identities for DDS Security (scripts/make-security.sh)
  python3 python3-jsonschema  # tests: the JSON Schemas are checked against real files
  python3-dev pybind11-dev python3-numpy  # the Python module (python/)
  python3-pytest              # tests: the Python module and the exports' independent readers
  chromium                    # tests: `snapplan plot` pictures rendered in a real browser
  coinor-libbonmin-dev        # tests only: Bonmin is the reference MIQP solver (never linked into the product)
)
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "snapplan: all build dependencies are installed"
