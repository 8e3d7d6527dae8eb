#!/usr/bin/env bash
# The Debian packages the test suite needs, installed when they are missing.
#   chromium       the display's browser tests (Playwright drives /usr/bin/chromium)
#   poppler-utils  pdftotext and pdftoppm, which read the hard copies back
#   nats-server    the bus (NATS with JetStream) the engine and the display servers share;
#                  the bus tests start one on a loopback port (docs/bus.md)
# As root with apt-get, missing packages are installed; otherwise this stops with the one
# command to run, before anything else is done.
set -euo pipefail

packages=(chromium poppler-utils nats-server)

missing=()
for package in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$package" 2>/dev/null || true)
  [[ $status == "install ok installed" ]] || missing+=("$package")
done
((${#missing[@]})) || exit 0

command="apt-get install -y --no-install-recommends ${missing[*]}"
if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
  echo "installing the Debian packages the tests need: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  $command -qq
else
  echo "the tests need Debian packages that are missing; run: sudo $command" >&2
  exit 1
fi
