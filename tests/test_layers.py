"""The layers of HACKING.md's architecture map, checked on the build: a
name's prefix tells its layer (the CLI's objects define only mm_cli_
symbols, the library exports none of them nor a viz module's), and the
includes go one way only (core/ never includes formats/, viz/ or molmorph/;
formats/ never viz/ or molmorph/)."""
import glob
import os
import re
import subprocess
import sys

from oracle import check, report, BUILD  # noqa: E402

VIZ_MODULES = ("scene", "interact", "plot", "image", "anim", "gif", "palette", "skeleton", "cartoon",
               "sphere", "xvfb")


def defined_globals(path, dynamic=False):
    args = ["nm", "--defined-only"] + (["-D"] if dynamic else []) + [path]
    out = subprocess.run(args, capture_output=True, text=True).stdout
    return {l.split()[-1] for l in out.splitlines() if len(l.split()) == 3
            and l.split()[1] in "TDRBGV"}


def test_cli_prefix():
    objs = glob.glob(os.path.join(BUILD, "molmorph", "*.o"))
    check(len(objs) >= 10, f"CLI objects found: {len(objs)}")
    for o in objs:
        bad = sorted(s for s in defined_globals(o)
                     if s != "main" and s != "mm_viz_plugin" and not s.startswith("mm_cli_"))
        check(not bad, f"{os.path.basename(o)}: globals outside mm_cli_: {bad[:5]}")


def test_library_exports():
    so = os.path.join(BUILD, "libmolmorph.so")
    syms = defined_globals(so, dynamic=True)
    check(len(syms) > 100, f"libmolmorph.so exports {len(syms)} symbols")
    check(not [s for s in syms if s.startswith("mm_cli_")], "the library exports no mm_cli_ name")
    viz = [s for s in syms if s.split("_")[1] in VIZ_MODULES]
    check(not viz, f"the library exports no viz module's name: {viz[:5]}")


def includes(pattern):
    found = {}
    for path in glob.glob(pattern):
        with open(path) as fh:
            found[path] = re.findall(r'^#include "([a-z]+)/', fh.read(), re.M)
    return found


def test_include_direction():
    for path, inc in includes("core/*.[ch]*").items():
        if path == os.path.join("core", "molmorph.h"):
            continue  # the umbrella header names the whole public API
        check(not set(inc) & {"formats", "viz", "molmorph"}, f"{path} includes {sorted(set(inc))}")
    for path, inc in includes("formats/*.[ch]").items():
        check(not set(inc) & {"viz", "molmorph"}, f"{path} includes {sorted(set(inc))}")
    for path, inc in includes("viz/*.[ch]*").items():
        check("molmorph" not in inc, f"{path} includes molmorph/")


def main():
    test_cli_prefix()
    test_library_exports()
    test_include_direction()
    return report()


if __name__ == "__main__":
    sys.exit(main())
