"""Threaded per-column reductions over rows, exact whatever the thread count.

Used by the decomposition's decomposition-independent sum
(:meth:`parsph.decomposition.slabs.Slabs.exact_sum`) and by the CSF net-force
correction (:meth:`parsph.stages.Pipeline._remove_net_csf_force`): a maximum and
a sum of integers do not depend on the order in which threads combine them.
"""
import numpy as np
from numba import njit, prange


@njit(parallel=True, cache=True)
def column_abs_max(values):
    """max_i |values[i, k]| per column k (0 for no rows)."""
    n, k = values.shape
    out = np.zeros(k)
    for j in range(k):
        m = 0.0
        for i in prange(n):
            m = max(m, abs(values[i, j]))
        out[j] = m
    return out


@njit(parallel=True, cache=True)
def quantised_column_sums(values, scale):
    """sum_i rint(values[i, k] / scale[k]) per column, as int64 (exact)."""
    n, k = values.shape
    out = np.zeros(k, np.int64)
    for j in range(k):
        s = 0
        for i in prange(n):
            s += np.int64(np.rint(values[i, j] / scale[j]))
        out[j] = s
    return out


@njit(parallel=True, cache=True)
def csf_force_rows(rows, phase, mass, acc_st, out):
    """out[i] = (m a_st, |m a_st|) of particle rows[i]: the columns of the CSF
    net force (eq. 2.19 summed over the masked particles)."""
    dim = acc_st.shape[1]
    for i in prange(rows.shape[0]):
        a = rows[i]
        m = mass[phase[a]]
        s = 0.0
        for d in range(dim):
            f = m * acc_st[a, d]
            out[i, d] = f
            s += f * f
        out[i, dim] = np.sqrt(s)


@njit(parallel=True, cache=True)
def subtract_uniform(acc, n, a0):
    """acc[:n] -= a0 (one vector for every particle), threaded."""
    for i in prange(n):
        for d in range(acc.shape[1]):
            acc[i, d] -= a0[d]
