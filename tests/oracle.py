"""What every Python test shares: where molmorph, its build and the test
data are (from the environment tests/run.sh sets), and the check counter
whose closing line tests/run.sh reads ("N passed, N failed").

Real structures come from two places: tests/data, the curated set kept in
the repository (always there), and ../shared/data (MM_SHARED_DATA), the
larger set, when it is present.  data(rel) finds a file of either by its
path in the larger set's layout; a test that needs a file only the larger
set has calls shared(rel), which returns None when it is missing, and then
skipped(what) instead of checking."""
import glob as _glob
import gzip
import os
import sys

MOLMORPH = os.environ.get("MOLMORPH", "bin/molmorph")
BUILD = os.environ.get("MM_BUILD", "build")
LOCAL = os.environ.get("MM_TEST_DATA", os.path.join(os.path.dirname(os.path.abspath(__file__)), "data"))
SHARED = os.environ.get("MM_SHARED_DATA", "../shared/data")
HAVE_SHARED = os.path.isdir(SHARED)


def data(rel):
    """Path of `rel` (e.g. "adk/adk_closed.pdb"): the curated copy in
    tests/data (gzipped as rel + ".gz" when large), else the larger set's,
    else None."""
    for p in (os.path.join(LOCAL, rel), os.path.join(LOCAL, rel + ".gz")):
        if os.path.exists(p):
            return p
    return shared(rel)


def shared(rel):
    """Path of `rel` in ../shared/data, or None when it is not there."""
    p = os.path.join(SHARED, rel)
    return p if HAVE_SHARED and os.path.exists(p) else None


def data_glob(pattern):
    """Files matching `pattern` (also as pattern + ".gz") in tests/data and,
    when present, in ../shared/data: both copies of a file that is in both,
    so the larger set's run checks at least what it did alone."""
    roots = [LOCAL] + ([SHARED] if HAVE_SHARED else [])
    out = []
    for root in roots:
        found = set(_glob.glob(os.path.join(root, pattern)) + _glob.glob(os.path.join(root, pattern + ".gz")))
        out += sorted(found)
    return out


def skipped(what):
    """Says that a check did not run for want of the larger data set; it is
    counted nowhere (tests/run.sh prints the line)."""
    print(f"skipped: {what} (needs ../shared/data)", flush=True)


def open_text(path):
    """A text file, gzipped or not."""
    return gzip.open(path, "rt") if path.endswith(".gz") else open(path)

_counts = {"passed": 0, "failed": 0}


def check(cond, what):
    """Counts one check; a failure prints what was expected on stderr."""
    if cond:
        _counts["passed"] += 1
    else:
        _counts["failed"] += 1
        print("FAIL:", what, file=sys.stderr)
    return bool(cond)


def report():
    """Prints the closing line and returns the exit status."""
    print(f"{_counts['passed']} passed, {_counts['failed']} failed")
    return 1 if _counts["failed"] else 0


# Side-chain atoms whose names a residue's symmetry makes arbitrary: molmorph
# pairs them with their twin when that brings them closer (core/match_symm.c);
# this table is written here again from the chemistry, not taken from there.
TWINS = {
    "PHE": [("CD1", "CD2"), ("CE1", "CE2")],
    "TYR": [("CD1", "CD2"), ("CE1", "CE2")],
    "ASP": [("OD1", "OD2")],
    "GLU": [("OE1", "OE2")],
    "ARG": [("NH1", "NH2")],
}


def twin(resname, name):
    """The name equivalent to `name` in `resname`, or None."""
    for x, y in TWINS.get(resname, []):
        if name == x:
            return y
        if name == y:
            return x
    return None


def symmetric_pairs_ok(ours, by_name, sa, sb, transform):
    """Checks pairs `ours` against name pairs `by_name` (sets of (i, j); sa,
    sb: atom dicts with "resname", "name", "xyz"): every difference must be
    a whole residue's twins swapped, and the swap must bring A's atoms,
    moved by the report's transform, closer to B's (summed squares).
    Returns (ok, number of pairs that differ, message)."""
    import numpy as np
    rot = np.array(transform["rotation"], dtype=float).reshape(3, 3)
    t, s = np.array(transform["translation"], dtype=float), float(transform["scale"])
    moved = lambda i: s * rot @ np.array(sa[i]["xyz"], dtype=float) + t
    b_of = {i: j for i, j in by_name}
    diff = sorted(p for p in ours if p not in by_name)
    groups = {}
    for i, j in diff:
        if twin(sa[i]["resname"], sa[i]["name"]) != sb[j]["name"]:
            return False, len(diff), "pair %d-%d (%s %s / %s) is not a twin" % (
                i, j, sa[i]["resname"], sa[i]["name"], sb[j]["name"])
        groups.setdefault((sa[i]["chain"], sa[i]["resseq"], sa[i]["icode"]), []).append((i, j))
    for res, ps in groups.items():
        keep = sum(np.sum((moved(i) - np.array(sb[b_of[i]]["xyz"])) ** 2) for i, _ in ps)
        swap = sum(np.sum((moved(i) - np.array(sb[j]["xyz"])) ** 2) for i, j in ps)
        if not swap < keep + 1e-9:
            return False, len(diff), "residue %s: swapped %.4f vs named %.4f" % (res, swap, keep)
    if len(ours) != len(by_name):
        return False, len(diff), "%d pairs vs %d by name" % (len(ours), len(by_name))
    return True, len(diff), ""


def rescore(a, b, cols, matrix, go, ge, end_gaps=False):
    """Score of the alignment of sequences a and b whose matched columns are
    cols (pairs of indices), with gap open go and extend ge and end gaps
    charged only with end_gaps; in an end region, the better order of its
    two gap blocks (as the C aligner chooses)."""
    def cost(n, at_end):
        return 0.0 if n == 0 or (at_end and not end_gaps) else go + (n - 1) * ge
    cols = sorted(cols) + [(len(a), len(b))]
    s, pi, pj = 0.0, -1, -1
    for k, (i, j) in enumerate(cols):
        la, lb = i - pi - 1, j - pj - 1
        lead, trail = pi < 0, k == len(cols) - 1
        if lead and trail:
            c = cost(la, True) + cost(lb, True)
        elif lead:
            c = min(cost(la, True) + cost(lb, la == 0), cost(lb, True) + cost(la, lb == 0))
        elif trail:
            c = min(cost(la, lb == 0) + cost(lb, True), cost(lb, la == 0) + cost(la, True))
        else:
            c = cost(la, False) + cost(lb, False)
        s -= c
        if not trail:
            s += matrix[a[i], b[j]]
        pi, pj = i, j
    return s


# The render tests tag the environment of every molmorph they start, which
# its Xvfb inherits, so a server left behind is found by the tag alone.
RUN_TAG = "MM_TEST_RUN_TAG"


def tagged_processes(tag):
    """Processes whose environment holds RUN_TAG=tag: the servers a molmorph
    run started inherit its environment, and no other process has the tag.
    Servers of other programs (another test's Xvfb, xvfb-run, a concurrent
    `make test` of another checkout) are never counted, whatever their
    parent is.  Returns (pid, comm) pairs."""
    want = ("%s=%s" % (RUN_TAG, tag)).encode()
    found = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open("/proc/%s/environ" % d, "rb") as f:
                env = f.read().split(b"\0")
            comm = open("/proc/%s/comm" % d).read().strip()
        except OSError:
            continue  # gone by now, or a zombie: not left behind
        if want in env:
            found.append((int(d), comm))
    return found
