"""Refinement that follows the interface (``resolution.fine_zone: interface``).

docs/method.md, "Refinement that follows the interface". At a neighbour build
that the skin makes due, once the coarse particles may have closed in on the
interface by half the band's slack (``due``: the largest displacement of a fine
particle plus that of a coarse one, summed over the builds; a relaxation's moves
count only where they move an interface particle), after the migration and the
new ghosts, every
rank marks its interface particles (a particle of the other phase within
2 h), gathers their positions from all ranks and then

* splits each coarse particle within ``fine_radius`` of an interface particle
  into the k^D fine sites of its cell (``physics/refinement.split``), each with
  m / k^D and the parent's velocity: the mass, momentum and centre of mass kept;
* merges fine particles with no interface particle within ``fine_radius`` + 2 k dr
  (the margin keeps a merged particle, whose centre of mass lies inside its
  cell, from splitting at once), k^D of one phase in one cell of the start's
  coarse lattice, taken in id order, into one at their centre of mass with their
  mass and momentum (``physics/refinement.merge``); the gas only, unless
  ``resolution.coarsen_liquid``: a coarse particle inside the liquid meets its
  fine neighbours out of rest, and the liquid is where the break-up is.

Every rank groups the same gathered candidates in id order, so the outcome,
its ids and its arithmetic do not depend on the rank count. A child takes its
parent's id (the first) or a new one from ``next_id``, counted over the
parents in id order; a merged particle takes its group's smallest id, and the
rank that owns that member creates it. The caller migrates and rebuilds the
ghosts afterwards. The colour, density and forces of the new particles are
those of the next force evaluation, which follows at once.
"""
import numpy as np

from .kernels.proximity import any_within
from .physics.refinement import coarse_cells, merge, merge_groups, split

LIQUID = 1      # the scenes' phase tag of the liquid (the dense phase)
# A split's children start at this h over the fine one (by dimension) and shrink
# to it, linearly, over CHILD_H_STEPS steps. At the fine h on the fine sites they
# meet their neighbours 15-17 % denser than rho0 (the pair-kernel density beside a
# size jump), at 1.75 h within 1-2 % (benchmarks/split_start.py --ideal); below 2
# so that h still tells a child (level 0, the fine reference volume) from a coarse
# particle. In 2D 1, the fine h at once: at 1.75 the column's run cost 1.2-1.5x
# and its gas error was no lower; in 3D 1.75, where the relaxations set the
# band's cost: 0.84x the wall to t+ 2 (docs/method.md, "Children at a larger h").
CHILD_H_START = {2: 1.0, 3: 1.75}
CHILD_H_STEPS = 500


class InterfaceRefinement:
    """Split and merge against the interface, on one rank's particles."""

    def __init__(self, case, state=None):
        d, r = case.derived, case.resolution
        self.dim, self.k = case.dim, d.coarse_factor
        self.size = self.k ** case.dim
        self.L = d.L
        self.dr_coarse = self.k * d.dr
        self.split_within = r.fine_radius
        self.merge_beyond = r.fine_radius + 2.0 * self.dr_coarse
        self.interface_reach = 2.0 * d.h
        self.coarsen_liquid = bool(r.coarsen_liquid)
        # Adapt once the coarse particles may have closed in on the fine ones by
        # half the slack between the band and the widest support of an interface
        # particle, (k + 1) h, less a skin for the interval until the next build:
        # the sum over the builds of the largest displacement of an interface
        # particle plus that of a coarse one (``Simulation._coarse_interface_approach``)
        # since the last adaptation measures it.
        self.support = (self.k + 1) * d.h
        self.every = max(0.5 * (r.fine_radius - self.support) - d.skin, 0.0)
        self.offset = np.r_[0.0, np.full(case.dim - 1, d.lattice_offset)]
        # the zoned start's ids end below n_side^D + (n_side / k)^D (scenes/lattice.py)
        state = state or {}
        self.next_id = int(state.get("next_id", d.n_side ** case.dim + (d.n_side // self.k) ** case.dim))
        self.active = True          # off while the start settles
        self.n_split = int(state.get("refined_split", 0))       # totals over the run (global)
        self.n_merged = int(state.get("refined_merged", 0))
        self.moved = float(state.get("refined_moved", 0.0))
        # coarse particles found within an interface particle's widest support at an
        # adaptation (split at once): the band's schedule held where this stays 0
        self.n_breach = int(state.get("refined_breach", 0))
        self.new_ids = np.zeros(0, np.int64)

    def loop_state(self):
        """What a checkpoint keeps of the refinement (the next new id, the totals)."""
        return {"next_id": self.next_id, "refined_split": self.n_split,
                "refined_merged": self.n_merged, "refined_moved": self.moved,
                "refined_breach": self.n_breach}

    def due(self, approach):
        """At a neighbour build with ``approach`` since the last (the coarse
        particles' closing in on the fine ones): whether to adapt now."""
        self.moved += approach
        if self.moved < self.every:
            return False
        self.moved = 0.0
        return True

    def interface_particles(self, slabs, parts):
        """The owned particles with one of the other phase within 2 h (ghosts
        present, positions wrapped): the interface whose approach the schedule
        measures and against which :meth:`adapt` splits and merges."""
        p, n = parts, parts.n_owned
        lo, length, periodic = slabs.search_box()
        return any_within(p.x[:n], self.interface_reach, p.x, lo, length, periodic,
                          tag_q=p.phase[:n], tag_t=p.phase)

    def adapt(self, slabs, parts):
        """Split and merge this rank's owned particles (ghosts present, positions
        wrapped). Returns the global (particles split, groups merged); the caller
        rebuilds the ghosts when either is non-zero."""
        p, n, dim = parts, parts.n_owned, self.dim
        interface = self.interface_particles(slabs, parts)
        targets = np.concatenate([t.reshape(-1, dim) for t in
                                  slabs.allgather_objects(p.x[:n][interface])])
        level = p.level[:n]
        reach = np.where(level == 1, self.split_within, self.merge_beyond)
        near = any_within(p.x[:n], reach, targets, np.zeros(dim), np.full(dim, self.L),
                          np.ones(dim, np.bool_))
        split_rows = np.flatnonzero((level == 1) & near)
        inside = any_within(p.x[:n][split_rows], self.support, targets, np.zeros(dim),
                            np.full(dim, self.L), np.ones(dim, np.bool_))
        self.n_breach += slabs.total(int(inside.sum()))
        merge_rows = np.flatnonzero((level == 0) & ~near & (self.coarsen_liquid | (p.phase[:n] != LIQUID)))

        # the same candidates on every rank, in id order
        got = slabs.allgather_objects((p.id[split_rows], p.id[merge_rows], p.x[merge_rows],
                                       p.v[merge_rows], p.phase[merge_rows]))
        parents = np.sort(np.concatenate([g[0] for g in got]))
        cand_id = np.concatenate([g[1] for g in got])
        cand_x = np.concatenate([g[2].reshape(-1, dim) for g in got])
        cand_v = np.concatenate([g[3].reshape(-1, dim) for g in got])
        cand_phase = np.concatenate([g[4] for g in got])
        cells = coarse_cells(cand_x, self.L, self.dr_coarse, self.offset)
        order, groups = merge_groups(cells, cand_phase, cand_id, self.size)
        n_groups = int(groups[-1]) + 1 if len(groups) else 0
        if len(parents) == 0 and n_groups == 0:
            self.new_ids = np.zeros(0, np.int64)
            return 0, 0

        new = []
        if len(split_rows):
            new.append(self._children(p, split_rows, parents))
        merged_ids = cand_id[order]
        gone = np.isin(p.id[:n], merged_ids)
        # each group's first row: its smallest id, which the merged particle takes
        first = np.r_[0, np.flatnonzero(np.diff(groups)) + 1] if n_groups else np.zeros(0, int)
        if n_groups:
            x_m, v_m, _ = merge(cand_x[order], cand_v[order], np.ones(len(order)), groups,
                                length=np.full(dim, self.L), periodic=np.ones(dim, bool))
            mine = np.isin(merged_ids[first], p.id[:n][merge_rows])
            new.append(_carried(x_m[mine], v_m[mine], cand_phase[order][first][mine],
                                np.ones(int(mine.sum()), np.int8), merged_ids[first][mine], dim))
        # every rank's new particles (global, sorted): the relaxation that follows moves them
        self.new_ids = np.unique(np.concatenate([
            parents, np.arange(self.next_id, self.next_id + len(parents) * (self.size - 1)),
            merged_ids[first]]).astype(np.int64))
        gone[split_rows] = True
        parts.keep(np.flatnonzero(~gone))
        for block in new:
            parts.append_owned(block)
        self.next_id += len(parents) * (self.size - 1)
        self.n_split += len(parents)
        self.n_merged += n_groups
        return len(parents), n_groups

    def _children(self, p, rows, parents):
        """The k^D children of the owned rows ``rows``: the first keeps the
        parent's id, the others take ids after ``next_id`` in the order of the
        parents' ids over all ranks."""
        dim, size = self.dim, self.size
        x_c, v_c, _, parent = split(p.x[rows], p.v[rows], np.ones(len(rows)), dim, self.k,
                                    self.dr_coarse)
        rank = np.searchsorted(parents, p.id[rows])          # the parent's place in id order
        j = np.tile(np.arange(size), len(rows))
        ids = np.where(j == 0, p.id[rows][parent],
                       self.next_id + rank[parent] * (size - 1) + j - 1)
        return _carried(x_c, v_c, p.phase[rows][parent], np.zeros(len(x_c), np.int8), ids, dim,
                        h_scale=CHILD_H_START[dim])


def _carried(x, v, phase, level, ids, dim, h_scale=1.0):
    """A block of new owned particles (particles.CARRIED): the accelerations are
    the next force evaluation's, which follows before they are read."""
    zeros = np.zeros((len(x), dim))
    return {"x": np.ascontiguousarray(x), "v": np.ascontiguousarray(v), "acc": zeros,
            "acc_tv": zeros.copy(), "phase": np.asarray(phase, np.int8),
            "level": np.asarray(level, np.int8), "id": np.asarray(ids, np.int64),
            "x_build": np.ascontiguousarray(x).copy(), "h_scale": np.full(len(x), h_scale),
            "h_scale_build": np.full(len(x), h_scale)}
