"""The multirate step through an impact (``solver.impact_step = "verlet"``, docs/model.md §4):
the stiff contact force advanced by velocity Verlet at t_c/N with one evaluation per step, the
fluid forces held between evaluations every ``FLUID_EVERY`` steps (as DEM codes step a contact,
e.g. LIGGGHTS' ``fix nve/sphere``; Allen & Tildesley, Computer Simulation of Liquids, 3.2).

The position follows Taylor's second-order step, the velocity and the tangential spring the
trapezoidal rule over the derivatives at the step's two ends; the end's derivative is taken at
the predicted state (velocity and spring by Euler), so that the dashpot and the spring see the
step's end to second order without a second evaluation.
"""

from orelift._jit import kernel
from orelift.core.dopri import hermite_stages
from orelift.core.params import T_CONTACT
from orelift.core.rhs import force_terms

# the fluid forces are evaluated afresh on every this-many-th step of an impact, held between
FLUID_EVERY = 10
# an impact's first steps stay Dormand-Prince steps under error control: the dashpot's
# delta^(1/4) onset (eq. 19) would leave a fixed step an error of order h^(5/4)
ONSET_STEPS = 3
# and its last, once the overlap is back below this fraction of its peak: the same delta^(1/4)
# where the contact ends
CLOSING_OVERLAP = 0.1


@kernel(inline="always")
def in_verlet_phase(ev, overlap_now):
    """Whether the impact of the open contact ``ev``, at ``overlap_now``, is past its first
    ``ONSET_STEPS`` steps and not yet back below ``CLOSING_OVERLAP`` of its peak overlap."""
    return ev.steps >= ONSET_STEPS and overlap_now >= CLOSING_OVERLAP * ev.max_overlap


@kernel(inline="always")
def predicted(y, k, h, ynew, blocks, ns):
    """The state at the step's end as predicted from (y, k[0]) into ynew: the positions of each
    of ``blocks`` particles (ns components each, positions then velocities) by Taylor's step,
    the rest (velocities, springs, a group's pair springs after the blocks) by Euler's."""
    for i in range(y.shape[0]):
        ynew[i] = y[i] + h * k[0, i]
    for b in range(blocks):
        for c in range(b * ns, b * ns + 3):
            ynew[c] = y[c] + h * (y[c + 3] + 0.5 * h * k[0, c + 3])


@kernel(inline="always")
def corrected(y, k, h, ynew, blocks, ns):
    """The step's end from the derivatives k[0] and k[6] (that at the predicted state): the
    trapezoid for all but the positions, which keep Taylor's step; k[6] then holds the end's
    derivative (its positions' the corrected velocity) and stages 2-5 the Hermite dense output."""
    for i in range(y.shape[0]):
        ynew[i] = y[i] + 0.5 * h * (k[0, i] + k[6, i])
    for b in range(blocks):
        for c in range(b * ns, b * ns + 3):
            ynew[c] = y[c] + h * (y[c + 3] + 0.5 * h * k[0, c + 3])
            k[6, c] = ynew[c + 3]
    hermite_stages(y, ynew, k, h)


@kernel(inline="always")
def impulse(load, h, force):
    """The contact force at the step's end (``force``) into load[3:6] and the contact's impulse
    over the step, h (F_0 + F_1) / 2 with F_0 in load[0:3], into load[6:9]: the velocity change
    the contact force made."""
    for c in range(3):
        load[3 + c] = force[c]
        load[6 + c] = 0.5 * h * (load[c] + force[c])


@kernel
def impact_step(t, y, h, k, p, o, motion, terms, ynew, hist, hs, load, fresh):
    """One step of h from (t, y) with k[0] = f(t, y) given (its contact force in load[0:3]):
    ynew, k[6] the derivative at its end (first same as last), stages 2-5 for the cubic Hermite
    dense output, and the contact load (``impulse``). With ``fresh`` the fluid forces are
    evaluated at the step's end, else held in ``terms``."""
    predicted(y, k, h, ynew, 1, y.shape[0])
    force_terms(t + h, ynew, p, o, motion, True, terms, k[6], hist, hs, fresh)
    corrected(y, k, h, ynew, 1, y.shape[0])
    impulse(load, h, terms[T_CONTACT])
