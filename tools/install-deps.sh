#!/usr/bin/env bash
# Installs everything relray's build, tests and tools need from Debian bookworm's
# packages, on a bare (minbase) system: nothing else is assumed present. Run as root (or
# with sudo available). Safe to run again: it installs only what is missing.
#
# Why each non-obvious package is here:
# - openimageio-tools: Debian's OpenImageIO CMake package declares imported targets for
#   its command-line programs (OpenImageIO::iconvert -> /usr/bin/iconvert), so
#   find_package(OpenImageIO) fails at configure time without them.
# - pkg-config: OpenColorIO is found through its .pc file (Debian's CMake config for it is
#   not on CMake's search path).
# - opencolorio-tools: ociocheck, which the test suite runs on data/config.ocio.
# - python3: tools/bench.py, tools/make_filmic_lut.py.
# - python3-openimageio: OIIO's Python binding, a third-party reader the EXR tests check
#   relray's id channels with (read_image("float") must give the integers).
# - python3-numpy: that binding returns pixels as numpy arrays, but Debian's package does
#   not depend on numpy.
# - python3-mpmath: arbitrary-precision Planck integrals against the CIE table, the
#   independent oracle of tests/e2e/colour_edges_test.cpp (tests/support/planck_reference.py:
#   a 1 K light's e^-17333 is beyond double).
# - pybind11-dev, python3-dev: the `relray` Python module (docs/python.md), built by CMake
#   with pybind11 against Debian's python3 (python3-dev has its headers).
# - python3-pytest: the Python API's tests (tests/python, run by ctest as python.api).
# - python3-matplotlib: the plot of docs/python.md's beta sweep, which those tests run.
# - ffmpeg: tools/frames-to-video.sh encodes frame sequences as MP4 (and its test runs it).
# - parallel: GNU parallel, for the README's one-line farm of frame ranges (tested).
# - fonts-dejavu-core: the frame labels of tools/frames-to-video.sh's contact sheets
#   (oiiotool --text needs a font file; without one the sheet is unlabelled).
# - libtinygltf-dev: glTF 2.0 loading (a shared library built on libstb and nlohmann-json).
# - libstb-dev: stb_image.h and libstb, to read a glTF image's size from its header and
#   refuse it before decoding when it is too large (tinygltf links the same libstb).
# - libdraco-dev: Draco, to decode glTF primitives compressed by KHR_draco_mesh_compression.
# - libmeshoptimizer-dev: meshoptimizer, to decode EXT_meshopt_compression buffer views.
# - zlib1g-dev: zlib, which compresses a large scene's JSON in the EXR header (OpenEXR
#   links it too, but relray uses it directly).
# - libdeflate-dev: libdeflate, the encoder of the EXR outputs' ZIP and ZIPS blocks
#   (util/deflate.h; about 2.4 times zlib's speed at the same size).
# - libisal-dev: Intel ISA-L's igzip, kept as the benchmark's and tests' comparison encoder
#   only: faster than libdeflate, but its streams vary from run to run in relray's process
#   (docs/outputs.md, "Why not Intel ISA-L").
# - libssl-dev: OpenSSL's libcrypto, for the SHA-256 of scene files and of long arrays in
#   the header's compact scene.
# - libmurmurhash-dev: MurmurHash3_x86_32, the hash of the Cryptomatte AOVs' names (found
#   through its pkg-config file, libmurmurhash.pc; linked by the render module only).
# - slurm-wlm, munge: a real one-node Slurm (munged, slurmctld, slurmd, sbatch) for
#   tools/slurm-check.sh, the ctest test that runs tools/slurm-frames.sh as a job array
#   (slurm-wlm depends on munge already; it is named because the test runs munged itself).
#   Installing them starts no daemon where there is no init system (a chroot). Under
#   systemd, munge.service starts (with the key the package makes), while slurmctld and
#   slurmd start only once /etc/slurm/slurm.conf exists (their units' condition); the test
#   uses neither: it runs daemons of its own, on free ports, with a private munge socket.
# - clang: the second compiler (clang++ 14), used by tools/sanitize-check.sh and
#   tools/fuzz.sh; the project must build warning-free with it as with GCC.
# - libclang-rt-14-dev: clang 14's AddressSanitizer, UndefinedBehaviorSanitizer and
#   libFuzzer runtimes (-DRELRAY_SANITIZE=ON, -DRELRAY_FUZZ=ON).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libembree-dev libtbb-dev libglm-dev nlohmann-json3-dev libcli11-dev libtinygltf-dev
  libstb-dev libdraco-dev libmeshoptimizer-dev
  libopenimageio-dev openimageio-tools libopenexr-dev zlib1g-dev libdeflate-dev libisal-dev libssl-dev libmurmurhash-dev libopencolorio-dev opencolorio-tools
  libgtest-dev libbenchmark-dev
  python3 python3-openimageio python3-numpy python3-mpmath
  pybind11-dev python3-dev python3-pytest python3-matplotlib ffmpeg parallel fonts-dejavu-core
  slurm-wlm munge
  clang libclang-rt-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if ! command -v sudo >/dev/null 2>&1; then
    echo "install-deps: not root and no sudo: run this script as root" >&2
    exit 1
  fi
  SUDO="sudo"
fi
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
