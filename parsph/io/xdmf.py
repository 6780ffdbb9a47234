"""``snapshots.xdmf``: the snapshot series for ParaView / VisIt (XDMF 3).

A temporal collection of grids, one per snapshot, each a Polyvertex
topology on the ``/particles/x`` geometry (XY in 2D, XYZ in 3D) with every
other dataset as a node attribute (vectors such as ``v`` as Vector
attributes, 2 components in 2D). Checked with ParaView's own reader
(``pvpython``, Xdmf3ReaderS) in tests/integration/test_paraview.py. Rank 0 rewrites the file (atomically)
after each snapshot, so it always names files that exist.
"""
import os
from xml.sax.saxutils import quoteattr

import h5py

_NUMBER = {"f": "Float", "i": "Int", "u": "UInt", "b": "UChar"}


def _item(path_in_run, dset):
    dims = " ".join(str(d) for d in dset.shape)
    kind = _NUMBER.get(dset.dtype.kind, "Float")
    return (f'<DataItem Dimensions="{dims}" NumberType="{kind}" Precision="{dset.dtype.itemsize}" '
            f'Format="HDF">{path_in_run}:{dset.name}</DataItem>')


def write_xdmf(run_dir, snapshot_files):
    """(Re)write RUN_DIR/snapshots.xdmf for the given snapshot files (in order)."""
    grids = []
    for path in snapshot_files:
        rel = os.path.relpath(path, run_dir)
        with h5py.File(path, "r") as fh:
            grp = fh["particles"]
            x = grp["x"]
            n, dim = x.shape
            t = float(fh.attrs["time"])
            attrs = []
            for name in grp:
                if name == "x":
                    continue
                d = grp[name]
                # (N, D) arrays are vector attributes: ParaView's Xdmf3 reader takes
                # 2-component vectors from the dataset itself (it skips HyperSlab
                # components) and shows their magnitude and components
                kind = "Vector" if d.ndim == 2 else "Scalar"
                attrs.append(f'<Attribute Name="{name}" AttributeType="{kind}" Center="Node">'
                             f'{_item(rel, d)}</Attribute>')
            geom = "XY" if dim == 2 else "XYZ"
            grids.append(
                f'<Grid Name={quoteattr(os.path.basename(path))} GridType="Uniform">'
                f'<Time Value="{t!r}"/>'
                f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>'
                f'<Geometry GeometryType="{geom}">{_item(rel, x)}</Geometry>'
                + "".join(attrs) + "</Grid>")
    text = ('<?xml version="1.0" ?>\n<Xdmf Version="3.0"><Domain>'
            '<Grid Name="particles" GridType="Collection" CollectionType="Temporal">\n'
            + "\n".join(grids) + "\n</Grid></Domain></Xdmf>\n")
    out = os.path.join(run_dir, "snapshots.xdmf")
    with open(out + ".tmp", "w") as fh:
        fh.write(text)
    os.replace(out + ".tmp", out)
