"""`molmorph track` streams: its peak memory does not grow with the number
of frames (frames are read, analysed, linked and written in a bounded
window; issue 14).  The trajectory is made with MDAnalysis' DCD writer by
repeating the frames of tests/data's AdK excerpt; the peak RSS of a long
run is compared with that of a short one.  `morph --track` streams too:
each morph frame goes to the tracker as it is made, so its peak memory
does not grow with --frames either, and it tracks at the default probe
1.4 Å as `track` does."""
import json
import os
import subprocess
import sys
import tempfile
import warnings

from oracle import BUILD, MOLMORPH, check, data, report

warnings.filterwarnings("ignore")


def make_dcd(top, dcd, out_pdb, out_dcd, n):
    import MDAnalysis as mda
    u = mda.Universe(top, dcd)
    heavy = u.select_atoms("not name H*")
    heavy.write(out_pdb)
    with mda.Writer(out_dcd, heavy.n_atoms) as w:
        k = 0
        while k < n:
            for _ in u.trajectory:
                if k == n:
                    break
                w.write(heavy)
                k += 1


def peak_kb(args):
    """The peak resident set (kB) of molmorph run with args, or None.  A
    fresh small Python runs it: the peak of a forked child counts what its
    parent held before the exec."""
    code = ("import os,resource,subprocess,sys;"
            "r=subprocess.run(sys.argv[1:],stdout=subprocess.DEVNULL).returncode;"
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss if r == 0 else -1)")
    env = dict(os.environ)
    # AddressSanitizer's quarantine holds freed blocks back (256 MB by
    # default), which would read as growth: no quarantine here.
    env["ASAN_OPTIONS"] = ":".join(filter(None, [env.get("ASAN_OPTIONS"), "quarantine_size_mb=0"]))
    q = subprocess.run([sys.executable, "-c", code, MOLMORPH] + args, capture_output=True,
                       text=True, env=env)
    kb = int(q.stdout.split()[-1]) if q.returncode == 0 and q.stdout.split() else -1
    if kb < 0:
        print("  molmorph failed:", q.stderr.strip()[:300])
    return kb if kb >= 0 else None


def test_memory_flat():
    with tempfile.TemporaryDirectory() as tmp:
        pdb, dcd = os.path.join(tmp, "t.pdb"), os.path.join(tmp, "t.dcd")
        make_dcd(data("adk/adk_closed.pdb"), data("adk/adk_dims_excerpt.dcd"), pdb, dcd, 320)
        rss = {}
        for n in (40, 320):
            for fmt in ("json", "csv"):
                out = os.path.join(tmp, "o." + fmt)
                rss[n, fmt] = peak_kb(["track", dcd, "--top", pdb, "--stop", str(n), "-q",
                                       "-o", out, "--pdb", os.path.join(tmp, "o.pdb")])
        for fmt in ("json", "csv"):
            small, big = rss[40, fmt], rss[320, fmt]
            # The old code kept every frame (spheres, void tetrahedra, lining
            # atoms and the JSON tree): about 0.3 MB per frame here.
            print(f"  {fmt}: 40 frames {small} kB, 320 frames {big} kB")
            # Finished tracks keep a small summary each for the ranking at
            # the end; AddressSanitizer's redzones triple such small blocks,
            # hence the wider bound there (still a tenth of the old growth).
            limit = 12000 if BUILD.rstrip("/").endswith("-san") else 4000
            check(small and big and big < small + limit,
                  f"{fmt}: peak RSS of 320 frames {big} kB vs 40 frames {small} kB "
                  f"(< +{limit // 1000} MB)")


def test_morph_track():
    a, b = data("adk/adk_closed.pdb"), data("adk/adk_open.pdb")
    common = [a, b, "--select", "resid 1-120", "-q"]
    with tempfile.TemporaryDirectory() as tmp:
        out, t = os.path.join(tmp, "m.dcd"), os.path.join(tmp, "t.json")
        txt = subprocess.run([MOLMORPH, "morph"] + common + ["--frames", "4", "-o", out, "--track",
                                                           os.path.join(tmp, "t.txt")],
                             capture_output=True, text=True, check=True)
        first = open(os.path.join(tmp, "t.txt")).readline()
        check(first.startswith("cavities that hold a 1.4 Å probe"), f"the text says the probe: {first[:45]}")
        reps = []
        for extra in ([], ["--probe", "1.4"]):
            subprocess.run([MOLMORPH, "morph"] + common + ["--frames", "4", "-o", out, "--track", t]
                           + extra, check=True)
            reps.append(json.load(open(t)))
        vols = [[[round(v["volume"], 6) for v in f["voids"]] for f in r["frames"]] for r in reps]
        check(reps[0]["probe"] == 1.4 and vols[0] == vols[1] and any(vols[0]),
              f"morph --track defaults to probe 1.4 ({reps[0]['probe']}), the voids of --probe 1.4")
        if BUILD.rstrip("/").endswith("-san"):
            return  # the memory comparison below is for the normal build's time
        rss = {n: peak_kb(["morph"] + common + ["--frames", str(n), "-o", out, "--track", t])
               for n in (10, 80)}
        # Before it streamed, every frame was kept: about 80 kB per frame here.
        print(f"  morph --track: 10 frames {rss[10]} kB, 80 frames {rss[80]} kB")
        check(rss[10] and rss[80] and rss[80] < rss[10] + 1500,
              f"morph --track: peak RSS of 80 frames {rss[80]} kB vs 10 frames {rss[10]} kB "
              "(< +1.5 MB)")
        check(len(json.load(open(t))["frames"]) == 80, "the report has every frame")


if __name__ == "__main__":
    test_memory_flat()
    test_morph_track()
    sys.exit(report())
