"""molmorph on MDAnalysis: voids frame by frame on any Universe, and morphs as Universes.

    import MDAnalysis as mda, molmorph.mda
    u = mda.Universe("adk_closed.pdb", "adk_dims.dcd")
    ct = molmorph.mda.CavityTracker(u.atoms, probe=1.4).run()
    ct.results.betti          # n_frames × 3
    ct.results.volumes        # per frame, the void volumes (Å³)
    ct.results.table          # DataFrame (pandas) or structured array
    ct.run(parallel=2)        # frames split over 2 processes: identical results

The atoms become spheres as `molmorph` makes them from a file: water and
hydrogens dropped unless kept, Bondi radii by element (the Universe's
elements, else its types, else inferred from the names as the PDB reader
does)."""
import numpy as np

import MDAnalysis as mda
from MDAnalysis.analysis.base import AnalysisBase

from . import _core, _table, _probe, Structure, Morph

__all__ = ["CavityTracker", "structure_of", "morph_universe"]


def _attr(ag, *names):
    for n in names:
        try:
            v = getattr(ag, n)
        except (AttributeError, MDAnalysis_NoData):
            continue
        return [str(x) for x in v]
    return None


try:
    from MDAnalysis.exceptions import NoDataError as MDAnalysis_NoData
except ImportError:  # pragma: no cover
    MDAnalysis_NoData = AttributeError


def structure_of(ag, keep_water=False, keep_hydrogens=False, select=None):
    """The Structure of an AtomGroup at its current frame (atom policy applied)."""
    # Without elements, the names decide as in molmorph's PDB reader (types
    # are force-field types in PSF and TPR topologies, not elements).
    elements = _attr(ag, "elements")
    if elements is not None and not any(elements):
        elements = None
    chains = _attr(ag, "chainIDs") or None
    icodes = _attr(ag, "icodes")
    segids = _attr(ag, "segids")
    if segids is not None:      # columns 73-76 of a PDB record, as the reader keeps them
        segids = [x[:4] for x in segids]
    src = getattr(ag.universe, "filename", None) or "atoms"
    return Structure(_core.from_atoms(
        np.asarray(ag.positions, dtype=np.float64), _attr(ag, "names"), _attr(ag, "resnames"),
        chains, icodes, elements, segids, [int(r) for r in ag.resids], None,
        str(src), select, bool(keep_water), bool(keep_hydrogens)))


def _frame(core, idx, positions, probe):
    xyz = np.ascontiguousarray(positions[idx], dtype=np.float64)
    betti, voids, _ = _core.voids(core, probe=probe, xyz=xyz)
    return betti, [(v[0], v[1], v[4], v[5]) for v in voids]


def _chunk(args):
    """Worker of the parallel run: frames of one chunk, in order."""
    ag, opts, frames = args
    s = structure_of(ag, **opts["policy"])
    idx = s.atoms["index"]
    out = []
    for ts in ag.universe.trajectory[frames]:
        out.append((ts.frame, ts.time) + _frame(s._core, idx, ag.positions, opts["probe"]))
    return out


def _own_chunk(args):
    """A chunk on its own copy of the Universe (a pickled copy reopens the
    trajectory), so that threads never share a reader's position."""
    import pickle
    ag, opts, frames = args
    return _chunk((pickle.loads(pickle.dumps(ag)), opts, frames))


def _dask_chunks(jobs):
    """The chunks as dask tasks on the current scheduler (threads unless the
    caller configured another, e.g. a distributed Client): the C calls
    release the GIL, so threads run the frames in parallel."""
    import dask
    return list(dask.compute(*[dask.delayed(_own_chunk)(j) for j in jobs]))


class CavityTracker(AnalysisBase):
    """β0, β1, β2 and every void (volume, area, clearance, centre) of each frame.

    results.betti (n_frames × 3 int), results.volumes (list of arrays),
    results.total_volume, results.n_voids, results.frames, results.times,
    results.table (one row per void per frame: DataFrame with pandas, else a
    structured array).  run(start, stop, step, parallel=N) splits the frames
    over N processes (backend="multiprocessing") or N dask tasks
    (backend="dask": the current dask scheduler, threads by default); the
    results are identical to the serial run's."""

    def __init__(self, atomgroup, probe=None, keep_water=False, keep_hydrogens=False,
                 select=None, **kwargs):
        super().__init__(atomgroup.universe.trajectory, **kwargs)
        self._ag = atomgroup
        self.probe = _probe(probe)
        self._policy = {"keep_water": keep_water, "keep_hydrogens": keep_hydrogens,
                        "select": select}
        self._parallel = None

    def run(self, start=None, stop=None, step=None, frames=None, verbose=None, parallel=None,
            backend="multiprocessing"):
        if backend not in ("multiprocessing", "dask"):
            raise ValueError("backend must be 'multiprocessing' or 'dask', not %r" % (backend,))
        self._backend = backend
        self._parallel = parallel if parallel and parallel > 1 else None
        if self._parallel is None:
            return super().run(start=start, stop=stop, step=step, frames=frames, verbose=verbose)
        self._setup_frames(self._trajectory, start=start, stop=stop, step=step, frames=frames)
        self._prepare()
        idx = np.arange(len(self._trajectory))[self._sliced_trajectory_slice()] \
            if frames is None else np.asarray(frames)
        self._run_parallel(idx)
        self._conclude()
        return self

    def _sliced_trajectory_slice(self):
        return slice(self.start, self.stop, self.step)

    def _run_parallel(self, idx):
        import multiprocessing
        chunks = [c for c in np.array_split(idx, self._parallel) if len(c)]
        opts = {"policy": self._policy, "probe": self.probe}
        jobs = [(self._ag, opts, c.tolist()) for c in chunks]
        if self._backend == "dask":
            parts = _dask_chunks(jobs)
        else:
            ctx = multiprocessing.get_context("spawn")   # libgomp's threads do not survive fork
            with ctx.Pool(len(chunks)) as pool:
                parts = pool.map(_chunk, jobs)
        rows = [r for p in parts for r in p]
        self._rows = rows

    def _prepare(self):
        self._structure = structure_of(self._ag, **self._policy)
        self._idx = self._structure.atoms["index"]
        self._rows = []

    def _single_frame(self):
        self._rows.append((self._ts.frame, self._ts.time)
                          + _frame(self._structure._core, self._idx, self._ag.positions,
                                   self.probe))

    def _conclude(self):
        rows = self._rows
        r = self.results
        r.frames = np.array([x[0] for x in rows], dtype=np.int64)
        r.times = np.array([x[1] for x in rows], dtype=np.float64)
        r.betti = np.array([x[2] for x in rows], dtype=np.int64).reshape(-1, 3)
        r.volumes = [np.array([v[0] for v in x[3]]) for x in rows]
        r.total_volume = np.array([v.sum() for v in r.volumes])
        r.n_voids = np.array([len(v) for v in r.volumes], dtype=np.int64)
        table = [(f, k + 1, v[0], v[1], v[2], v[3][0], v[3][1], v[3][2])
                 for f, _, _, vs in rows for k, v in enumerate(vs)]
        r.table = _table(table, ["frame", "void", "volume", "area", "clearance", "x", "y", "z"],
                         ["i8", "i8", "f8", "f8", "f8", "f8", "f8", "f8"])
        r.n_spheres = len(self._idx)

    def _repr_html_(self):
        r = self.results
        if "betti" not in r:
            return "<b>CavityTracker</b> (not run)"
        rows = "".join("<tr><td>%d</td><td>%d %d %d</td><td>%.2f</td></tr>"
                       % (f, b[0], b[1], b[2], v) for f, b, v in
                       zip(r.frames, r.betti, r.total_volume))
        return ("<b>CavityTracker</b> %d frames, probe %.2f Å<table><tr><th>frame</th>"
                "<th>β0 β1 β2</th><th>void volume Å³</th></tr>%s</table>"
                % (len(r.frames), self.probe, rows))

    def plot(self, ax=None):
        """β1, β2 and the total void volume against frame (matplotlib)."""
        import matplotlib.pyplot as plt
        if ax is None:
            _, ax = plt.subplots()
        r = self.results
        ax.plot(r.frames, r.betti[:, 1], label="β1")
        ax.plot(r.frames, r.betti[:, 2], label="β2")
        ax.set_xlabel("frame")
        ax.legend(loc="upper left")
        ax.twinx().plot(r.frames, r.total_volume, "k:")
        return ax


def morph_universe(u_a, u_b, frames=None, match="auto", **kwargs):
    """The morph of u_a's atoms into u_b's (AtomGroups or Universes, current
    frames) as an in-memory Universe (one atom per matched pair, A's names),
    with the report as its attribute `morph_report`."""
    from . import morph as _morph
    ag_a = u_a.atoms if hasattr(u_a, "atoms") else u_a
    ag_b = u_b.atoms if hasattr(u_b, "atoms") else u_b
    m = _morph(structure_of(ag_a), structure_of(ag_b), frames=frames, match=match, **kwargs)
    return universe_of(m)


def universe_of(m):
    """An in-memory Universe of a molmorph.Morph."""
    from MDAnalysis.coordinates.memory import MemoryReader
    a = m.atoms
    n = len(a["names"])
    keys = list(zip(a["chains"], a["resseq"].tolist(), a["icodes"]))
    resindex, starts = [], []
    for i, k in enumerate(keys):
        if not i or keys[i - 1] != k:     # a new residue where the key changes
            starts.append(i)
        resindex.append(len(starts) - 1)
    nres = len(starts)
    u = mda.Universe.empty(n, n_residues=nres, atom_resindex=resindex, trajectory=False)
    u.add_TopologyAttr("name", a["names"])
    u.add_TopologyAttr("element", a["elements"])
    u.add_TopologyAttr("resname", [a["resnames"][s] for s in starts])
    u.add_TopologyAttr("resid", [int(a["resseq"][s]) for s in starts])
    u.add_TopologyAttr("chainID", a["chains"])
    u.load_new(np.asarray(m.xyz, dtype=np.float32), format=MemoryReader)
    u.morph_report = m.report
    return u
