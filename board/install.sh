#!/bin/sh
# install.sh — installs the TraceMove station on a Debian / Raspberry Pi OS
# arm64 board (or any Debian machine):
#   sudo board/install.sh            build if needed, install, enable, start at boot
#   DESTDIR=/tmp/root board/install.sh   stage into a folder (no users, no systemctl)
# Needs: the binary (build/tracemove, or build/arm64/tracemove from `make board`)
# and the default database (build/default.tmdb, from `make`).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/.." && pwd)
DESTDIR=${DESTDIR:-}
BIN=${BIN:-}
if [ -z "$BIN" ]; then
  case "$(uname -m)" in
    aarch64) BIN=$top/build/tracemove; [ -x "$BIN" ] || BIN=$top/build/arm64/tracemove ;;
    *) BIN=$top/build/tracemove ;;
  esac
fi
DB=${DB:-$top/build/default.tmdb}
if [ ! -x "$BIN" ]; then
  if [ -z "$DESTDIR" ]; then make -C "$top" all; else echo "install.sh: $BIN is missing (run make first)" >&2; exit 1; fi
fi

say() { echo "install.sh: $*"; }
inst() { # inst MODE SRC DEST
  mkdir -p "$DESTDIR$(dirname "$3")"
  cp "$2" "$DESTDIR$3.new" && chmod "$1" "$DESTDIR$3.new" && mv "$DESTDIR$3.new" "$DESTDIR$3"
}

inst 0755 "$BIN" /usr/bin/tracemove
if [ -f "$DB" ]; then inst 0644 "$DB" /usr/share/tracemove/default.tmdb; else say "no database at $DB: the station will run without hints"; fi
[ -x "$top/build/tracemove-db" ] && inst 0755 "$top/build/tracemove-db" /usr/bin/tracemove-db
inst 0644 "$here/tracemove.service" /etc/systemd/system/tracemove.service
inst 0644 "$here/70-tracemove-pen.rules" /etc/udev/rules.d/70-tracemove-pen.rules
inst 0644 "$top/README.md" /usr/share/doc/tracemove/README.md
# the settings file is the operator's once installed: never overwritten
if [ -f "$DESTDIR/etc/tracemove/tracemove.conf" ]; then
  inst 0644 "$here/tracemove.conf" /etc/tracemove/tracemove.conf.dist
  say "kept /etc/tracemove/tracemove.conf; the shipped one is tracemove.conf.dist"
else
  inst 0644 "$here/tracemove.conf" /etc/tracemove/tracemove.conf
fi
mkdir -p "$DESTDIR/media/tracemove-export"

if [ -n "$DESTDIR" ]; then say "staged into $DESTDIR"; exit 0; fi

# a real install: the service user, its groups, udev, systemd
if ! id tracemove >/dev/null 2>&1; then
  useradd --system --home-dir /var/lib/tracemove --no-create-home --shell /usr/sbin/nologin tracemove
fi
for g in input video render; do getent group "$g" >/dev/null && usermod -a -G "$g" tracemove; done
chown tracemove:tracemove /media/tracemove-export
udevadm control --reload-rules 2>/dev/null && udevadm trigger --subsystem-match=input 2>/dev/null || true
systemctl daemon-reload
systemctl enable tracemove.service
say "installed; the station starts at the next boot (or now: systemctl start tracemove)"
