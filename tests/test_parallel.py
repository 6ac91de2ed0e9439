#!/usr/bin/env python3
"""The parallel regular triangulation (core/alpha_par.cpp, CGAL's
Parallel_tag insertion) changes no output: voids, cavities, tunnels and
track reports (--json) at OMP_NUM_THREADS=1 and 2 are byte-identical, with
MM_ALPHA_PARALLEL_MIN set to 500 spheres so that every structure here
takes the parallel path at 2 threads, and identical to the default run (the
serial path: the switch is off unless the variable is set).  What the parallel insertion gives
is CGAL's own concurrent data structure, in a different order on each run;
the serial run is the reference (tests/test_topology_gudhi.py checks it
against GUDHI)."""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from oracle import BUILD, MOLMORPH, check, data, report, shared  # noqa: E402

SAN = BUILD.rstrip("/").endswith("-san")


def run(args, threads, low, out):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    env.pop("MM_ALPHA_PARALLEL_MIN", None)
    if low:
        env["MM_ALPHA_PARALLEL_MIN"] = "500"
    p = subprocess.run([MOLMORPH] + args + ["--json", "-q", "-o", out], env=env,
                       capture_output=True, text=True)
    if p.returncode != 0:
        print("  molmorph failed:", " ".join(args), p.stderr.strip()[:300])
        return None
    with open(out, "rb") as f:
        return f.read()


def same_outputs(name, args, tmp):
    ref = run(args, 1, False, os.path.join(tmp, "ref.json"))
    one = run(args, 1, True, os.path.join(tmp, "one.json"))
    two = run(args, 2, True, os.path.join(tmp, "two.json"))
    check(ref is not None and one == ref, f"{name}: 1 thread, low threshold = default run")
    check(ref is not None and two == ref, f"{name}: 2 threads, parallel path = serial run")


def tiled(pdb, tmp):
    """1UYD's spheres in 2x2x2 copies 40 Å apart (its extent is about 43 Å,
    so neighbouring copies interpenetrate): 13k spheres, exactly translated
    copies (degenerate configurations across them)."""
    one, out = os.path.join(tmp, "one.xyzr"), os.path.join(tmp, "tiled.xyzr")
    subprocess.run([MOLMORPH, "spheres", pdb, "--probe", "1.4", "-q", "-o", one], check=True)
    with open(one) as f:
        rows = [[float(x) for x in line.split()] for line in f if line.strip()]
    with open(out, "w") as f:
        for i in range(2):
            for j in range(2):
                for k in range(2):
                    for x, y, z, r in rows:
                        f.write(f"{x + 40 * i:.3f} {y + 40 * j:.3f} {z + 40 * k:.3f} {r:.3f}\n")
    return out


def main():
    if SAN:
        # CI time: one structure and two commands prove the sanitizers pass
        # the parallel paths; the normal build checks the rest
        print("note: under SAN=1 only 1ATP's voids and cavities")
        structures, commands = [data("pdb/1ATP.pdb")], ("voids", "cavities")
    else:
        structures = [data("pdb/1ATP.pdb"), data("pdb/1UYD.pdb")]
        structures += [p for p in (shared("pdb/2P0R.pdb"), shared("pdb/4bdf.pdb")) if p]
        commands = ("voids", "cavities", "tunnels")
    with tempfile.TemporaryDirectory() as tmp:
        if not SAN:
            structures.append(tiled(data("pdb/1UYD.pdb"), tmp))
        for s in structures:
            for cmd in commands:
                same_outputs(f"{cmd} {os.path.basename(s)}", [cmd, s], tmp)
        if SAN:
            return report()
        same_outputs("track adk", ["track", data("adk/adk_dims_excerpt.dcd"), "--top",
                                   data("adk/adk_closed.pdb"), "--stop", "20"], tmp)
    return report()


if __name__ == "__main__":
    sys.exit(main())
