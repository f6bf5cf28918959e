# tests/cli/python.sh, sourced by the CLI tests: sets $python to a Python 3 that imports numpy and Pillow (what
# image_check.py reads images with) and puts tests/cli on PYTHONPATH. python3 on PATH, else Debian's
# /usr/bin/python3, which python3-numpy and python3-pil serve when PATH leads to another one (pyenv's, a virtual
# environment's). Neither: the test fails here and says what is missing (the CLI tests have no skip:
# tests/skip_rule.h).
python=
for candidate in python3 /usr/bin/python3; do
  if "$candidate" -c 'import numpy, PIL' >/dev/null 2>&1; then python=$candidate; break; fi
done
if [[ -z $python ]]; then
  echo "FAIL: no python3 here imports numpy and Pillow (Debian: python3-numpy, python3-pil; tools/install-deps.sh installs them)"
  exit 1
fi
export PYTHONPATH="$(dirname "${BASH_SOURCE[0]}")${PYTHONPATH:+:$PYTHONPATH}"
