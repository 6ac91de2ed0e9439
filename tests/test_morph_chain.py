"""Waypoint morphs (`morph A B C ...`, core/morph_chain.h) stream their
frames: the peak memory of a three-input morph of AdK at 500 frames (20 MB
of coordinates were they kept) is within 5 MB of that at 20 frames, as the
two-input morph's is (tests/test_morph_quality.py).  Run against a build
that collects the frames, the check fails (about 20 MB apart).  Peaks are
the child's ru_maxrss, measured by Python's resource module."""
import os
import subprocess
import sys
import tempfile

from oracle import check, report, data, MOLMORPH  # noqa: E402


def peak(tmp, inputs, frames):
    """The peak RSS in kB of one morph through inputs, or None on failure."""
    code = ("import resource,subprocess,sys;subprocess.run(sys.argv[1:],check=True);"
            "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    # AddressSanitizer's quarantine holds freed blocks back (256 MB by
    # default), which would read as growth: no quarantine here.
    env = dict(os.environ)
    env["ASAN_OPTIONS"] = ":".join(filter(None, [env.get("ASAN_OPTIONS"), "quarantine_size_mb=0"]))
    q = subprocess.run([sys.executable, "-c", code, MOLMORPH, "morph", *inputs, "--frames",
                        str(frames), "-q", "-o", os.path.join(tmp, "w.xyz")],
                       capture_output=True, text=True, env=env)
    check(q.returncode == 0,
          f"morph through {len(inputs)} inputs, {frames} frames, runs: {q.stderr[-300:]}")
    return int(q.stdout.split()[-1]) if q.returncode == 0 else None


def test_waypoint_memory():
    closed = data("adk/adk_closed.pdb")
    with tempfile.TemporaryDirectory() as tmp:
        small = peak(tmp, [closed, closed, closed], 20)
        big = peak(tmp, [closed, closed, closed], 500)
        print(f"  waypoints A A A: peak {small} kB at 20 frames, {big} kB at 500")
        check(small and big and big < small + 5000,
              f"waypoint peak memory of 500 frames {big} kB vs 20 frames {small} kB")
        with open(os.path.join(tmp, "w.xyz")) as f:
            blocks = sum(1 for line in f if line.strip() == "1656")
        check(blocks == 500, f"the streamed waypoint output holds 500 frames ({blocks})")


if __name__ == "__main__":
    test_waypoint_memory()
    sys.exit(report())
