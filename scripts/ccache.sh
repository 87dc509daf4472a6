# Sourced by setup.sh, sanitize.sh and fuzz.sh: compile through ccache when it is installed, with
# paths taken relative to the clone, so that a rebuild, another build folder or another clone on
# the same machine reuses what was compiled before. Sets NAVFUSE_LAUNCHER for cmake.
NAVFUSE_LAUNCHER=()
if command -v ccache > /dev/null; then
  export CCACHE_BASEDIR="$PWD"
  export CCACHE_NOHASHDIR=true
  export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-8G}"
  NAVFUSE_LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
