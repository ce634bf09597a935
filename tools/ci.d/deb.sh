#!/usr/bin/env bash
# Packaging check (issue 8, docs/packaging.md): builds the amd64 .deb from build/release, runs
# lintian, installs it with apt as a user would, checks files, user, conffiles and the unit
# (systemd-analyze verify and security), runs the installed binary as the service user, upgrades
# to a newer build keeping an edited conffile, removes, purges and checks nothing is left.
# Then the arm64 package from build/aarch64 when CI built that flavour.
# Needs root (CI runs as root on Debian 12); changes the system only while it runs.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
out=$root/build/deb
release_dir=${DECKHAND_DEB_RELEASE_DIR:-build/release}
arm64_dir=${DECKHAND_DEB_ARM64_DIR:-build/aarch64}
unit=/lib/systemd/system/deckhand.service
config=/etc/deckhand/deckhand.toml

fail() {
  echo "deb: $*" >&2
  exit 1
}
[ "$(id -u)" -eq 0 ] || fail "needs root (installs and purges the package)"
for cmd in cpack lintian dpkg-deb apt-get systemd-analyze setpriv; do
  command -v "$cmd" >/dev/null || fail "$cmd missing: run tools/install-deps.sh packaging"
done
if dpkg-query -W -f='${Status}' deckhand 2>/dev/null | grep -q installed; then
  fail "a deckhand package is already installed; this check needs a system without it"
fi
# Whatever happens below, the system is left without the package.
cleanup() { dpkg --purge deckhand >/dev/null 2>&1 || true; }
trap cleanup EXIT

# package BUILD_DIR OUT_DIR [cpack -D ...]: the .deb of one flavour's build tree.
package() {
  local build=$1 dest=$2
  shift 2
  [ -x "$build/deckhand" ] || fail "$build/deckhand not built"
  # A tree configured before cmake/Packaging.cmake existed has no CPack config yet.
  [ -f "$build/CPackConfig.cmake" ] || cmake "$build" >/dev/null
  rm -rf "$dest"
  cpack -G DEB --config "$build/CPackConfig.cmake" -B "$dest" "$@" >"$dest.log" 2>&1 ||
    { cat "$dest.log" >&2; fail "cpack failed for $build"; }
  ls "$dest"/deckhand_*.deb
}

# lint_start DEB: lintian in the background (it takes the longest; the install checks run
# meanwhile). lint_wait: errors and warnings fail; info tags are shown. The one override is in
# packaging/lintian-overrides.
lint_pids=()
lint_start() {
  lintian --fail-on error,warning --info --tag-display-limit 0 "$1" >"$1.lintian" 2>&1 &
  lint_pids+=("$!:$1")
}
lint_wait() {
  local entry
  for entry in "${lint_pids[@]}"; do
    if ! wait "${entry%%:*}"; then
      grep -v 'root privileges' "${entry#*:}.lintian" >&2
      fail "lintian findings in $(basename "${entry#*:}")"
    fi
    echo "deb: lintian clean: $(basename "${entry#*:}")"
  done
}

field() { dpkg-deb -f "$1" "$2"; }

export SOURCE_DATE_EPOCH=${SOURCE_DATE_EPOCH:-$(git log -1 --format=%ct 2>/dev/null || echo 0)}
mkdir -p "$out"

# ---- amd64 ---------------------------------------------------------------------------------
deb=$(package "$release_dir" "$out/amd64")
echo "deb: built $(basename "$deb") ($(stat -c %s "$deb") bytes)"
[ "$(field "$deb" Architecture)" = amd64 ] || fail "Architecture is not amd64"
version=$(field "$deb" Version)
lint_start "$deb"

# ---- arm64, when CI built the aarch64 flavour --------------------------------------------------
if [ -x "$arm64_dir/deckhand" ]; then
  arm=$(package "$arm64_dir" "$out/arm64")
  echo "deb: built $(basename "$arm") ($(stat -c %s "$arm") bytes)"
  [ "$(field "$arm" Architecture)" = arm64 ] || fail "$(basename "$arm"): Architecture not arm64"
  info=$(dpkg-deb -I "$arm")
  grep -qx ' Architecture: arm64' <<<"$info" || fail "dpkg-deb -I: not arm64: $info"
  dpkg-deb -x "$arm" "$out/arm64/root"
  # ELF, 64-bit, little-endian, e_machine 0xb7 (EM_AARCH64) at offset 18.
  elf=$(od -An -tx1 -N20 "$out/arm64/root/usr/bin/deckhand" | tr -d ' \n')
  grep -q '^7f454c46020101.\{22\}b700$' <<<"$elf" ||
    fail "$(basename "$arm"): /usr/bin/deckhand is not an AArch64 ELF"
  lint_start "$arm"
else
  echo "deb: $arm64_dir not built; arm64 package skipped"
fi

gpio_before=$(getent group gpio >/dev/null && echo yes || echo no)
apt-get install -y -qq --no-install-recommends "$deb" >/dev/null
for f in /usr/bin/deckhand "$unit" "$config" /etc/deckhand/cameras/cam-moire.toml \
  /etc/deckhand/targets/mt1.toml /etc/deckhand/targets/h1.toml \
  /usr/share/doc/deckhand/copyright /usr/share/doc/deckhand/changelog.gz \
  /usr/share/man/man1/deckhand.1.gz /lib/udev/rules.d/60-deckhand-gpio.rules; do
  [ -e "$f" ] || fail "$f not installed"
done
[ -x /usr/bin/deckhand ] || fail "/usr/bin/deckhand not executable"
# The camera model deckhand.toml names must resolve next to it.
model=$(sed -n 's/^model *= *"\([^"]*\)".*/\1/p' "$config" | head -1)
[ -f "/etc/deckhand/$model" ] || fail "$config names model '$model', not installed"
dpkg-query -W -f='${Conffiles}\n' deckhand | grep -q "$config" || fail "$config not a conffile"
[ "$(dpkg-query -W -f='${Conffiles}\n' deckhand | grep -c /etc/deckhand/)" -eq \
  "$(find /etc/deckhand -type f | wc -l)" ] || fail "not every file in /etc/deckhand is a conffile"

getent passwd deckhand >/dev/null || fail "user deckhand not created"
[ "$(getent passwd deckhand | cut -d: -f6,7)" = /var/lib/deckhand:/usr/sbin/nologin ] ||
  fail "user deckhand: unexpected home or shell: $(getent passwd deckhand)"
[ "$(id -u deckhand)" -lt 1000 ] || fail "deckhand is not a system user"
for g in video dialout gpio; do
  id -nG deckhand | tr ' ' '\n' | grep -qx "$g" || fail "deckhand not in group $g"
done
[ "$(stat -c %U:%a /var/lib/deckhand)" = deckhand:750 ] || fail "/var/lib/deckhand owner/mode"
# Not enabled on install (docs/packaging.md: the config must be edited first).
[ ! -e /etc/systemd/system/multi-user.target.wants/deckhand.service ] ||
  fail "deckhand.service was enabled on install"

# systemd-analyze verify needs no running systemd; it checks the unit's syntax, ExecStart's
# binary and the directives this systemd knows. Any message is a finding. Its man: check runs
# man(1), which minimal images lack, so the page is looked up here only where man exists.
verify=$(systemd-analyze verify --man=no "$unit" 2>&1) || fail "systemd-analyze verify: $verify"
[ -z "$verify" ] || fail "systemd-analyze verify: $verify"
echo "deb: systemd-analyze verify clean"
if command -v man >/dev/null; then
  man -w deckhand >/dev/null || fail "man deckhand(1) (the unit's Documentation=) not found"
fi
# Exposure score (0 = locked down, 10 = unprotected); the threshold catches a lost directive.
systemd-analyze security --offline=yes --threshold=25 "$unit" | tail -1 ||
  fail "systemd-analyze security: exposure above 2.5 (see the table above)"

# The installed binary, as the service user (reads the config as the daemon will).
as_daemon() { setpriv --reuid=deckhand --regid=deckhand --init-groups -- "$@"; }
as_daemon /usr/bin/deckhand version --self-check
as_daemon /usr/bin/deckhand run --check-config --config "$config"

# ---- upgrade keeps an edited conffile and the user --------------------------------------------
echo "# edited by deb.sh" >>"$config"
uid=$(id -u deckhand)
# The same package with a higher version: repacked, not rebuilt (cpack would strip again).
rm -rf "$out/upgrade" && mkdir -p "$out/upgrade"
dpkg-deb -R "$deb" "$out/upgrade/tree"
sed -i "s/^Version: .*/Version: $version+ci1/" "$out/upgrade/tree/DEBIAN/control"
# The new version changes two conffiles: one the administrator edited (dpkg keeps the local one
# and leaves the package's as .dpkg-dist) and one they did not (dpkg takes the new one).
echo "# new in $version+ci1" >>"$out/upgrade/tree$config"
echo "# new in $version+ci1" >>"$out/upgrade/tree/etc/deckhand/targets/h1.toml"
(cd "$out/upgrade/tree" && find . -path ./DEBIAN -prune -o -type f -printf '%P\0' | sort -z |
  xargs -0 md5sum >DEBIAN/md5sums)
next=$out/upgrade/deckhand_${version}+ci1_amd64.deb
dpkg-deb -Zxz --root-owner-group -b "$out/upgrade/tree" "$next" >/dev/null
apt-get install -y -qq --no-install-recommends -o Dpkg::Options::=--force-confdef \
  -o Dpkg::Options::=--force-confold "$next" >/dev/null
[ "$(dpkg-query -W -f='${Version}' deckhand)" = "$version+ci1" ] || fail "upgrade not installed"
tail -1 "$config" | grep -qx "# edited by deb.sh" || fail "upgrade lost the edit to $config"
tail -1 "$config.dpkg-dist" | grep -qx "# new in $version+ci1" ||
  fail "upgrade: the package's new $config is not kept as $config.dpkg-dist"
tail -1 /etc/deckhand/targets/h1.toml | grep -qx "# new in $version+ci1" ||
  fail "upgrade did not update the unedited conffile /etc/deckhand/targets/h1.toml"
[ "$(id -u deckhand)" = "$uid" ] || fail "upgrade re-created the user"
echo "deb: upgrade $version -> $version+ci1 kept the edited $config (new one as .dpkg-dist)," \
  "updated an unedited conffile, kept the user"

# ---- remove keeps config and user; purge removes them ------------------------------------------
dpkg --remove deckhand >/dev/null
[ ! -e /usr/bin/deckhand ] || fail "remove left /usr/bin/deckhand"
[ -f "$config" ] || fail "remove deleted $config"
getent passwd deckhand >/dev/null || fail "remove deleted the user"
dpkg --purge deckhand >/dev/null
[ ! -e /etc/deckhand ] || fail "purge left /etc/deckhand"
[ ! -e /var/lib/deckhand ] || fail "purge left /var/lib/deckhand"
! getent passwd deckhand >/dev/null || fail "purge left the user deckhand"
! getent group deckhand >/dev/null || fail "purge left the group deckhand"
[ ! -e "$unit" ] || fail "purge left $unit"
if [ "$gpio_before" = no ]; then
  ! getent group gpio >/dev/null || fail "purge left the gpio group the package created"
fi
echo "deb: amd64 install, upgrade, remove and purge ok"

lint_wait
echo "deb: passed"
