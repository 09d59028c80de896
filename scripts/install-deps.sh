#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Installs the Debian packages p4pcal builds against, only those that are missing.
# Idempotent; runs apt-get as root, through sudo otherwise.
set -euo pipefail
packages=(cmake ninja-build g++ pkg-config libeigen3-dev libceres-dev libopencv-dev
          libyaml-cpp-dev libgflags-dev libgoogle-glog-dev libgtest-dev libgmock-dev
          libbenchmark-dev libjpeg-dev libpng-dev libdeflate-dev clang libclang-rt-14-dev python3
          # the Python module and its tests (python/), the man pages, the .deb (dpkg-shlibdeps)
          python3-dev pybind11-dev python3-numpy python3-pytest python3-opencv python3-pandas
          help2man dpkg-dev
          # the packages' check (lintian), the cluster test (Dask's bag on a distributed LocalCluster), the venv test
          lintian python3-dask python3-distributed python3-venv
          # the report's test in a real browser (tests/formats/report_browser_test.py)
          chromium chromium-driver python3-selenium
          # mrcal as the oracle of the .cameramodel files (tests/python/test_mrcal_oracle.py); never linked
          mrcal python3-mrcal)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
