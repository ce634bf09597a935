#!/usr/bin/env bash
# Installs every Debian package deckhand needs, by name, from tools/deps/*.txt.
# Used by the README's Quick start and by .ci/run, so a new machine and CI install the same set.
#   tools/install-deps.sh            all groups
#   tools/install-deps.sh build      only tools/deps/build.txt
# A line "pkg @cmd" is satisfied when the command cmd is already on PATH (npm ships inside
# NodeSource's nodejs, which conflicts with Debian's npm package).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
groups=("$@")
if [ ${#groups[@]} -eq 0 ]; then
  groups=()
  for f in "$here"/deps/*.txt; do groups+=("$(basename "$f" .txt)"); done
fi
pkgs=()
for g in "${groups[@]}"; do
  f="$here/deps/$g.txt"
  [ -f "$f" ] || { echo "install-deps: no package list $f" >&2; exit 2; }
  while read -r line; do
    line=${line%%#*}; line=$(echo "$line" | xargs)
    [ -n "$line" ] && pkgs+=("$line")
  done < "$f"
done
missing=()
for entry in "${pkgs[@]}"; do
  read -r p cmd <<<"$entry"
  if [ -n "${cmd:-}" ] && command -v "${cmd#@}" >/dev/null 2>&1; then continue; fi
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
# The kernels (linux-image-amd64, -rt-amd64) are only for the VM tests, which build their own
# initramfs from the modules (tests/system/vmtest.py): INITRD=No stops Debian's kernel hook from
# generating one per kernel at install, and with none generated initramfs-tools' trigger has
# nothing to regenerate. On this machine that trigger alone took ~13 minutes of the install.
# (Through env: sudo would drop exported variables.)
apt=(env DEBIAN_FRONTEND=noninteractive INITRD=No apt-get)
[ -z "$sudo" ] || apt=("$sudo" "${apt[@]}")
"${apt[@]}" update -qq
"${apt[@]}" install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
