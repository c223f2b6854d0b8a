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


@kernel
def impact_step(t, y, h, k, p, o, motion, terms, ynew, hist, hs, load, fresh):
    """One step of h from (t, y) with k[0] = f(t, y) given (its contact force in load[0:3]):
    ynew, k[6] the derivative at its end (first same as last), stages 2-5 for the cubic Hermite
    dense output (``orelift.core.dopri.hermite_stages``), the contact force at the end in
    load[3:6] and its impulse over the step in load[6:9] (the velocity change it made). With
    ``fresh`` the fluid forces are evaluated at the step's end, else held in ``terms``."""
    for i in range(3):
        ynew[i] = y[i] + h * (y[3 + i] + 0.5 * h * k[0, 3 + i])
        ynew[3 + i] = y[3 + i] + h * k[0, 3 + i]  # predicted
        ynew[6 + i] = y[6 + i] + h * k[0, 6 + i]  # predicted
    force_terms(t + h, ynew, p, o, motion, True, terms, k[6], hist, hs, fresh)
    for i in range(3, 9):
        ynew[i] = y[i] + 0.5 * h * (k[0, i] + k[6, i])
    for i in range(3):
        k[6, i] = ynew[3 + i]
        load[3 + i] = terms[T_CONTACT, i]
        load[6 + i] = 0.5 * h * (load[i] + load[3 + i])
    hermite_stages(y, ynew, k, h)
