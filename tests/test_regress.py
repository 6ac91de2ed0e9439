"""Byte-identical outputs: the CLI's outputs on real structures against the
sha256 recorded in tests/regress.sha256.

What is hashed, per case: every output file and the command's standard
output and standard error (warnings and summaries).  The cases: AdK closed ->
open morphed with --match names and with --match shape (the PDB trajectory at
the default 50 frames and the --report JSON), `voids --json` of 1ATP (probe 0
and 1.4), and `track --json --probe 1.4` of the AdK DCD with its topology: the
11-frame excerpt in tests/data always, the full 98-frame adk_dims.dcd when
../shared/data is present (skipped otherwise).

The only field that varies between two runs of the same binary on the same
input is the morph report's "timing" object (seconds per stage); it is cut
out of the report's text before hashing (and the rest must still parse to
the same report without it).  Nothing else is masked: two runs differ in no
other byte, at any OMP_NUM_THREADS.  Inputs are linked into a temporary
folder under fixed names and molmorph runs there, because the outputs name
their inputs ("a", "b", "source", frame labels): the hashes do not depend on
where the checkout or ../shared/data are.

The reference hashes were made on main 4976282 (before the library move of
issue #10) with
    /usr/bin/python3 tests/test_regress.py --update
run from the project root after `make`.  Update them the same way only for an
intentional change of output (a new report field, a different message, a
fixed algorithm), and say so in the commit message; a refactoring must leave
them as they are.
"""
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile

from oracle import check, report, data, shared, skipped, MOLMORPH  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SUMS = os.path.join(HERE, "regress.sha256")

# name: (inputs linked as {link name: (where, rel)}, arguments, output files).
# where is "data" (tests/data, else ../shared/data) or "shared" (only the
# larger set has it).
ADK = {"adk_closed.pdb": ("data", "adk/adk_closed.pdb"), "adk_open.pdb": ("data", "adk/adk_open.pdb")}
CASES = {
    "morph_names": (ADK, ["morph", "adk_closed.pdb", "adk_open.pdb", "--match", "names",
                          "-o", "morph.pdb", "--report", "report.json"], ["morph.pdb", "report.json"]),
    "morph_shape": (ADK, ["morph", "adk_closed.pdb", "adk_open.pdb", "--match", "shape",
                          "-o", "morph.pdb", "--report", "report.json"], ["morph.pdb", "report.json"]),
    "voids_1ATP": ({"1ATP.pdb": ("data", "pdb/1ATP.pdb")},
                   ["voids", "1ATP.pdb", "--probe", "0", "--json", "-o", "voids.json"], ["voids.json"]),
    "voids_1ATP_probe": ({"1ATP.pdb": ("data", "pdb/1ATP.pdb")},
                         ["voids", "1ATP.pdb", "--probe", "1.4", "--json", "-o", "voids.json"], ["voids.json"]),
    "track_adk_excerpt": ({"adk_closed.pdb": ("data", "adk/adk_closed.pdb"),
                           "adk_dims_excerpt.dcd": ("data", "adk/adk_dims_excerpt.dcd")},
                          ["track", "adk_dims_excerpt.dcd", "--top", "adk_closed.pdb", "--probe", "1.4",
                           "--json", "-o", "track.json"], ["track.json"]),
    "track_adk_full": ({"adk_closed.pdb": ("data", "adk/adk_closed.pdb"),
                        "adk_dims.dcd": ("shared", "adk/adk_dims.dcd")},
                       ["track", "adk_dims.dcd", "--top", "adk_closed.pdb", "--probe", "1.4",
                        "--json", "-o", "track.json"], ["track.json"]),
}

TIMING = re.compile(rb',\n  "timing": \{[^{}]*\}')


def unmasked(name, raw):
    """The bytes that are hashed: a morph report without its "timing"
    object (which must be there once, and whose removal changes nothing
    else), anything else as it is."""
    if not name.endswith("report.json"):
        return raw
    cut, n = TIMING.subn(b"", raw)
    full = json.loads(raw)
    check(n == 1 and "timing" in full, f"{name}: one \"timing\" object to mask ({n} found)")
    full.pop("timing", None)
    check(json.loads(cut) == full, f"{name}: cutting \"timing\" leaves the rest of the report")
    return cut


def run_case(name, tmp):
    """{output name: sha256} of one case, or None when an input is missing."""
    links, args, outs = CASES[name]
    work = os.path.join(tmp, name)
    os.mkdir(work)
    for link, (where, rel) in links.items():
        src = data(rel) if where == "data" else shared(rel)
        if src is None:
            skipped(f"{name}: {rel}")
            return None
        os.symlink(os.path.abspath(src), os.path.join(work, link))
    p = subprocess.run([os.path.abspath(MOLMORPH), *args], cwd=work, capture_output=True)
    if not check(p.returncode == 0, f"{name}: exit {p.returncode}: {p.stderr.decode(errors='replace')}"):
        return {}
    got = {f"{name}/stdout": p.stdout, f"{name}/stderr": p.stderr}
    for out in outs:
        with open(os.path.join(work, out), "rb") as f:
            got[f"{name}/{out}"] = f.read()
    return {k: hashlib.sha256(unmasked(k, v)).hexdigest() for k, v in got.items()}


def read_sums():
    sums = {}
    with open(SUMS) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                h, key = line.split()
                sums[key] = h
    return sums


def update(sums):
    """Rewrites tests/regress.sha256 with the hashes just computed (needs
    ../shared/data, so that every case is recorded)."""
    with open(SUMS, "w") as f:
        f.write("# sha256 of molmorph's outputs, checked by tests/test_regress.py (see its\n"
                "# docstring for how they were made and when to update them).\n")
        for key in sorted(sums):
            f.write(f"{sums[key]}  {key}\n")


def main():
    want = {} if "--update" in sys.argv else read_sums()
    got = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in CASES:
            sums = run_case(name, tmp)
            if sums is None:
                continue
            got.update(sums)
            if want:
                check(any(k.startswith(name + "/") for k in want), f"{name}: no reference hash")
            for key, h in sorted(sums.items()):
                if key in want:
                    check(h == want[key], f"{key}: sha256 {h}, reference {want[key]}")
    if "--update" in sys.argv:
        if len(got) < sum(len(outs) + 2 for _, _, outs in CASES.values()):
            print("--update needs every case (is ../shared/data there?)", file=sys.stderr)
            return 1
        update(got)
        print(f"wrote {len(got)} hashes to {SUMS}", file=sys.stderr)
    return report()


if __name__ == "__main__":
    sys.exit(main())
