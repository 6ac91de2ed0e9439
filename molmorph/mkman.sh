#!/bin/sh
# Writes the molmorph(1) man page (roff) to standard output, made from the
# program's own help: `molmorph --help` for the synopsis and the command
# list, `molmorph CMD --help` for each command's section, so the page never
# drifts from the help text.
#   sh molmorph/mkman.sh bin/molmorph VERSION > molmorph.1
set -e
bin=$1
version=$2
[ -x "$bin" ] || { echo "mkman.sh: $bin is not executable" >&2; exit 1; }

# Help text as literal roff: escape backslashes, protect lines that start
# with a control character, keep the layout (.nf) in a fixed-width block.
verbatim() {
    sed -e 's/\\/\\e/g' -e 's/-/\\-/g' -e "s/^\\([.']\\)/\\\\\\&\\1/"
}

commands=$("$bin" --help | sed -n '/^commands:/,/^$/s/^  \([a-z][a-z-]*\) .*/\1/p')
[ -n "$commands" ] || { echo "mkman.sh: no commands in '$bin --help'" >&2; exit 1; }

cat <<HEAD
.TH MOLMORPH 1 "" "molmorph $version" "User Commands"
.SH NAME
molmorph \\- topology, voids, matching and morphing of molecular conformations
.SH SYNOPSIS
.B molmorph
.I COMMAND
[\\fIOPTIONS\\fR] ...
.br
.B molmorph help
.I COMMAND
|
.B molmorph \\-\\-help
|
.B molmorph \\-\\-version
.SH DESCRIPTION
.nf
HEAD
"$bin" --help | sed '1,/^$/d' | verbatim
echo ".fi"
echo ".SH COMMANDS"
for c in $commands; do
    echo ".SS $c"
    echo ".nf"
    "$bin" "$c" --help | verbatim
    echo ".fi"
done
cat <<'TAIL'
.SH ENVIRONMENT
.TP
.B MOLMORPH_VIZ_PLUGIN
the rendering plugin that render, view and plot load (default:
molmorph-viz.so beside the executable, else lib/molmorph/molmorph-viz.so
of the installed tree).
.SH SEE ALSO
The README of the molmorph sources; the library: pkg-config molmorph.
TAIL
