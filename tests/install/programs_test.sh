#!/usr/bin/env bash
# programs_test.sh PREFIX VERSION: each installed program, and each of its subcommands, prints
# "NAME VERSION" for --version, and has a man page under PREFIX/share/man/man1 whose NAME section
# names it (rendered by man -l); every page there is one of them.
set -euo pipefail
prefix="$1" version="$2"
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_helpers.sh"

# check_page PAGE: the page renders with a NAME section that reads "PAGE - ...". The rendered text is
# left in page_text, and the page's file added to checked.
checked=()
check_page() {
  local file="$prefix/share/man/man1/$1.1.gz"
  [ -f "$file" ] || fail "no man page $1.1.gz"
  page_text="$(MANWIDTH=200 man -l "$file" 2>/dev/null)" || fail "man -l $file failed"
  grep -q '^NAME$' <<< "$page_text" || fail "$1.1.gz has no NAME section"
  grep -Eq "^ +$1 +- ." <<< "$page_text" || fail "$1.1.gz's NAME does not name $1"
  checked+=("$1.1.gz")
}

for program in pipeflow pipeflow-server pipeflow-worker; do
  binary="$prefix/bin/$program"
  out="$("$binary" --version)" || fail "$program --version failed"
  [[ "$out" == "$program $version (code $version+"* ]] || fail "$program --version printed '$out'"
  check_page "$program"
  grep -q -- '--version' <<< "$page_text" || fail "$program.1.gz does not list --version"
  # Subcommands as --help lists them: --version works after each, and each has its own page.
  subcommands="$("$binary" --help | sed -n '/^Subcommands:$/,/^$/p' | sed -n 's/^  \([a-z][a-z0-9-]*\) .*/\1/p')"
  for subcommand in $subcommands; do
    out="$("$binary" "$subcommand" --version)" || fail "$program $subcommand --version failed"
    [[ "$out" == "$program $version "* ]] || fail "$program $subcommand --version printed '$out'"
    check_page "$program-$subcommand"
  done
  log "$program: --version and man pages of $program and its $(wc -w <<< "$subcommands") subcommands"
done
# A page that no listed program or subcommand accounts for: a subcommand --help leaves out, or a list
# this script failed to read (it would then have checked no subcommand at all).
unchecked="$(comm -23 <(ls "$prefix/share/man/man1" | sort) <(printf '%s\n' "${checked[@]}" | sort))"
[ -z "$unchecked" ] || fail "man pages of no listed program or subcommand: $(tr '\n' ' ' <<< "$unchecked")"
log "all ${#checked[@]} man pages are of a listed program or subcommand"
