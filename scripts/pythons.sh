# The CPython interpreters of this machine, for the per-interpreter wheels. Sourced by
# scripts/build_wheel.sh and scripts/check_wheel.sh.
#   find_python 3.9   prints the path of a working CPython 3.9, or nothing
#   python_tag PY     prints PY's wheel tag (cp39, ...)
# An interpreter is looked for as pythonX.Y on PATH, then in pyenv's versions
# ($PYENV_ROOT, default ~/.pyenv: its shims answer only for the selected version), then in
# /usr/local/bin and /usr/bin. $PYTHON (default python3) is taken first for its own version.
SPIDAR_PYTHON_VERSIONS="3.9 3.10 3.11 3.12 3.13"

python_tag() {
  "$1" -c 'import sys; print(f"cp{sys.version_info[0]}{sys.version_info[1]}")'
}

find_python() {
  local v=$1 c
  local candidates=("${PYTHON:-python3}" "python$v")
  for c in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/"$v".*/bin/python"$v" /usr/local/bin/python"$v" /usr/bin/python"$v"; do
    candidates+=("$c")
  done
  for c in "${candidates[@]}"; do
    c=$(command -v "$c" 2>/dev/null) || continue
    if "$c" -c "import sys; sys.exit(not (sys.implementation.name == 'cpython' and '%d.%d' % sys.version_info[:2] == '$v'))" \
        2>/dev/null; then
      echo "$c"
      return 0
    fi
  done
  return 1
}
