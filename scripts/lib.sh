# Shared set-up for scripts/demo and scripts/test: dependencies, then the build in ./build.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
jobs=$(nproc 2>/dev/null || echo 2)
# Clones anywhere share ccache's entries: paths are hashed relative to the clone, not whole.
export CCACHE_BASEDIR="$root" CCACHE_NOHASHDIR=1

step() { printf '\n== %s\n' "$*"; }

configure_and_build() {  # configure_and_build DIR [CMAKE ARGS...]
  local dir=$1
  shift
  cmake -S . -B "$dir" -G Ninja -Wno-dev "$@" >/dev/null
  cmake --build "$dir" -j "$jobs"
}

step "dependencies"
scripts/install-deps
