"""The colour grids of a run as HDF5 + XDMF, for ParaView (rank 0 writes).

``RUN_DIR/figures/colour_grid.h5`` holds one float32 dataset per snapshot
(``/c/NNNNNN``, stored [z,] y, x so that x varies fastest, as XDMF expects;
gzip) and ``colour_grid.xdmf`` a
temporal collection of 2D/3DCoRectMesh grids with the colour as a node
attribute, nodes at (i + 1/2) dr like the particle lattice. ParaView draws
the interface as its c = 0.5 contour; ``scripts/paraview_isosurface.py`` does
it from the command line with ``pvpython``.
"""
import os

import h5py
import numpy as np

NAME = "colour_grid"


class GridWriter:
    """Appends colour grids (t+, grid) and rewrites the XDMF after each."""

    def __init__(self, fig_dir, dr, t_c=1.0):
        self.dir, self.dr, self.t_c = fig_dir, dr, t_c
        self.h5 = os.path.join(fig_dir, NAME + ".h5")
        self.entries = []
        with h5py.File(self.h5, "w") as fh:
            fh.create_group("c")

    def append(self, t_plus, c):
        name = f"{len(self.entries):06d}"
        with h5py.File(self.h5, "a") as fh:
            # reversed axes: XDMF lists dimensions slowest first and takes the fastest as x
            data = np.ascontiguousarray(np.asarray(c, np.float32).transpose())
            fh["c"].create_dataset(name, data=data, compression="gzip", compression_opts=1)
            fh["c"][name].attrs["t_plus"] = t_plus
        self.entries.append((t_plus, name, c.shape[::-1]))
        self._write_xdmf()

    def _write_xdmf(self):
        grids = []
        for t_plus, name, shape in self.entries:
            dim = len(shape)
            dims = " ".join(str(s) for s in shape)
            origin = " ".join(["%r" % (0.5 * self.dr)] * dim)
            spacing = " ".join(["%r" % self.dr] * dim)
            topo = "3DCoRectMesh" if dim == 3 else "2DCoRectMesh"
            geom = "ORIGIN_DXDYDZ" if dim == 3 else "ORIGIN_DXDY"
            item = f'<DataItem Dimensions="{dim}" NumberType="Float" Precision="8" Format="XML">'
            grids.append(
                f'<Grid Name="{name}" GridType="Uniform"><Time Value="{t_plus!r}"/>'
                f'<Topology TopologyType="{topo}" Dimensions="{dims}"/>'
                f'<Geometry GeometryType="{geom}">{item}{origin}</DataItem>{item}{spacing}</DataItem>'
                f'</Geometry><Attribute Name="colour" AttributeType="Scalar" Center="Node">'
                f'<DataItem Dimensions="{dims}" NumberType="Float" Precision="4" Format="HDF">'
                f'{NAME}.h5:/c/{name}</DataItem></Attribute></Grid>')
        text = ('<?xml version="1.0" ?>\n<Xdmf Version="3.0"><Domain>'
                '<Grid Name="colour" GridType="Collection" CollectionType="Temporal">\n'
                + "\n".join(grids) + "\n</Grid></Domain></Xdmf>\n")
        path = os.path.join(self.dir, NAME + ".xdmf")
        with open(path + ".tmp", "w") as fh:
            fh.write(text)
        os.replace(path + ".tmp", path)
