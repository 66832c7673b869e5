#!/usr/bin/env bash
# programs_test.sh PREFIX VERSION: each installed program, and each of its subcommands, prints
# "NAME VERSION" for --version, and has a man page under PREFIX/share/man/man1 whose NAME section
# names it (rendered by man -l).
set -euo pipefail
prefix="$1" version="$2"
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_helpers.sh"

# check_page PAGE: the page renders with a NAME section that reads "PAGE - ...".
check_page() {
  local file="$prefix/share/man/man1/$1.1.gz" text
  [ -f "$file" ] || fail "no man page $1.1.gz"
  text="$(MANWIDTH=200 man -l "$file" 2>/dev/null)" || fail "man -l $file failed"
  grep -q '^NAME$' <<< "$text" || fail "$1.1.gz has no NAME section"
  grep -Eq "^ +$1 +- ." <<< "$text" || fail "$1.1.gz's NAME does not name $1"
}

for program in pipeflow pipeflow-server pipeflow-worker; do
  binary="$prefix/bin/$program"
  out="$("$binary" --version)" || fail "$program --version failed"
  [[ "$out" == "$program $version (code $version+"* ]] || fail "$program --version printed '$out'"
  check_page "$program"
  text="$(MANWIDTH=200 man -l "$prefix/share/man/man1/$program.1.gz" 2>/dev/null)"
  grep -q -- '--version' <<< "$text" || fail "$program.1.gz does not list --version"
  # Subcommands as --help lists them: --version works after each, and each has its own page.
  subcommands="$("$binary" --help | sed -n '/^Subcommands:$/,/^$/p' | sed -n 's/^  \([a-z][a-z0-9-]*\) .*/\1/p')"
  for subcommand in $subcommands; do
    out="$("$binary" "$subcommand" --version)" || fail "$program $subcommand --version failed"
    [[ "$out" == "$program $version "* ]] || fail "$program $subcommand --version printed '$out'"
    check_page "$program-$subcommand"
  done
  log "$program: --version and man pages of $program and its $(wc -w <<< "$subcommands") subcommands"
done
