#!/usr/bin/python3
"""tests/test_render_stress.py: concurrent headless renders (a slower test).

Each round starts 8 `molmorph render` processes at once, each without
DISPLAY, so each starts its own Xvfb; 10 rounds.  Before the display was
taken with Xvfb's -displayfd, two of them could pick the same display and
the loser died with "XIO: fatal IO error" when the winner's server went
away (4 of 30 in 6 x 5).  Every run must succeed, every image must be the
same bytes (same input and options), and no run may leave a server behind
(servers are found by a tag in their inherited environment, so other
programs' servers are never counted).  The molecule is small (C60) and the
images 96x72, so a round costs about what 8 single renders cost.
"""
import os
import subprocess
import sys
import tempfile
import shutil

from oracle import check, report, MOLMORPH, RUN_TAG, tagged_processes  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
C60 = os.path.join(os.path.dirname(HERE), "data", "c60.pdb")
PARALLEL, ROUNDS = 8, 10


def tagged_servers(tag):
    return [pid for pid, comm in tagged_processes(tag) if comm.startswith("Xvfb")]


def one_round(tmp, k, tag):
    env = dict(os.environ)
    env.pop("DISPLAY", None)
    env[RUN_TAG] = tag
    procs = []
    for i in range(PARALLEL):
        out = os.path.join(tmp, "r%d_%d.png" % (k, i))
        procs.append((out, subprocess.Popen(
            [MOLMORPH, "render", C60, "--size", "96x72", "-o", out], env=env,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)))
    results = []
    for out, p in procs:
        try:
            _, err = p.communicate(timeout=300)
        except subprocess.TimeoutExpired:
            p.kill()
            _, err = p.communicate()
        results.append((out, p.returncode, err))
    return results


def main():
    tmp = tempfile.mkdtemp(prefix="mm_stress_")
    tag = "stress-%d-%s" % (os.getpid(), os.urandom(4).hex())
    failures, images = [], set()
    for k in range(ROUNDS):
        for out, rc, err in one_round(tmp, k, tag):
            if rc != 0 or not os.path.exists(out):
                failures.append("round %d: exit %s: %s" % (k + 1, rc, err.strip()[-300:]))
                continue
            with open(out, "rb") as f:
                images.add(f.read())
    check(not failures, "%d of %d concurrent renders failed:\n  %s" %
          (len(failures), PARALLEL * ROUNDS, "\n  ".join(failures[:8])))
    check(len(images) == 1, "concurrent renders gave %d different images" % len(images))
    check(not tagged_servers(tag), "X servers left behind by the concurrent renders")
    shutil.rmtree(tmp, ignore_errors=True)
    return report()


if __name__ == "__main__":
    sys.exit(main())
