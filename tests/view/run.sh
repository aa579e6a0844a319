#!/bin/sh
# ctest's entry to the browser test: exit 77 (reported "skipped", never
# "passed") when Node, Chromium or the test's npm package are missing;
# `bash waggle.sh test` installs all three.
# usage: run.sh WAGGLE SOURCE_DIR OUT_DIR
here=$(dirname "$0")
chromium=${CHROMIUM:-/usr/bin/chromium}
if ! command -v node >/dev/null 2>&1; then echo "skipped: no node (apt-get install nodejs)"; exit 77; fi
if [ ! -x "$chromium" ]; then echo "skipped: no Chromium at $chromium (apt-get install chromium)"; exit 77; fi
if [ ! -d "$here/node_modules/puppeteer-core" ]; then
  echo "skipped: tests/view/node_modules missing (cd tests/view && npm ci)"; exit 77
fi
exec node "$here/view_test.mjs" "$1" "$2/scenarios" "$3"
