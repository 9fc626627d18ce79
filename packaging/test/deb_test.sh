#!/usr/bin/env bash
# `cpack -G DEB` of the build tree, then the two packages checked without touching this
# machine's dpkg database (docs/install.md):
#   1. dpkg-deb -I (fields) and dpkg-deb -x into a temporary root: the files where they belong,
#      and the unpacked program running a short trial with the data under its share/;
#   2. dpkg --root into a throwaway root with its own database (dpkg --admindir), which records
#      both packages as installed; --force-depends because that root has no other packages.
# Usage: deb_test.sh CPACK BUILD_DIR VERSION TMP
set -euo pipefail
cpack=$1 build=$2 version=$3 tmp=$4
rm -rf "$tmp" && mkdir -p "$tmp"
fail() { echo "deb_test: $*" >&2; exit 1; }

# The packages, made outside the build tree (-B): nothing is left in it but the manifest.
"$cpack" -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/out" >"$tmp/cpack.log" 2>&1 ||
  { cat "$tmp/cpack.log"; fail "cpack failed"; }
arch=$(dpkg --print-architecture)
deb=$tmp/out/canefollow_${version}_${arch}.deb
dev=$tmp/out/canefollow-dev_${version}_${arch}.deb
[ -f "$deb" ] || { ls "$tmp/out"; fail "no $deb"; }
[ -f "$dev" ] || { ls "$tmp/out"; fail "no $dev"; }

# Control fields.
field() { dpkg-deb -f "$1" "$2"; }
[ "$(field "$deb" Package)" = canefollow ] || fail "Package: $(field "$deb" Package)"
[ "$(field "$dev" Package)" = canefollow-dev ] || fail "Package: $(field "$dev" Package)"
[ "$(field "$deb" Version)" = "$version" ] || fail "Version: $(field "$deb" Version)"
[ "$(field "$deb" Architecture)" = "$arch" ] || fail "Architecture: $(field "$deb" Architecture)"
[ -n "$(field "$deb" Maintainer)" ] || fail "no Maintainer"
[ -n "$(field "$deb" Description)" ] || fail "no Description"
# dpkg-shlibdeps: the program's shared libraries as Debian packages (libc6, OpenCV, yaml-cpp).
depends=$(field "$deb" Depends)
for p in libc6 libopencv-core libyaml-cpp libapriltag; do
  grep -q "$p" <<<"$depends" || fail "Depends has no $p: $depends"
done
# Each is a package this machine has installed (a read-only query of its database): the names
# dpkg-shlibdeps wrote are real, and the versions satisfied where the program was built.
for p in $(sed 's/([^)]*)//g; s/,/ /g' <<<"$depends"); do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' ||
    fail "Depends names $p, which is not installed here"
done
devdepends=$(field "$dev" Depends)
for p in libeigen3-dev libopencv-dev libyaml-cpp-dev; do
  grep -q "$p" <<<"$devdepends" || fail "canefollow-dev Depends has no $p: $devdepends"
done
dpkg-deb -I "$deb" >"$tmp/info.txt"

# 1. Unpacked: the files where they belong.
root=$tmp/root
dpkg-deb -x "$deb" "$root"
dpkg-deb -x "$dev" "$root"
libdir=$(sed -n 's/^CMAKE_INSTALL_LIBDIR:PATH=//p' "$build/CMakeCache.txt")
for f in usr/bin/canefollow usr/bin/canefollow-mcu \
         usr/share/canefollow/scenarios/paper-path.yaml \
         usr/share/canefollow/config/paper-calibrated.yaml \
         usr/share/canefollow/tools/plot_trial.py \
         usr/share/doc/canefollow/install.md \
         usr/share/doc/canefollow/examples/70-canefollow.rules \
         usr/lib/systemd/system/canefollow.service \
         "usr/$libdir/libcanefollow_geometry.a" \
         "usr/$libdir/cmake/canefollow/canefollowConfig.cmake" \
         usr/include/canefollow/kinematics/mecanum.hpp; do
  [ -e "$root/$f" ] || fail "missing /$f in the packages"
done
grep -q '^ExecStart=/usr/bin/canefollow run ' "$root/usr/lib/systemd/system/canefollow.service" ||
  fail "the unit does not start /usr/bin/canefollow"
# The runtime package holds no development files, the dev package no programs.
dpkg-deb -c "$deb" | grep -E '\.a$|\.hpp$|\.cmake$' && fail "development files in canefollow"
dpkg-deb -c "$dev" | grep -E '/usr/bin/' && fail "programs in canefollow-dev"
# The unpacked program (the libraries are static: no LD_LIBRARY_PATH): --help, and its data
# found under the unpacked share/: a damaged scenario there is refused naming that path;
# restored, a short trial runs.
"$root/usr/bin/canefollow" --help | grep -q '^Subcommands:' || fail "canefollow --help"
scen=$root/usr/share/canefollow/scenarios/straight.yaml
cp "$scen" "$tmp/straight.yaml" && echo 'not: [valid' >"$scen"
if (cd "$tmp" && "$root/usr/bin/canefollow" sim --scenario straight --duration 1 --quiet \
      --no-figures --no-mcap --out "$tmp/bad" >"$tmp/bad.log" 2>&1); then
  fail "the unpacked program ran a damaged scenario"
fi
grep -qF "scenario $scen:" "$tmp/bad.log" || { cat "$tmp/bad.log"; fail "not read from $scen"; }
cp "$tmp/straight.yaml" "$scen"
(cd "$tmp" && "$root/usr/bin/canefollow" sim --scenario straight --duration 1 --quiet \
   --no-figures --no-mcap --out "$tmp/trial" >"$tmp/trial.log") ||
  { cat "$tmp/trial.log"; fail "unpacked canefollow sim failed"; }
[ -s "$tmp/trial/log.csv" ] || fail "unpacked canefollow sim wrote no log.csv"

# 2. dpkg -i into a throwaway root with its own database and log.
droot=$tmp/dpkg-root
admin=$droot/var/lib/dpkg
mkdir -p "$admin/info" "$admin/updates" "$admin/triggers"
: >"$admin/status"
dpkg --root="$droot" --admindir="$admin" --log="$tmp/dpkg.log" --force-depends \
  --force-not-root --force-script-chrootless -i "$deb" "$dev" >"$tmp/dpkg-i.log" 2>&1 ||
  { cat "$tmp/dpkg-i.log"; fail "dpkg -i into $droot failed"; }
for p in canefollow canefollow-dev; do
  s=$(dpkg-query --admindir="$admin" -W -f='${Status} ${Version}' "$p")
  [ "$s" = "install ok installed $version" ] || fail "$p in $droot: '$s'"
done
[ -x "$droot/usr/bin/canefollow" ] || fail "dpkg -i put no /usr/bin/canefollow in $droot"
"$droot/usr/bin/canefollow" --help >/dev/null || fail "dpkg-installed canefollow --help"
dpkg --root="$droot" --admindir="$admin" --log="$tmp/dpkg.log" --force-not-root \
  --force-script-chrootless -r canefollow-dev canefollow >"$tmp/dpkg-r.log" 2>&1 ||
  { cat "$tmp/dpkg-r.log"; fail "dpkg -r in $droot failed"; }
[ ! -e "$droot/usr/bin/canefollow" ] || fail "dpkg -r left /usr/bin/canefollow"
rm -rf "$tmp/out/_CPack_Packages"  # CPack's staging copy (the packages stay for a look)
echo "deb_test: OK ($deb, $dev)"
