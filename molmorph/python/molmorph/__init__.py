"""molmorph: exact topology, voids, tracking and morphing of molecular conformations.

A Python front end over libmolmorph (the C extension ``molmorph._core``); it
computes exactly what the ``molmorph`` command computes, with the library's
defaults::

    import molmorph
    s = molmorph.read("1ATP.pdb")                  # Structure: xyz (n×3), radii, atoms
    v = molmorph.voids(s, probe=1.4)               # v.betti, v.voids, v.report
    t = molmorph.track("adk_dims.dcd", top="adk_closed.pdb")
    t = molmorph.track(frames, structure=s)        # any iterable of n×3 arrays
    m = molmorph.morph("adk_closed.pdb", "adk_open.pdb", frames=50)
    m.xyz.shape, m.report["rmsd_after"]

Errors raise OSError (I/O), ValueError (parse and argument errors),
MemoryError, RuntimeError (internal), with the library's message.  Nothing
prints.
"""
import json as _json

from . import _core


class _Numpy:
    """numpy, imported at its first use: `import molmorph` and a track of a
    file read as a report do without it (importing numpy is most of a
    short script's start-up, tests/bench/python.sh)."""

    def __getattr__(self, name):
        import numpy
        globals()["_np"] = numpy
        return getattr(numpy, name)


_np = _Numpy()

__all__ = ["Structure", "Voids", "Tunnels", "Persistence", "Tracking", "Morph", "read",
           "structure", "voids", "tunnels", "persistence", "track", "morph", "render", "defaults",
           "__version__"]

__version__ = _core.defaults()["version"]


def defaults():
    """The library's defaults: probe, overlap, frames, method, rate, stagger."""
    return _core.defaults()


def _probe(probe):
    return _core.defaults()["probe"] if probe is None else float(probe)


def _html_table(head, rows):
    cells = "".join("<th>%s</th>" % h for h in head)
    body = "".join("<tr>%s</tr>" % "".join("<td>%s</td>" % c for c in r) for r in rows)
    return "<table><thead><tr>%s</tr></thead><tbody>%s</tbody></table>" % (cells, body)


def _png(fig):
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    import matplotlib.pyplot as plt
    plt.close(fig)
    return buf.getvalue()


class Structure:
    """Atoms kept by the atom policy (model, water, hydrogens, chains, selection).

    xyz: n×3 float64 coordinates (Å) and radii: n van der Waals radii (Å), both
    views of the library's memory (no copy); atoms: the atom table (names,
    resnames, resseq, chains, icodes, elements, segids, serial, index = the
    atom's position in the file)."""

    def __init__(self, core):
        self._core = core
        self._atoms = None

    @property
    def xyz(self):
        return self._core.xyz

    @property
    def radii(self):
        return self._core.radii

    @property
    def source(self):
        return self._core.source

    @property
    def atoms(self):
        if self._atoms is None:
            self._atoms = self._core.atoms()
        return self._atoms

    def __len__(self):
        return len(self._core.radii)

    def __repr__(self):
        return "<molmorph.Structure %s: %d atoms>" % (self.source, len(self))

    def _repr_html_(self):
        a = self.atoms
        chains = sorted(set(a["chains"]))
        return "<b>%s</b>: %d atoms, %d residues, chains %s" % (
            self.source, len(self), len(set(zip(a["chains"], a["resseq"].tolist(), a["icodes"]))),
            " ".join(c or "-" for c in chains))


def read(path, model=1, select=None, chains=None, keep_water=False, keep_hydrogens=False,
         format=None):
    """Reads a structure file (PDB, mmCIF, XYZ, xyzr, GRO; .gz too) as the CLI does.

    model is 1-based; select an atom selection (README, Selections); water and
    hydrogens are dropped unless kept or named by the selection."""
    return Structure(_core.read(str(path), format=format, model=int(model), select=select,
                                chains=chains, keep_water=bool(keep_water),
                                keep_hydrogens=bool(keep_hydrogens)))


def structure(xyz, radii=None, names=None, resnames=None, resseq=None, chains=None, icodes=None,
              elements=None, segids=None, source="atoms", select=None, keep_water=False,
              keep_hydrogens=False):
    """A Structure from arrays: coordinates and either radii (plain spheres) or an
    atom table (names, resnames, resseq, chains, elements; radii from the
    elements, inferred from the names when empty, as the PDB reader does)."""
    xyz = _np.asarray(xyz, dtype=float)
    if names is None and radii is not None:
        n = len(xyz)
        names, resnames, resseq = ["S"] * n, ["SPH"] * n, list(range(1, n + 1))
        elements = ["X"] * n
    return Structure(_core.from_atoms(xyz, names, resnames, chains, icodes, elements, segids,
                                      resseq, radii, source, select, bool(keep_water),
                                      bool(keep_hydrogens)))


def _as_structure(s):
    if isinstance(s, Structure):
        return s
    if isinstance(s, (str, bytes)) or hasattr(s, "__fspath__"):
        return read(s)
    if isinstance(s, tuple) and len(s) == 2:
        return structure(s[0], radii=s[1])
    raise TypeError("expected a Structure, a path or (xyz, radii), not %s" % type(s).__name__)


class Void:
    """One void: volume (Å³), area (Å²) of the solvent-accessible model (the space
    of the probe's centre; sa_volume, sa_area in the report), ms_volume, ms_area
    of the molecular-surface model (the space the probe sweeps; equal at probe
    0), clearance (Å), centre (Å), lining (sphere indices into the structure's
    atoms)."""
    __slots__ = ("id", "volume", "area", "ms_volume", "ms_area", "clearance", "centre",
                 "lining", "atoms")

    def __init__(self, vid, raw, atoms):
        self.id = vid
        self.volume, self.area, self.ms_volume, self.ms_area, self.clearance, c, self.lining = raw
        self.centre = _np.array(c)
        self.atoms = atoms

    def __repr__(self):
        return "<Void %d: %.2f Å³, %d lining atoms>" % (self.id, self.volume, len(self.lining))


class Voids:
    """Betti numbers and voids of the union of the atom spheres.

    betti: (b0, b1, b2); voids: a list of Void; report: the dict `molmorph voids
    --json` writes (same keys, same digits)."""

    def __init__(self, structure_, probe, raw):
        betti, vl, text = raw
        self.structure = structure_
        self.probe = probe
        self.betti = betti
        self.report = _json.loads(text)
        self.voids = [Void(k + 1, r, self.report["voids"][k]["atoms"]) for k, r in enumerate(vl)]

    @property
    def volumes(self):
        return _np.array([v.volume for v in self.voids])

    def table(self):
        """One row per void: a pandas DataFrame when pandas is present, else a
        numpy structured array."""
        rows = [(v.id, v.volume, v.area, v.ms_volume, v.ms_area, v.clearance, v.centre[0],
                 v.centre[1], v.centre[2], len(v.lining)) for v in self.voids]
        names = ["id", "volume", "area", "ms_volume", "ms_area", "clearance", "x", "y", "z",
                 "n_lining"]
        return _table(rows, names, ["i8"] + ["f8"] * 8 + ["i8"])

    def __repr__(self):
        return "<molmorph.Voids betti=%s, %d voids>" % (self.betti, len(self.voids))

    def _repr_html_(self):
        head = "<b>betti</b> b0 %d, b1 %d, b2 %d (probe %.2f Å)" % (self.betti + (self.probe,))
        rows = [(v.id, "%.2f" % v.volume, "%.2f" % v.area, "%.2f" % v.clearance,
                 "(%.2f, %.2f, %.2f)" % tuple(v.centre),
                 self.report["voids"][v.id - 1].get("lining_residues", ""))
                for v in self.voids]
        return head + _html_table(["void", "volume Å³", "area Å²", "clearance Å", "centre",
                                   "lining residues"], rows)

    def plot(self, ax=None):
        """A bar chart of the void volumes (matplotlib)."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots()
        ax.bar([v.id for v in self.voids], self.volumes)
        ax.set_xlabel("void")
        ax.set_ylabel("volume (Å³)")
        return ax


def _table(rows, names, types):
    try:
        import pandas
        return pandas.DataFrame.from_records(rows, columns=names)
    except ImportError:
        return _np.array(rows, dtype=list(zip(names, types)))


def voids(s, probe=None):
    """Betti numbers and voids of s: a Structure, a path, or (xyz, radii).

    probe (Å) is added to every radius; default: the library's (as `molmorph
    voids`)."""
    s = _as_structure(s)
    p = _probe(probe)
    return Voids(s, p, _core.voids(s._core, probe=p))


class Tunnels:
    """The tunnels a probe passes through the spheres (core/tunnels.h), widest
    bottleneck first: report is the dict `molmorph tunnels --json` writes;
    bottleneck (Å, the largest probe that passes), length (Å) and openings
    (how many) are arrays with one entry per tunnel."""

    def __init__(self, structure_, probe, text):
        self.structure = structure_
        self.probe = probe
        self.report = _json.loads(text)
        t = self.report["tunnels"]
        self.bottleneck = _np.array([x["bottleneck_radius"] for x in t], dtype=float)
        self.length = _np.array([x["length"] for x in t], dtype=float)
        self.openings = _np.array([len(x["openings"]) for x in t], dtype=_np.int64)

    def __len__(self):
        return len(self.report["tunnels"])

    def __repr__(self):
        return "<molmorph.Tunnels %d tunnels (β1 %d) at probe %.2f Å>" % (
            len(self), self.report["beta1"], self.probe)

    def _repr_html_(self):
        rows = [(k + 1, "%.3f" % x["bottleneck_radius"], "%.2f" % x["length"], len(x["openings"]),
                 ", ".join(x.get("bottleneck_residues", [])[:6]))
                for k, x in enumerate(self.report["tunnels"])]
        return ("<b>%d tunnels</b> (β1 %d, probe %.2f Å)" % (len(self), self.report["beta1"],
                                                            self.probe)
                + _html_table(["tunnel", "bottleneck Å", "length Å", "openings",
                               "bottleneck residues"], rows))


def tunnels(s, probe=1.4, ring_tol=None):
    """The tunnels of s (a Structure, a path or (xyz, radii)) at probe (Å,
    default 1.4 as `molmorph tunnels`); ring_tol (Å) as --ring-tol."""
    s = _as_structure(s)
    p = float(probe)
    return Tunnels(s, p, _core.tunnels(s._core, probe=p,
                                       ring_tol=-1.0 if ring_tol is None else float(ring_tol)))


class Persistence:
    """The persistence diagram of the weighted alpha filtration of the spheres
    inflated by the probe (core/persist.h; what `molmorph cavities` ranks by).

    dim (int), birth, death (α: growth of squared radii, Å²), birth_probe,
    death_probe (the equivalent probe radii, Å), spread (their conversion
    spread, 0 for equal radii): one entry per finite pair, sorted by
    dimension, birth, death; essential: the classes that never die per
    dimension."""

    def __init__(self, structure_, probe, raw):
        self.structure = structure_
        self.probe = probe
        self.dim = raw["dim"]
        self.birth, self.death = raw["alpha"][:, 0], raw["alpha"][:, 1]
        self.birth_probe, self.death_probe = raw["probe"][:, 0], raw["probe"][:, 1]
        self.spread = raw["spread"]
        self.simplices = raw["simplices"]
        self.essential = raw["essential"]

    @property
    def counts(self):
        return tuple(int((self.dim == d).sum()) for d in range(3))

    def diagram(self, dim):
        """The (birth, death) pairs of one dimension as an m×2 array (α, Å²)."""
        k = self.dim == dim
        return _np.stack([self.birth[k], self.death[k]], axis=1)

    def __len__(self):
        return len(self.dim)

    def __repr__(self):
        return "<molmorph.Persistence pairs %s, essential %s, probe %.2f Å>" % (
            self.counts, self.essential, self.probe)

    def _repr_html_(self):
        rows = []
        for d in range(3):
            k = self.dim == d
            life = self.death_probe[k] - self.birth_probe[k]
            rows.append((d, int(k.sum()), self.essential[d],
                         "%.3f" % life.max() if k.any() else "-"))
        return ("<b>persistence</b> (probe %.2f Å)" % self.probe
                + _html_table(["dimension", "pairs", "essential", "longest (probe Å)"], rows))


def persistence(s, probe=1.4):
    """The persistence diagram of s (a Structure, a path or (xyz, radii)) with
    every radius grown by probe (Å, default 1.4 as `molmorph cavities`)."""
    s = _as_structure(s)
    p = float(probe)
    return Persistence(s, p, _core.persistence(s._core, probe=p))


class Tracking:
    """Voids followed from frame to frame.

    report: the dict `molmorph track --json` writes; betti: frames×3 int array;
    volumes: per frame, the list of void volumes; total_volume: per frame."""

    def __init__(self, text):
        self.report = _json.loads(text)
        self.tracks = self.report["tracks"]

    # the arrays are made when first asked for (a report alone needs no numpy)
    @property
    def betti(self):
        return _np.array([f["betti"] for f in self.report["frames"]],
                         dtype=_np.int64).reshape(-1, 3)

    @property
    def volumes(self):
        return [_np.array([v["volume"] for v in f["voids"]]) for f in self.report["frames"]]

    @property
    def total_volume(self):
        return _np.array([v.sum() for v in self.volumes])

    def table(self):
        """One row per void per frame (frame, track, volume, area, clearance, x, y, z)."""
        rows = []
        for f in self.report["frames"]:
            for v in f["voids"]:
                c = v["center"]
                rows.append((f["frame"], v["track"], v["volume"], v["area"], v["clearance"],
                             c[0], c[1], c[2]))
        return _table(rows, ["frame", "track", "volume", "area", "clearance", "x", "y", "z"],
                      ["i8", "i8", "f8", "f8", "f8", "f8", "f8", "f8"])

    def __repr__(self):
        return "<molmorph.Tracking %d frames, %d tracks>" % (len(self.betti), len(self.tracks))

    def _repr_html_(self):
        rows = [(t["id"], "%d-%d" % (t["first"], t["last"]), t["frames_present"],
                 "%.2f" % t["max_volume"], t.get("lining_residues", "")) for t in self.tracks]
        return ("<b>%d frames</b>, %d tracks" % (len(self.betti), len(self.tracks))
                + _html_table(["track", "frames", "present", "max volume Å³", "lining"], rows))

    def plot(self, ax=None):
        """β1, β2 and the total void volume against frame (matplotlib)."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots()
        f = _np.arange(1, len(self.betti) + 1)
        ax.plot(f, self.betti[:, 1], label="β1")
        ax.plot(f, self.betti[:, 2], label="β2")
        ax.set_xlabel("frame")
        ax2 = ax.twinx()
        ax2.plot(f, self.total_volume, "k:", label="void volume")
        ax2.set_ylabel("void volume (Å³)")
        ax.legend(loc="upper left")
        return ax

    def _repr_png_(self):
        try:
            import matplotlib
            matplotlib.use("Agg")
            ax = self.plot()
        except ImportError:
            return None
        return _png(ax.figure)


def track(frames, structure=None, top=None, probe=None, overlap=None, start=1, stop=0, step=1,
          select=None, keep_water=False, keep_hydrogens=False, format=None):
    """Tracks voids along frames.

    frames: a trajectory or multi-model file (a path; with top= for DCD, XTC,
    TRR), a list of structure files, or any iterable of n×3 coordinate arrays
    of structure's atoms (structure: a Structure or a path), consumed one at
    a time: only the frame being linked is held, as the library's
    incremental tracker does for `molmorph track`.  As `molmorph track`;
    probe and overlap default to the library's."""
    p = _probe(probe)
    ov = _core.defaults()["overlap"] if overlap is None else float(overlap)
    paths = [frames] if isinstance(frames, (str, bytes)) or hasattr(frames, "__fspath__") \
        else frames if isinstance(frames, (list, tuple)) and frames and all(
            isinstance(f, str) for f in frames) else None
    if paths is not None:
        return Tracking(_core.track_source([str(f) for f in paths], top=top and str(top),
                                           format=format, select=select, keep_water=keep_water,
                                           keep_hydrogens=keep_hydrogens, probe=p, overlap=ov,
                                           start=start, stop=stop, step=step))
    if structure is None:
        raise ValueError("track: coordinate frames need structure= (a Structure or a path)")
    s = _as_structure(structure)
    n = len(frames) if hasattr(frames, "__len__") else 0
    t = Tracking(_core.track_stream(s._core, frames, probe=p, overlap=ov, nframes=n))
    t.report["frames_count"] = len(t.report["frames"])   # an iterator's is known only at the end
    return t


class Morph:
    """A morph: xyz (frames×n×3, Å), atoms (the particles' table, A's names), and
    report (the dict `molmorph morph --report` writes)."""

    def __init__(self, raw):
        text, self.atoms, self.xyz = raw
        self.report = _json.loads(text)

    def __len__(self):
        return len(self.xyz)

    def __repr__(self):
        return "<molmorph.Morph %d frames of %d atoms, match %s>" % (
            self.xyz.shape[0], self.xyz.shape[1], self.report["match"]["mode"])

    def _repr_html_(self):
        r = self.report
        rows = [(k, r[k]) for k in ("rmsd_before", "rmsd_after", "rmsd_rigid", "rigid_atoms",
                                    "max_bond_deviation", "ca_rmsd") if k in r]
        return ("<b>morph</b> %d frames of %d atoms; match %s (%s)" % (
            self.xyz.shape[0], self.xyz.shape[1], r["match"]["mode"], r["match"].get("why", ""))
            + _html_table(["", "value"], rows))

    def plot(self, ax=None):
        """Each frame's RMSD from the first and from the last frame (matplotlib)."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots()
        d0 = _np.sqrt(((self.xyz - self.xyz[0]) ** 2).sum(-1).mean(-1))
        d1 = _np.sqrt(((self.xyz - self.xyz[-1]) ** 2).sum(-1).mean(-1))
        f = _np.arange(1, len(self.xyz) + 1)
        ax.plot(f, d0, label="RMSD from A")
        ax.plot(f, d1, label="RMSD from B")
        ax.set_xlabel("frame")
        ax.set_ylabel("Å")
        ax.legend()
        return ax

    def _repr_png_(self):
        try:
            import matplotlib
            matplotlib.use("Agg")
            ax = self.plot()
        except ImportError:
            return None
        return _png(ax.figure)


def morph(a, b, frames=None, match="auto", method=None, rate=None, stagger=None, domains=False,
          timing=True):
    """Matches a with b and morphs a into b (Structures or paths), as `molmorph
    morph A B`: frames (default the library's, 50), match auto|names|sequence|
    shape, method corkscrew|residue|linear, rate linear|ramp|sinusoidal."""
    a, b = _as_structure(a), _as_structure(b)
    d = _core.defaults()
    return Morph(_core.morph(a._core, b._core, frames=int(d["frames"] if frames is None
                                                           else frames),
                             match=match, method=method, rate=rate,
                             stagger=-1.0 if stagger is None else float(stagger),
                             domains=bool(domains), timing=bool(timing)))


def _binary():
    """The molmorph executable beside this package (build tree: build/python/
    molmorph -> bin/; installed: lib/python3/dist-packages/molmorph -> bin/),
    else $MOLMORPH, else PATH."""
    import os
    import shutil
    here = os.path.dirname(os.path.abspath(__file__))
    for rel in ("../../../bin/molmorph", "../../../../bin/molmorph"):
        p = os.path.normpath(os.path.join(here, rel))
        if os.access(p, os.X_OK):
            return p
    return os.environ.get("MOLMORPH") or shutil.which("molmorph")


def render(source, out=None, size=(800, 600), color=None, style=None, view=None, frame=None,
           probe=None, select=None):
    """Draws the atoms off screen (VTK under a private Xvfb) as `molmorph render`.

    source: a path (a trajectory or multi-model file: frame= picks one) or a
    Structure read from a file.  With out (.png, .tif, .jpg, .gif, ...) the
    image is written there and out is returned; without, the image comes back
    as an H×W×C uint8 array.  The renderer is the CLI's plugin, run as a
    process (its rendering is not in libmolmorph); its error message is raised
    as ValueError (bad input) or RuntimeError."""
    import os
    import subprocess
    import tempfile
    path = source.source if isinstance(source, Structure) else str(source)
    exe = _binary()
    if not exe:
        raise RuntimeError("render: the molmorph executable was not found (set MOLMORPH)")
    with tempfile.TemporaryDirectory() as d:
        target = str(out) if out is not None else os.path.join(d, "image.png")
        args = [exe, "render", path, "-o", target, "--size", "%dx%d" % tuple(size), "-q"]
        for opt, val in (("--color", color), ("--style", style), ("--view", view),
                         ("--frame", frame), ("--probe", probe), ("--select", select)):
            if val is not None:
                args += [opt, str(val)]
        r = subprocess.run(args, capture_output=True, text=True)
        if r.returncode:
            msg = r.stderr.strip().splitlines()[0] if r.stderr.strip() else "render failed"
            msg = msg.split(": ", 1)[1] if msg.startswith("molmorph render: ") else msg
            raise (ValueError if r.returncode in (1, 2) else RuntimeError)(msg)
        if out is not None:
            return out
        import matplotlib.image
        img = matplotlib.image.imread(target)
        return (img * 255 + 0.5).astype(_np.uint8) if img.dtype != _np.uint8 else img
