#!/bin/sh
# Installs the Debian 12 packages probe-tools builds and tests with. Idempotent:
# packages already present are not fetched again. Run as root (or with sudo). Arguments: more
# packages to install with them (scripts/fuzz.sh: clang and its libFuzzer runtime).
set -eu
pkgs="$* build-essential cmake ninja-build pkgconf perl
libopenexr-dev libimath-dev libopenimageio-dev openimageio-tools
libopencolorio-dev libgeographiclib-dev libceres-dev libcli11-dev
nlohmann-json3-dev libgtest-dev libhowardhinnant-date-dev libdeflate-dev tzdata jq"
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q '^install ok installed$' || missing="$missing $p"
done
if [ -z "$missing" ]; then
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
echo "install-deps: installing:$missing" >&2
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >&2
