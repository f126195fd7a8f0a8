#!/usr/bin/env bash
# Runs the README's two commands inside a freshly bootstrapped Debian bookworm root, so
# that nothing installed by hand on this machine can hide a missing set-up step.
#
#   sudo bash tools/fresh-root-check.sh [--keep] [--source REF] [--no-sanitize]
#
# What it does (README "Development"):
#   1. A bare bookworm root (mmdebstrap --variant=minbase, this machine's apt sources) is
#      made once and cached as a tarball in $RELRAY_ROOT_CACHE
#      (default /var/cache/relray-fresh-root); it is rebuilt when older than 14 days.
#      Only minbase is in it: no compiler, no git, no CMake.
#   2. The tarball is unpacked into a temporary folder, /proc and /dev are mounted, and
#      the committed tree of this checkout (HEAD, or --source REF) is exported into it.
#   3. The README's render command and then its test command are taken from README.md
#      (the two fenced lines that start with `bash tools/install-deps.sh`) and run there
#      as written, with a clean environment; the render must write out/default.exr.
#   4. Then, in the same root, tools/sanitize-check.sh: a clang 14 build with ASan + UBSan,
#      the test suite under it (but for a few whole-render repeats), and each fuzz target
#      for 20 s (--no-sanitize skips it).
# Downloaded .deb files are kept in the cache folder between runs (they save the download,
# not the install: every package is still installed into the fresh root each time).
# Needs root (mmdebstrap, mount, chroot). Exits non-zero on the first failure.
set -euo pipefail

keep=0
ref=HEAD
sanitize=1
while [ $# -gt 0 ]; do
  case "$1" in
  --keep) keep=1 ;;
  --source) ref="$2"; shift ;;
  --no-sanitize) sanitize=0 ;;
  -h | --help) sed -n '2,22p' "$0"; exit 0 ;;
  *) echo "fresh-root-check: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

if [ "$(id -u)" -ne 0 ]; then
  echo "fresh-root-check: needs root (mmdebstrap, mount and chroot); run it with sudo" >&2
  exit 2
fi

repo=$(cd "$(dirname "$0")/.." && pwd)
cache=${RELRAY_ROOT_CACHE:-/var/cache/relray-fresh-root}
sources=/etc/apt/sources.list.d/debian.sources
[ -f "$sources" ] || sources=/etc/apt/sources.list
tarball="$cache/bookworm-minbase.tar"
mkdir -p "$cache/archives/partial"

stamp() { date +%s; }
t_start=$(stamp)
say() { echo "fresh-root-check: [$(($(stamp) - t_start)) s] $*"; }

# The two commands, exactly as the README gives them.
render_cmd=$(grep -E '^bash tools/install-deps.sh && .* build/relray render ' "$repo/README.md" | head -n 1)
test_cmd=$(grep -E '^bash tools/install-deps.sh && .* ctest ' "$repo/README.md" | head -n 1)
if [ -z "$render_cmd" ] || [ -z "$test_cmd" ]; then
  echo "fresh-root-check: README.md has no render or test command line starting with 'bash tools/install-deps.sh'" >&2
  exit 1
fi

if ! command -v mmdebstrap >/dev/null 2>&1; then
  say "installing mmdebstrap"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends mmdebstrap >/dev/null
fi

if [ ! -s "$tarball" ] || [ -n "$(find "$tarball" -mtime +14 2>/dev/null)" ]; then
  say "bootstrapping a minbase bookworm root (cached in $tarball)"
  mmdebstrap --quiet --variant=minbase --format=tar bookworm "$tarball.partial" "$sources"
  mv "$tarball.partial" "$tarball"
else
  say "using the cached minbase root $tarball"
fi

root=$(mktemp -d /var/tmp/relray-fresh-root.XXXXXX)
cleanup() {
  for m in var/cache/apt/archives dev/pts dev proc; do
    mountpoint -q "$root/$m" 2>/dev/null && umount -l "$root/$m"
  done
  if [ "$keep" -eq 1 ]; then
    echo "fresh-root-check: root kept in $root"
  else
    rm -rf --one-file-system "$root"
  fi
}
trap cleanup EXIT

tar -xf "$tarball" -C "$root"
mount -t proc proc "$root/proc"
mount --bind /dev "$root/dev"
# Pseudo-terminals (the progress-bar test runs relray under script(1)).
mount --bind /dev/pts "$root/dev/pts"
mount --bind "$cache/archives" "$root/var/cache/apt/archives"
cp /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
# The committed tree only, as a new user gets it (no build folder, no local files).
mkdir -p "$root/relray"
git -C "$repo" archive --format=tar "$ref" | tar -xf - -C "$root/relray"
say "exported $(git -C "$repo" rev-parse --short "$ref") into $root/relray"

in_root() {
  # RELRAY_REQUIRE_TMPFS=1: the full-disk tests (they mount a tmpfs) fail rather than
  # skip if they cannot mount one here, so CI cannot pass with them silently skipped.
  # RELRAY_REQUIRE_SLURM=1: likewise the real Slurm test (tools/slurm-check.sh), which
  # fails rather than skips without root or slurm-wlm.
  chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb CI="${CI:-}" RELRAY_REQUIRE_TMPFS=1 \
    RELRAY_REQUIRE_SLURM=1 \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    /bin/bash -c "cd /relray && $1"
}

say "README render command: $render_cmd"
in_root "$render_cmd"
if [ ! -s "$root/relray/out/default.exr" ]; then
  echo "fresh-root-check: the render command did not write out/default.exr" >&2
  exit 1
fi
say "out/default.exr written ($(stat -c %s "$root/relray/out/default.exr") bytes)"

say "README test command: $test_cmd"
in_root "$test_cmd"
say "passed: both README commands work on a fresh bookworm root"

if [ "$sanitize" -eq 1 ]; then
  say "sanitizer check: bash tools/sanitize-check.sh"
  in_root "bash tools/sanitize-check.sh"
  say "passed: clang + ASan + UBSan build, its test suite and the fuzz targets"
fi
