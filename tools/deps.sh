#!/bin/sh
# Installs Debian packages spate needs when they are missing (as root), or prints the command.
# Usage: tools/deps.sh [PACKAGE...]   (default: the build and test dependencies)
PKGS=${*:-"build-essential pkg-config libhdf5-dev hdf5-tools libinih-dev libcmocka-dev libgdal-dev gdal-bin libassimp-dev libcairo2-dev fonts-dejavu-core libxml2-utils"}
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then
  echo "spate: installing missing packages:$missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y --no-install-recommends $missing >/dev/null 2>&1 ||
    { apt-get update >/dev/null 2>&1 && apt-get install -y --no-install-recommends $missing; } ||
    { echo "spate: apt-get failed for:$missing" >&2; exit 1; }
else
  echo "spate: missing packages:$missing" >&2
  echo "install them with: sudo apt-get install$missing" >&2
  exit 1
fi
