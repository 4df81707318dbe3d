#!/usr/bin/env bash
# Installs what the VTK comparison needs (Debian's python3-vtk9, numpy, xvfb), then runs it
# under a virtual X server. Arguments go to vtk_compare.py (see its --help).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
missing=()
for p in python3-vtk9 python3-numpy xvfb xauth; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
exec xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 "$here/vtk_compare.py" "$@"
