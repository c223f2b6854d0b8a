"""The named structures that a swarm run hands its kernels, instead of long lists of arrays of
the same shapes that would compile just as well swapped: ``Swarm``, the particles' stepper arrays,
their contact records and what they all share; ``Settings``, how the run is stepped and what the
section holds; ``Grouping``, the groups of a macro step.
"""

from typing import NamedTuple

import numpy as np


class Swarm(NamedTuple):
    """Every particle's stepper (row i of each per-particle array is particle i's, as in
    ``orelift.core.integrator.integrate``): radius, parameters, working state, stages, force
    terms, history state and modes, stepper record (``orelift.core.integrator.STEPPER``), counters, wall contact records and
    samples; the pair contact records (``pair_events[i]``: those of i with a partner of higher
    index), their counts and where the open ones begin; and what all particles share: the
    options, the axis motion, the output times, the pair material and the section's length.
    ``p_all`` is an array of particle records (``orelift.core.params.PARAMS``); ``o`` is a
    one-row array of the options record, read as ``o[0]`` (numba cannot hand a record itself
    into a parallel loop)."""

    radii: np.ndarray
    p_all: np.ndarray
    work: np.ndarray
    k: np.ndarray
    terms: np.ndarray
    hs: np.ndarray
    hist: np.ndarray
    st: np.ndarray
    counters: np.ndarray
    events: np.ndarray
    samples: np.ndarray
    pair_events: np.ndarray
    n_pair_events: np.ndarray
    open_from: np.ndarray
    o: np.ndarray
    motion: np.ndarray
    t_out: np.ndarray
    material: np.ndarray
    length: float


class Settings(NamedTuple):
    """How a swarm run is stepped (``orelift.swarm.driver.run_swarm``): its end, the longest
    macro step, the neighbour skin's largest share of the smallest diameter, the most contact
    clusters in a group, the threads that share the groups; and the section: its radius, the
    slab that the local voidage is taken over, and whether the voidage drag and the mixture's
    buoyancy follow the particles."""

    t_end: float
    macro_step: float
    skin_fraction: float
    max_group: int
    lanes: int
    pipe_radius: float
    slab: float
    voidage_on: bool
    mixture_buoyancy: bool


class Grouping(NamedTuple):
    """The groups of a macro step (``orelift.swarm.driver.group_pairs``): the particles ordered by
    group, group g's being order[first[g]:first[g + 1]]; each particle's index in its group and
    its group; the pairs of group g as local indices, local_pairs[pair_first[g]:pair_first[g + 1]]."""

    order: np.ndarray
    first: np.ndarray
    local: np.ndarray
    group: np.ndarray
    pair_first: np.ndarray
    local_pairs: np.ndarray
