"""Result status codes shared by the compiled core and the Python layer (after Parcels/diffrax)."""

OK = 0
MAX_STEPS = 1
STEP_SIZE_UNDERFLOW = 2
NON_FINITE = 3
WALL_PENETRATION = 4
EVENT_OVERFLOW = 5
NOT_SETTLED = 6
OUTSIDE_MOTION = 7

NAMES = {
    OK: "ok",
    MAX_STEPS: "max_steps",
    STEP_SIZE_UNDERFLOW: "step_size_underflow",
    NON_FINITE: "non_finite",
    WALL_PENETRATION: "wall_penetration",
    EVENT_OVERFLOW: "event_overflow",
    NOT_SETTLED: "not_settled",
    OUTSIDE_MOTION: "outside_motion_table",
}

EXPLANATIONS = {
    "ok": "the run finished and the motion settled into a periodic state",
    "max_steps": "the step budget (solver.max_steps) ran out before the end time",
    "step_size_underflow": "the step size fell below round-off: the equations became too stiff",
    "non_finite": "a NaN or infinity appeared in the state",
    "wall_penetration": "the wall overlap exceeded solver.max_overlap * d (contact too soft or too fast)",
    "event_overflow": "more contacts than the event buffer holds",
    "not_settled": "the per-period metrics still drift over the averaging window (transient): "
    "run more periods",
    "interrupted": "the run was stopped before its end (killed, or its machine went away): the store "
    "holds the samples up to its last checkpoint; orelift run --resume OUT goes on from there",
    "outside_motion_table": "the particle left the elevation range of the modal motion's mode shapes "
    "(riser.motion.shapes): extend the shapes table",
}
