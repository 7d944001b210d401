#!/usr/bin/env bash
# Makes (or brings up to date) the project's Python virtual environment, .venv, and installs
# the `pursuit` package into it from crates/py: pip builds the abi3 wheel with maturin
# (fetched from the package registry into pip's isolated build environment), then installs it
# with its test, pygame, Ray Tune, Stable-Baselines3 and RLlib extras (torch among them: about
# 5 GB from the registry). Nothing else is installed by hand.
#
# Every package is installed at the version recorded in scripts/python-constraints.txt (the
# versions CI tests), so that a fresh machine gets the environment the suite passed on:
#   scripts/python-env.sh            # .venv with pursuit[test,human,ray,sb3,rllib], pinned
#   scripts/python-env.sh latest     # the same extras at the newest releases (what
#                                    # `pip install crates/py[...]` gives a user today)
#   scripts/python-env.sh refresh    # a fresh .venv at the newest releases, then rewrites
#                                    # scripts/python-constraints.txt from it; run the tests
#                                    # (scripts/test.sh) before committing the new file
#   scripts/python-env.sh bench      # pinned, and mpe2 1.1.1 (simple_tag_v3) for the benchmark
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-python3}
mode=${1:-pinned}
constraints=scripts/python-constraints.txt
case "$mode" in
  pinned | bench | latest) ;;
  refresh) rm -rf .venv ;;
  *) echo "scripts/python-env.sh: unknown mode '$mode' (pinned, latest, refresh or bench)" >&2; exit 2 ;;
esac
if ! [ -x .venv/bin/python ]; then
  "$python" -m venv .venv
fi
extras="test,human,ray,sb3,rllib"
if [ "$mode" = latest ] || [ "$mode" = refresh ]; then
  .venv/bin/python -m pip install --quiet --upgrade --upgrade-strategy eager "crates/py[$extras]"
else
  # -c pins the install; PIP_CONSTRAINT reaches pip's isolated build environment too
  # (maturin's version).
  PIP_CONSTRAINT="$PWD/$constraints" .venv/bin/python -m pip install --quiet -c "$constraints" "crates/py[$extras]"
fi
if [ "$mode" = refresh ]; then
  maturin=$(.venv/bin/python -m pip index versions maturin 2>/dev/null | head -1 | sed -E 's/^maturin \((.*)\)$/\1/')
  python_version=$(.venv/bin/python -c 'import platform; print(platform.python_version())')
  {
    echo "# The Python test environment CI tests: every package scripts/python-env.sh installs, at the"
    echo "# versions of its last refresh (scripts/python-env.sh refresh, on $(date +%Y-%m-%d), Python $python_version,"
    echo "# $(uname -s) $(uname -m)). Installed with pip's -c, so a package another platform does not need is"
    echo "# simply not installed; maturin is the wheel's build backend."
    echo "maturin==$maturin"
    .venv/bin/python -m pip freeze --exclude pursuit
  } > "$constraints"
  echo "wrote $constraints; run scripts/test.sh before committing it"
fi
if [ "$mode" = bench ]; then
  # 1.1.1 is the last mpe2 with simple_tag_v3, the environment the speed goal names.
  .venv/bin/python -m pip install --quiet "mpe2==1.1.1"
fi
