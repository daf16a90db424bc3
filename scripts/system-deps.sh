#!/usr/bin/env bash
# Checks the system libraries pip cannot bring; installs them with apt-get when
# running as root, otherwise stops with the exact apt-get line to run.
#   scripts/system-deps.sh runtime   # libEGL + Mesa (headless OpenGL)
#   scripts/system-deps.sh test      # runtime + Node.js/npm + Chromium (cross-checks, e2e)
set -euo pipefail
want="${1:-runtime}"

pkgs=(libegl1 libegl-mesa0 libgl1-mesa-dri libgles2)
if [ "$want" = "test" ]; then
  pkgs+=(nodejs npm chromium fonts-dejavu-core)
fi

have_pkg() {
  case "$1" in
    nodejs) command -v node >/dev/null 2>&1 ;;
    npm) command -v npm >/dev/null 2>&1 ;;
    chromium) command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 ;;
    *) command -v dpkg-query >/dev/null 2>&1 \
         && dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "ok installed" ;;
  esac
}

missing=()
for p in "${pkgs[@]}"; do
  have_pkg "$p" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if ! command -v apt-get >/dev/null 2>&1; then
  echo "toonshade needs these system packages (Debian names): ${missing[*]}" >&2
  echo "Install the equivalents with your system's package manager, then run make again." >&2
  exit 1
fi
if [ "$(id -u)" != "0" ]; then
  echo "toonshade needs system packages that pip cannot install. Run:" >&2
  echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
echo "installing system packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
