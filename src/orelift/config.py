"""Case configuration: typed, validated, TOML in and out (defaults: docs/model.md §5).

Every quantity is SI. Dimensionless groups of the paper (f*D/U, A/D, beta, lambda) are derived
properties of ``Case``.
"""

from __future__ import annotations

import difflib
import functools
import math
import tomllib
import typing
from pathlib import Path
from typing import Annotated, Any, Literal

import tomli_w
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from orelift.errors import ConfigError

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Poisson = Annotated[float, Field(gt=-1.0, lt=0.5, allow_inf_nan=False)]
Restitution = Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False)]


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class Fluid(_Section):
    """Carrier liquid (sea water in the paper)."""

    density: Positive = Field(1000.0, description="rho_f [kg/m^3]")
    viscosity: Positive = Field(1.0e-3, description="dynamic viscosity mu_f [Pa s]")


MAX_HARMONICS = 8  # extra sinusoids of the riser motion


class Harmonic(_Section):
    """One extra sinusoid of the axis motion, amplitude sin(2 pi frequency t + phase) along x or y."""

    direction: Literal["x", "y"] = Field("x", description="x: the vibration direction; y: across it")
    amplitude: NonNegative = Field(description="[m]")
    frequency: Positive = Field(description="[Hz]")
    phase: Finite = Field(0.0, description="[rad]")


class RiserMotion(_Section):
    """Lateral riser motion: x_c = A sin(2 pi f t + phi0), y_c = 0 ("harmonic", paper eq. 29), or
    with the in-line component of vortex-induced vibration at twice the frequency,
    y_c = A_y sin(4 pi f t + phi_y), so that the axis traces a figure of eight ("figure_eight");
    either plus up to MAX_HARMONICS extra sinusoids (``harmonics``). Or from analysis data
    (docs/model.md §1.1): the axis offset read from a table ("tabulated"), or a sum of mode shapes
    along the riser times their time histories ("modal")."""

    kind: Literal["harmonic", "figure_eight", "tabulated", "modal"] = "harmonic"
    amplitude: NonNegative = Field(0.1, description="A_m [m]")
    frequency: Positive = Field(1.0, description="f [Hz]")
    phase: Finite = Field(0.0, description="phi0 [rad]")
    amplitude_y: NonNegative = Field(0.0, description="A_y [m] of the in-line motion at 2f (figure_eight)")
    phase_y: Finite = Field(0.0, description="phi_y [rad] of the in-line motion (figure_eight)")
    harmonics: list[Harmonic] = Field(
        default_factory=list,
        max_length=MAX_HARMONICS,
        description="extra sinusoids added to the axis motion (multi-frequency excitation), e.g. "
        "[{direction = 'x', amplitude = 0.02, frequency = 0.2, phase = 0.0}]",
    )
    file: str | None = Field(
        None,
        description="tabulated: CSV with columns t, x[, y] (SI) or NetCDF with x[, y] over dimension "
        "time; modal: the modes' time histories, columns t, then per mode <name> or <name>_x, <name>_y "
        "(a relative path is taken from the case file's folder)",
    )
    shapes: str | None = Field(
        None,
        description="modal: mode shapes, CSV with columns z, then one per mode <name> (or NetCDF over "
        "dimension elevation) [m, -]",
    )
    periodic: bool = Field(
        False,
        description="tabulated/modal: the record repeats with its own length as the period (its last "
        "row equals its first); else it must cover the run",
    )

    def record(self):
        """The checked, packed table of a tabulated or modal motion (``orelift.motion_table``)."""
        from orelift.motion_table import modal_record, tabulated_record

        if self.kind == "tabulated":
            return tabulated_record(self.file, self.periodic)
        return modal_record(self.shapes, self.file, self.periodic)

    @property
    def from_data(self) -> bool:
        return self.kind in ("tabulated", "modal")


class Riser(_Section):
    """Rigid straight pipe with an axial flow profile that translates with the pipe."""

    diameter: Positive = Field(0.1, description="inner diameter D [m]")
    axial_velocity: NonNegative = Field(
        1.0, description="axial flow velocity on the axis U [m/s] (0: still fluid, the particle settles)"
    )
    profile: Literal["power_law", "poiseuille"] = Field(
        "power_law", description="axial profile: U(1-r/R)^(1/n) (eq. 29) or U(1-r^2/R^2)"
    )
    profile_exponent: Annotated[float, Field(ge=1.0, allow_inf_nan=False)] = Field(
        6.0, description="n of the power law [-]"
    )
    axis_smoothing: Annotated[float, Field(gt=0.0, lt=0.5, allow_inf_nan=False)] = Field(
        0.01,
        description="radius, as a fraction of R, inside which the power-law cusp on the axis is "
        "replaced by a C2 even polynomial in r [-]",
    )
    roughness: NonNegative = Field(
        4.5e-5,
        description="wall roughness e [m] (commercial steel): the friction factor behind the pipe's "
        "turbulence (forces.turbulent_dispersion = 'pipe')",
    )
    youngs_modulus: Positive = Field(200.0e9, description="E_w [Pa]")
    poisson_ratio: Poisson = Field(0.3, description="nu_w [-]")
    length: Positive = Field(
        1000.0,
        description="riser length [m] a two-way coupled section's pump head, power and energy per "
        "tonne are reported for (flow.control)",
    )
    motion: RiserMotion = Field(default_factory=RiserMotion)


class Particle(_Section):
    """The ore sphere."""

    diameter: Positive = Field(0.015, description="d [m]")
    density: Positive = Field(2000.0, description="rho_p [kg/m^3]")
    youngs_modulus: Positive = Field(60.0e9, description="E_p [Pa]")
    poisson_ratio: Poisson = Field(0.26, description="nu_p [-]")


class Release(_Section):
    """Initial state: offset (x, y) from the riser axis, velocity relative to the local fluid
    (zero by default: released at rest relative to the fluid)."""

    x: Finite = Field(0.0, description="offset from the axis in x at t = 0 [m]")
    y: Finite = Field(0.0, description="offset from the axis in y at t = 0 [m]")
    z: Finite = Field(0.0, description="height at t = 0 (above the wall in the plane_wall domain) [m]")
    vx: Finite = Field(0.0, description="x velocity relative to the local fluid at t = 0 [m/s]")
    vy: Finite = Field(0.0, description="y velocity relative to the local fluid at t = 0 [m/s]")
    vz: Finite = Field(0.0, description="z velocity relative to the local fluid at t = 0 [m/s]")
    omega_x: Finite = Field(
        0.0, description="particle angular velocity about x at t = 0 (forces.rotation) [rad/s]"
    )
    omega_y: Finite = Field(
        0.0, description="particle angular velocity about y at t = 0 (forces.rotation) [rad/s]"
    )
    omega_z: Finite = Field(
        0.0, description="particle angular velocity about z at t = 0 (forces.rotation) [rad/s]"
    )
    slip_history: Literal["impulsive", "steady"] = Field(
        "impulsive",
        description="history force of the initial slip: 'impulsive' (the slip starts at t = 0: the "
        "w(0)/sqrt(t) term, docs/model.md §2.2) or 'steady' (the slip was constant before t = 0, e.g. a "
        "particle released at its terminal velocity: no such term)",
    )


class Contact(_Section):
    """Hertzian soft-sphere spring-dashpot wall contact, eqs (12)-(27)."""

    enabled: bool = True
    restitution: Restitution = Field(0.76, description="normal restitution e_n of a dry impact [-]")
    tangential_restitution: Restitution = Field(0.7, description="tangential restitution e_t [-]")
    friction: NonNegative = Field(0.2, description="Coulomb friction coefficient mu_c [-]")
    normal_force: Literal["clipped", "attractive"] = Field(
        "clipped",
        description="'clipped': F_n >= 0, damping calibrated so the rebound equals e_n; "
        "'attractive': F_n may pull, damping from the closed form sqrt(5)|ln e|/sqrt(ln^2 e+pi^2)",
    )
    restitution_model: Literal["dry", "wet_legendre2005", "wet_lubrication"] = Field(
        "dry",
        description="'dry': restitution as given; at each impact, with St = rho_p d v_impact/(9 mu_f): "
        "'wet_legendre2005': e_wet = e_n exp(-35/St) (Legendre et al. 2005); 'wet_lubrication': "
        "e_wet = e_n (1 - St_c/St), St_c from the film's momentum loss between h = d/2 and the roughness",
    )
    roughness: Positive = Field(
        1e-6,
        description="surface roughness h_r where the lubrication film gives way to solid contact [m] "
        "('wet_lubrication' only)",
    )
    rolling_friction: NonNegative = Field(
        0.0,
        description="rolling resistance coefficient mu_r: a torque mu_r (d/2) F_n against the rolling "
        "spin (forces.rotation only) [-]",
    )
    damping_mass: Literal["particle", "effective"] = Field(
        "particle",
        description="mass M_eq in the dashpot (19): the particle mass (paper) or the "
        "added-mass-augmented mass that divides the contact force in (2)",
    )


class Forces(_Section):
    """Which terms of the equation of motion (1) act, and which laws they use."""

    drag: bool = True
    drag_law: Literal["paper", "clift_gauvin", "stokes"] = Field(
        "paper",
        description="'paper': eqs (3)-(6) with 0.42 K_F1 filling 100 <= Re_p <= 1e5; "
        "'clift_gauvin': smooth Clift-Gauvin curve times K_F1; 'stokes': 24/Re_p, no wall factor",
    )
    lift: bool = True
    added_mass: bool = True
    added_mass_derivative: Literal["material", "path"] = Field(
        "material", description="fluid acceleration in F_AM: Du/Dt (default) or du/dt along the path"
    )
    pressure_gradient: bool = True
    history: bool = Field(False, description="Basset history force (off for the riser studies, as the paper)")
    history_coefficient: Literal["basset", "michaelides_roig"] = Field(
        "basset",
        description="C_H: 6 (classic Basset) or the correlation (11) with St the acceleration number",
    )
    history_kernel: Literal["basset", "mei_adrian"] = Field(
        "basset",
        description="'basset': 1/sqrt(t - tau); 'mei_adrian': the finite-Re kernel of Mei & Adrian (1992), "
        "Basset at short times and (t - tau)^-2 beyond about 0.01 d^2/nu (needs history_coefficient 'basset')",
    )
    gravity: bool = Field(True, description="gravity and buoyancy (rho_p - rho_f) V g")
    rotation: bool = Field(
        False,
        description="integrate the particle's spin: contact torque, fluid torque, rolling resistance and "
        "the spin lift (off: the paper's model, no rotation)",
    )
    spin_lift: bool = Field(True, description="rotation-induced (Magnus) lift (forces.rotation only)")
    spin_lift_law: Literal["loth2008", "oesterle1998"] = Field(
        "loth2008",
        description="its coefficient: Loth (2008), linear in the spin ratio at every Re_p; or "
        "Oesterlé & Bui Dinh (1998), fitted for spin ratios d|Omega|/(2|w|) of 1-6 at Re_p < 140",
    )
    turbulent_dispersion: Literal["off", "pipe", "homogeneous"] = Field(
        "off",
        description="the fluid velocity fluctuation the particle sees, a continuous random walk "
        "(docs/model.md §2.3): 'off' (the paper's time-mean flow), 'pipe' (the riser's own turbulence "
        "from its friction velocity), 'homogeneous' (turbulence_intensity and turbulence_time_scale)",
    )
    turbulence_intensity: Positive = Field(
        0.05, description="r.m.s. fluctuation of each component, 'homogeneous' only [m/s]"
    )
    turbulence_time_scale: Positive = Field(
        0.1, description="Lagrangian integral time scale T_L, 'homogeneous' only [s]"
    )
    dispersion_seed: Annotated[int, Field(ge=0)] = Field(
        0, description="seed of the random walk (each swarm particle draws its own stream from it) [-]"
    )
    dispersion_step: Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False)] = Field(
        0.5,
        description="the fluctuation is redrawn after this fraction of the particle's response time "
        "(at most T_L) where the particle filters the eddies, and a twentieth of it of their time "
        "scale where it follows them; smaller keeps more of a heavy particle's turbulent velocity "
        "variance (85 % at 0.5, 97 % at 0.1) [-]",
    )


class Solver(_Section):
    """Time integration: adaptive Dormand-Prince 5(4) with located contact events."""

    mode: Literal["adaptive", "paper"] = Field(
        "adaptive",
        description="'adaptive': error control, exact contact start, contact steps from the Hertz "
        "time; 'paper': max step paper_max_step, fixed paper_contact_step near the wall",
    )
    rtol: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 1e-8
    atol: Positive = Field(1e-10, description="absolute tolerance on m, m/s [-]")
    max_step: Positive = Field(0.05, description="largest free-flight step [s]")
    contact_steps: Annotated[int, Field(ge=10)] | None = Field(
        None,
        description="steps per Hertz contact time t_c in an impact [-] (default: 100 for one particle, "
        "30 in a swarm)",
    )
    paper_max_step: Positive = Field(1e-4, description="free-flight max step in 'paper' mode [s]")
    paper_contact_step: Positive = Field(1e-7, description="fixed contact step in 'paper' mode [s]")
    paper_contact_margin: NonNegative = Field(
        1e-3, description="fine stepping starts at h > (D-d)/2 - eps d in 'paper' mode: eps [-]"
    )
    max_steps: Annotated[int, Field(ge=1)] = Field(50_000_000, description="step budget [-]")
    contact_fluid_forces: Literal["every_stage", "held"] = Field(
        "every_stage",
        description="in a contact step: the fluid forces at every Runge-Kutta stage, or held "
        "at their value at the step start through its stages (refreshed every step; not with "
        "forces.rotation or forces.added_mass_derivative = 'path')",
    )
    impact_step: Literal["dormand_prince", "verlet"] | None = Field(
        None,
        description="a step through an impact (the first 4 Hertz times of a contact, at t_c/N): "
        "Dormand-Prince 5(4), or the multirate velocity-Verlet step, one contact-force evaluation a "
        "step with the fluid forces held and refreshed every 10th (compiled backend; not with "
        "forces.rotation, forces.added_mass_derivative = 'path' or solver.mode = 'paper'). Default: "
        "Dormand-Prince for one particle; in a swarm the multirate step, where it applies",
    )
    max_overlap: Annotated[float, Field(gt=0, lt=1)] = Field(
        0.05, description="overlap beyond this fraction of d stops the case (wall_penetration) [-]"
    )


class Wear(_Section):
    """Load and wear on the riser wall from the contacts (docs/model.md §6.2): the solids flow it
    scales with and the erosion model with its constants (steel wall)."""

    solids_flow: Positive = Field(
        1.0,
        description="solids mass flow through the riser, every particle moving as the simulated "
        "one [t/h] (1 t/h: about 7 % solids by volume in the paper's reference case)",
    )
    model: Literal["dnv2015", "oka2005", "finnie1960"] = Field(
        "dnv2015",
        description="erosion model: DNV-RP-O501 (2015) E = K U^n F(alpha); Oka et al. (2005) "
        "E90 g(alpha) from the wall hardness; Finnie (1960) micro-cutting from the wall's flow stress",
    )
    wall_density: Positive = Field(7800.0, description="density of the riser wall (steel) [kg/m3]")
    erosion_constant: Positive = Field(2.0e-9, description="dnv2015: K of E = K U^n F(alpha) [(m/s)^-n]")
    velocity_exponent: Positive = Field(2.6, description="dnv2015: n of E = K U^n F(alpha) [-]")
    wall_hardness: Positive = Field(1.8, description="oka2005: Vickers hardness of the wall Hv [GPa]")
    flow_stress: Positive = Field(2.6e9, description="finnie1960: plastic flow stress of the wall p [Pa]")
    sectors: Annotated[int, Field(ge=4)] = Field(36, description="circumference sectors of the wear map [-]")


AVERAGING_PERIODS = 20  # the paper's metric window, in periods
CONTACT_STEPS = 100  # steps per Hertz time in an impact, one particle
SWARM_CONTACT_STEPS = 30  # and in a swarm


class Run(_Section):
    """Length of the run, output sampling and the metric window."""

    periods: Annotated[float, Field(gt=0, allow_inf_nan=False)] = Field(
        40.0, description="simulated time in riser periods [-]"
    )
    averaging_periods: Annotated[int, Field(ge=1)] | None = Field(
        None,
        description=f"metrics over this many final periods [-] (default: {AVERAGING_PERIODS}, or half of a shorter run)",
    )
    samples_per_period: Annotated[int, Field(ge=16)] = 500
    duration: Positive | None = Field(
        None, description="simulated time, overriding run.periods (plane_wall domain) [s]"
    )
    output_step: Positive | None = Field(
        None, description="output sampling interval, overriding run.samples_per_period [s]"
    )
    window: Positive | None = Field(
        None,
        description="metric period [s]: the metrics, periods and phases are taken over windows of this "
        "length instead of the motion's period (for motion that is not periodic)",
    )
    settle_tolerance: Positive = Field(
        2e-3,
        description="periodic-state check: largest allowed drift of the per-period metrics "
        "(normalised by D or U) across the averaging window [-]",
    )


class Distribution(_Section):
    """A property of the swarm's particles: the case's particle value for all (``fixed``), or
    drawn from a distribution, truncated to the values that fit (docs/model.md §7)."""

    distribution: Literal["fixed", "uniform", "normal", "lognormal", "list"] = Field(
        "fixed",
        description="'fixed': the particle section's value; 'uniform' on [low, high]; 'normal' "
        "(mean: the particle's value, std); 'lognormal' (median: the particle's value, sigma of its log); "
        "'list': the values given, repeated in turn",
    )
    low: Positive | None = Field(None, description="'uniform': lower bound")
    high: Positive | None = Field(None, description="'uniform': upper bound")
    std: Positive | None = Field(None, description="'normal': standard deviation")
    sigma: Positive | None = Field(None, description="'lognormal': standard deviation of the natural log [-]")
    values: list[Positive] = Field(default_factory=list, description="'list': the values")

    @property
    def bounds(self) -> tuple[float, float]:
        """'uniform': (low, high), both of which validation requires."""
        if self.low is None or self.high is None:
            raise ValueError(f"low and high are required for distribution = '{self.distribution}'")
        return self.low, self.high

    @model_validator(mode="after")
    def _parameters(self) -> Distribution:
        needed = {"uniform": ("low", "high"), "normal": ("std",), "lognormal": ("sigma",)}.get(
            self.distribution, ()
        )
        for key in needed:
            if getattr(self, key) is None:
                raise ValueError(f"{key} is required for distribution = '{self.distribution}'")
        if self.distribution == "uniform":
            low, high = self.bounds
            if not low < high:
                raise ValueError(f"low = {low:g} must be below high = {high:g}")
        if self.distribution == "list" and not self.values:
            raise ValueError("values must list at least one value for distribution = 'list'")
        return self


class Swarm(_Section):
    """Many particles in a periodic section of the riser (docs/model.md §7): their number, sizes,
    densities, the suspension's effect on the fluid forces, and the macro step."""

    count: Annotated[int, Field(ge=1)] | None = Field(
        None,
        description="number of particles (default 1, the single-particle case; or from swarm.concentration)",
    )
    concentration: Annotated[float, Field(gt=0, le=0.35, allow_inf_nan=False)] | None = Field(
        None,
        description="solids volume fraction of the section, giving the count [-] (random placement "
        "jams near 0.38: at most 0.35)",
    )
    length: Positive = Field(1.0, description="length L of the section, periodic in z [m]")
    seed: Annotated[int, Field(ge=0)] = Field(0, description="seed of the sizes, densities and positions")
    size: Distribution = Field(default_factory=Distribution, description="particle diameters [m]")
    density: Distribution = Field(default_factory=Distribution, description="particle densities [kg/m^3]")
    voidage_drag: Literal["none", "di_felice1994", "richardson_zaki1954"] = Field(
        "di_felice1994",
        description="drag correction for the local solids fraction (none: isolated particles)",
    )
    buoyancy: Literal["mixture", "fluid"] = Field(
        "mixture",
        description="hydrostatic gradient buoying the particles: the local mixture's (a fluid momentum "
        "balance, consistent with the suspension drag) or the pure fluid's",
    )
    fraction_slab: Positive | None = Field(
        None,
        description="length of the axial slabs the local solids fraction is averaged over [m] (default: "
        "the larger of 2 D and 8 d_max)",
    )
    macro_step: Positive | None = Field(
        None, description="largest macro step [s] (default: 1/50 of the metric period)"
    )
    skin: Annotated[float, Field(gt=0, le=0.5, allow_inf_nan=False)] = Field(
        0.4,
        description="largest neighbour skin as a fraction of the smallest diameter; it bounds the macro step [-]",
    )
    max_group: Annotated[int, Field(ge=2)] = Field(
        32,
        description="the macro step is shortened while a group of particles that may touch within it is larger "
        "(down to 1/64 of swarm.macro_step) [-]",
    )
    samples_per_period: Annotated[int, Field(ge=8)] = Field(
        40, description="trajectory samples per period stored for a swarm [-]"
    )


class Flow(_Section):
    """What drives the fluid of a swarm section (docs/model.md §7.4): the prescribed profile, or
    a prescribed flux with the velocity and the pressure gradient from the fluid's continuity and
    momentum (the two-way coupled section)."""

    control: Literal["velocity", "flux", "fluid_flux"] = Field(
        "velocity",
        description="'velocity': the profile of riser.axial_velocity, whatever the solids do; 'flux': the "
        "mixture's superficial velocity j_m is prescribed (a pump); 'fluid_flux': the fluid's own j_f "
        "(a fluidised bed). In both flux modes the fluid's mean velocity follows from continuity and "
        "the pressure gradient from its momentum",
    )
    flux: NonNegative | None = Field(
        None, description="the prescribed superficial velocity j_m or j_f [m/s] (a constant)"
    )
    flux_file: str | None = Field(
        None,
        description="CSV table of the prescribed superficial velocity in time, columns t [s] and flux "
        "[m/s] ('#' comment lines), linear between rows, covering the run: a pump start, stop or surge "
        "(a relative path is taken from the case file's folder)",
    )

    def table(self, duration: float = 0.0) -> Any:
        """(2, m) array: the times and the superficial velocities of the schedule (a file read
        and checked by ``orelift.riser.schedule.read_schedule``, covering 0 to ``duration``)."""
        import numpy as np

        from orelift.riser.schedule import read_schedule

        if self.flux_file is None:
            return np.array([[0.0, 1.0], [self.flux, self.flux]], dtype=float)
        return np.array(read_schedule(self.flux_file, "flux", "m/s", duration))


class Case(_Section):
    """One complete simulation case."""

    domain: Literal["riser", "plane_wall", "unbounded"] = Field(
        "riser",
        description="'riser': the vibrating pipe of the paper; 'plane_wall': a horizontal wall at "
        "z = 0 under the particle in quiescent fluid (impact benchmarks, Gondret experiment; its "
        "material is riser.youngs_modulus and riser.poisson_ratio); 'unbounded': no wall, uniform "
        "fluid velocity u(t) = (riser velocity of riser.motion, 0, riser.axial_velocity)",
    )
    fluid: Fluid = Field(default_factory=Fluid)
    riser: Riser = Field(default_factory=Riser)
    particle: Particle = Field(default_factory=Particle)
    release: Release = Field(default_factory=Release)
    contact: Contact = Field(default_factory=Contact)
    forces: Forces = Field(default_factory=Forces)
    solver: Solver = Field(default_factory=Solver)
    run: Run = Field(default_factory=Run)
    wear: Wear = Field(default_factory=Wear)
    swarm: Swarm = Field(default_factory=Swarm)
    flow: Flow = Field(default_factory=Flow)

    @model_validator(mode="after")
    def _geometry(self) -> Case:
        d, D = self.particle.diameter, self.riser.diameter
        motion = self.riser.motion
        if motion.kind == "harmonic" and motion.amplitude_y != 0.0:
            raise ValueError(
                f"riser.motion.amplitude_y = {motion.amplitude_y:g} m needs riser.motion.kind = 'figure_eight' "
                "(the harmonic motion has y_c = 0)"
            )
        self._motion_data()
        if self.run.averaging_periods is None:
            whole = math.floor(self.duration / self.period * (1 + 1e-12))  # 20, or half a shorter run
            self.run.averaging_periods = (
                AVERAGING_PERIODS if whole >= AVERAGING_PERIODS else max(1, whole // 2)
            )
        if self.solver.contact_fluid_forces == "held" and (
            self.forces.rotation or self.forces.added_mass_derivative == "path"
        ):
            raise ValueError(
                "solver.contact_fluid_forces = 'held' cannot be combined with forces.rotation = true or "
                "forces.added_mass_derivative = 'path' (their contact terms need the fluid at every stage)"
            )
        if self.solver.impact_step == "verlet" and (
            self.forces.rotation or self.forces.added_mass_derivative == "path" or self.solver.mode == "paper"
        ):
            raise ValueError(
                "solver.impact_step = 'verlet' cannot be combined with forces.rotation = true, "
                "forces.added_mass_derivative = 'path' or solver.mode = 'paper' (the step holds the fluid "
                "forces, and the paper's mode steps contacts at its fixed step)"
            )
        if self.forces.history_kernel == "mei_adrian" and self.forces.history_coefficient != "basset":
            raise ValueError(
                f"forces.history_coefficient = '{self.forces.history_coefficient}' cannot be combined with "
                "forces.history_kernel = 'mei_adrian' (its kernel replaces the coefficient: use 'basset', C_H = 6)"
            )
        self._dispersion_rules()
        if self.contact.roughness >= d / 2:
            raise ValueError(
                f"contact.roughness = {self.contact.roughness:g} m must be smaller than the particle radius "
                f"d/2 = {d / 2:g} m (the lubrication film spans h_r < h < d/2)"
            )
        self._swarm_rules()
        self._flow_rules()
        if self.domain == "unbounded":
            return self
        if self.domain == "riser" and d >= D:
            raise ValueError(
                f"particle.diameter = {d:g} m must be smaller than riser.diameter = {D:g} m (d < D)"
            )
        if self.domain == "plane_wall":
            if self.release.z < d / 2:
                raise ValueError(
                    f"release.z = {self.release.z:g} m must be at least d/2 = {d / 2:g} m above the wall"
                )
            return self
        r = math.hypot(self.release.x, self.release.y)
        if r > (D - d) / 2:
            raise ValueError(
                f"release offset |(x, y)| = {r:g} m must be at most (D - d)/2 = {(D - d) / 2:g} m"
            )
        if self.run.averaging_periods * self.period > self.duration * (1 + 1e-12):
            raise ValueError(
                f"run.averaging_periods = {self.run.averaging_periods} must not exceed the run length "
                f"of {self.duration / self.period:g} periods (run.periods or run.duration)"
            )
        return self

    @property
    def averaging_periods(self) -> int:
        """run.averaging_periods as validation resolved it (never None on a validated case)."""
        periods = self.run.averaging_periods
        if periods is None:
            raise ValueError("run.averaging_periods is unset: the case was not validated")
        return periods

    @property
    def impact_step(self) -> str:
        """``solver.impact_step``, or its default (docs/model.md §4): Dormand-Prince for one
        particle, the path checked against the exact solutions; in a swarm, whose contacts are
        most of its work, the multirate step, as a DEM code steps its contacts, unless
        forces.rotation or forces.added_mass_derivative = 'path' need the fluid at every stage."""
        if self.solver.impact_step is not None:
            return self.solver.impact_step
        multirate = self.is_swarm and not (
            self.forces.rotation or self.forces.added_mass_derivative == "path"
        )
        return "verlet" if multirate else "dormand_prince"

    @property
    def contact_steps(self) -> int:
        """``solver.contact_steps``, or its default: t_c/100 for one particle, t_c/30 in a swarm
        (every contact check passes at t_c/30 with either impact step: docs/verification.md §2)."""
        if self.solver.contact_steps is not None:
            return self.solver.contact_steps
        return SWARM_CONTACT_STEPS if self.is_swarm else CONTACT_STEPS

    @property
    def is_swarm(self) -> bool:
        """The swarm section asks for more than one particle."""
        sw = self.swarm
        return sw.concentration is not None or (sw.count or 1) > 1

    def _dispersion_rules(self) -> None:
        """The random walk needs a fluid velocity that is continuous in time for the history force,
        and the pipe's turbulence a turbulent flow in a pipe."""
        mode = self.forces.turbulent_dispersion
        if mode == "off":
            return
        rules = [
            (
                "forces.history",
                self.forces.history,
                "the history integral needs a fluid velocity continuous in time",
            ),
        ]
        if mode == "pipe":
            rules += [
                ("domain", self.domain != "riser", "the pipe's turbulence lives in the riser"),
                ("riser.profile", self.riser.profile == "poiseuille", "a laminar profile has no turbulence"),
                (
                    "riser.axial_velocity",
                    self.riser.axial_velocity == 0.0,
                    "still fluid has no pipe turbulence",
                ),
            ]
        for key, bad, why in rules:
            if bad:
                raise ValueError(
                    f"{key} = {_value(self, key)!r} cannot be used with forces.turbulent_dispersion = "
                    f"'{mode}' ({why})"
                )

    def _swarm_rules(self) -> None:
        """What a swarm needs: a riser, the adaptive contact stepping, one of count and
        concentration, a section long enough for the neighbour search's nearest image, and
        property ranges that fit the pipe."""
        sw = self.swarm
        if sw.count is not None and sw.concentration is not None:
            raise ValueError(
                f"swarm.count = {sw.count} and swarm.concentration = {sw.concentration:g}: give one of them"
            )
        if not self.is_swarm:
            return
        for key, bad, why in (
            ("domain", self.domain != "riser", "a swarm moves in the riser"),
            ("solver.mode", self.solver.mode != "adaptive", "a swarm's contacts are stepped adaptively"),
        ):
            if bad:
                raise ValueError(f"{key} = {_value(self, key)!r} cannot be used with a swarm ({why})")
        D = self.riser.diameter
        for name, dist in (("size", sw.size), ("density", sw.density)):
            hi = max(dist.values) if dist.distribution == "list" else dist.high
            if name == "size" and hi is not None and hi >= D:
                raise ValueError(
                    f"swarm.size: diameter {hi:g} m does not fit the pipe (d < riser.diameter = {D:g} m)"
                )
        d_max = swarm_size_bound(self)
        if sw.length < 3.0 * d_max:
            raise ValueError(
                f"swarm.length = {sw.length:g} m must be at least 3 d_max = {3 * d_max:g} m "
                "(the neighbour search's nearest periodic image)"
            )

    def _flow_rules(self) -> None:
        """A prescribed flux needs a swarm, gravity (the pressure gradient acts as the buoyancy),
        the mixture's pressure, a fluid velocity held between macro steps (no history force) and a
        schedule that covers the run."""
        fl = self.flow
        if fl.control == "velocity":
            for key in ("flux", "flux_file"):
                if getattr(fl, key) is not None:
                    raise ValueError(
                        f"flow.{key} is read only by flow.control = 'flux' or 'fluid_flux' "
                        "(flow.control = 'velocity' follows riser.axial_velocity)"
                    )
            return
        rules = [
            ("swarm.count", not self.is_swarm, "a single particle cannot set the mixture's pressure"),
            ("forces.gravity", not self.forces.gravity, "the pressure gradient acts through the buoyancy"),
            (
                "swarm.buoyancy",
                self.swarm.buoyancy != "mixture",
                "the pressure gradient is the fluid's momentum's",
            ),
            ("forces.history", self.forces.history, "the fluid velocity changes at every macro step"),
        ]
        for key, bad, why in rules:
            if bad:
                raise ValueError(
                    f"{key} = {_value(self, key)!r} cannot be used with flow.control = '{fl.control}' ({why})"
                )
        if (fl.flux is None) == (fl.flux_file is None):
            raise ValueError(f"flow.control = '{fl.control}' needs one of flow.flux and flow.flux_file")
        if fl.flux_file is not None:
            fl.table(self.duration)  # read and checked: columns, values, covering the run

    def _motion_data(self) -> None:
        """A tabulated or modal motion names its files and leaves the sinusoid keys at their defaults; its table is
        read and checked here, and a record that is not periodic must cover the run."""
        motion = self.riser.motion
        sinusoid = {"amplitude", "frequency", "phase", "amplitude_y", "phase_y", "harmonics"}
        if not motion.from_data:
            for key in ("file", "shapes"):
                if getattr(motion, key) is not None:
                    raise ValueError(
                        f"riser.motion.{key} is read only by the tabulated and modal kinds "
                        f"(riser.motion.kind = '{motion.kind}')"
                    )
            return
        given = sorted(
            k
            for k in sinusoid
            if getattr(motion, k) != RiserMotion.model_fields[k].get_default(call_default_factory=True)
        )
        if given:
            raise ValueError(
                f"riser.motion.{given[0]} does not apply to riser.motion.kind = '{motion.kind}' "
                "(the motion comes from its table)"
            )
        needed = ("file",) if motion.kind == "tabulated" else ("shapes", "file")
        for key in needed:
            if getattr(motion, key) is None:
                raise ValueError(f"riser.motion.{key} is required for riser.motion.kind = '{motion.kind}'")
        rec = motion.record()
        if not motion.periodic:
            t0, t1 = rec.t_range
            if t0 > 0.0 or t1 < self.duration * (1 - 1e-12):
                raise ValueError(
                    f"motion table '{motion.file}' covers t = {t0:g} to {t1:g} s but the run needs 0 to "
                    f"{self.duration:g} s (shorten run.periods or run.duration, or set riser.motion.periodic = true "
                    "for a record that repeats)"
                )

    # dimensionless groups of the paper
    @property
    def beta(self) -> float:
        """Density ratio rho_p / rho_f."""
        return self.particle.density / self.fluid.density

    @property
    def lam(self) -> float:
        """Diameter ratio d / D."""
        return self.particle.diameter / self.riser.diameter

    @property
    def f_star(self) -> float:
        """Reduced frequency f D / U (f the metric frequency, ``frequency``); NaN in still fluid
        (U = 0), where it is undefined."""
        U = self.riser.axial_velocity
        return self.frequency * self.riser.diameter / U if U > 0 else math.nan

    @property
    def a_star(self) -> float:
        """Reduced amplitude A_m / D (for a table: half its peak-to-peak offset)."""
        motion = self.riser.motion
        amplitude = motion.record().amplitude if motion.from_data else motion.amplitude
        return amplitude / self.riser.diameter

    @property
    def period(self) -> float:
        """The metric period [s]: run.window, else the motion's period: 1/f, a periodic table's
        length, or the period of the spectral peak of a table that is not periodic."""
        if self.run.window is not None:
            return self.run.window
        motion = self.riser.motion
        if not motion.from_data:
            return 1.0 / motion.frequency
        rec = motion.record()
        return rec.period if rec.period is not None else 1.0 / rec.dominant_frequency

    @property
    def period_source(self) -> str:
        """Where ``period`` comes from, for the results."""
        motion = self.riser.motion
        if self.run.window is not None:
            return "run.window"
        if not motion.from_data:
            return "riser.motion.frequency"
        return "the period of the table" if motion.periodic else "the spectral peak of the table"

    @property
    def frequency(self) -> float:
        """The metric frequency 1 / ``period`` [Hz]."""
        return 1.0 / self.period

    @property
    def phase0(self) -> float:
        """Phase of the motion at t = 0 [rad] (phi0; zero for a table)."""
        return 0.0 if self.riser.motion.from_data else self.riser.motion.phase

    @property
    def duration(self) -> float:
        """Simulated time [s]: run.duration, else run.periods riser periods."""
        return self.run.duration if self.run.duration is not None else self.run.periods * self.period

    @property
    def window_start(self) -> float:
        """Start of the metric window [s]: run.averaging_periods periods before the end (less a
        rounding margin, so that a sample at the start belongs to the window)."""
        return self.duration - self.averaging_periods * self.period * (1 + 1e-12)


def swarm_size_bound(case: Case) -> float:
    """The largest diameter the swarm may hold: the list's or uniform's top, else (normal and
    log-normal draws are truncated there) just below the pipe's diameter."""
    dist = case.swarm.size
    if dist.distribution == "fixed":
        return case.particle.diameter
    if dist.distribution == "list":
        return max(dist.values)
    if dist.distribution == "uniform":
        return dist.bounds[1]
    return min(0.999 * case.riser.diameter, case.swarm.length / 3.0)


def _value(case: Case, key: str):
    obj = case
    for part in key.split("."):
        obj = getattr(obj, part)
    return obj


# ---------------------------------------------------------------------------------------------
# errors, TOML and --set


def dotted_keys(model: type[BaseModel], prefix: str = "") -> list[str]:
    """Every settable dotted key of a pydantic model of nested sections."""
    keys = []
    for name, field in model.model_fields.items():
        ann = field.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            keys.extend(dotted_keys(ann, prefix + name + "."))
        else:
            keys.append(prefix + name)
    return keys


@functools.cache
def config_keys() -> tuple[str, ...]:
    """Every settable dotted key, e.g. ``riser.motion.frequency`` (the schema is fixed: walked once)."""
    return tuple(dotted_keys(Case))


def _description(loc: tuple) -> str:
    """The schema description (with units) of the field at ``loc``, if there is one (list items,
    such as ``riser.motion.harmonics.0.frequency``, are looked up in the item model)."""
    model: Any = Case
    field = None
    for part in loc:
        if isinstance(part, int):
            model = next(iter(typing.get_args(model)), None)
            continue
        fields = getattr(model, "model_fields", {})
        if part not in fields:
            return ""
        field = fields[part]
        model = field.annotation
    return field.description or "" if field else ""


def unknown_key(key: str, known) -> str:
    """'unknown key ...' with the closest known key as a did-you-mean hint."""
    close = difflib.get_close_matches(key, sorted(known), n=1, cutoff=0.6)
    return f"unknown key '{key}'" + (f"; did you mean '{close[0]}'?" if close else "")


def _format_error(exc: ValidationError) -> str:
    lines = []
    for err in exc.errors():
        key = ".".join(str(p) for p in err["loc"])
        if err["type"] == "extra_forbidden":
            lines.append(unknown_key(key, config_keys()))
        elif not key:
            lines.append(err["msg"].removeprefix("Value error, "))
        elif err["type"] == "missing":
            desc = _description(err["loc"])
            lines.append(f"{key} is required" + (f" ({desc})" if desc else ""))
        else:
            desc = _description(err["loc"])
            lines.append(f"{key} = {err['input']!r}: {err['msg']}" + (f" ({desc})" if desc else ""))
    return "invalid configuration: " + "; ".join(lines)


def make_case(data: dict[str, Any] | None = None) -> Case:
    """Validate a nested dict into a ``Case``, raising ``ConfigError`` on bad input."""
    try:
        return Case.model_validate(data or {})
    except ValidationError as exc:
        raise ConfigError(_format_error(exc)) from None


def parse_value(text: str) -> Any:
    """A ``--set`` value: a TOML literal (number, bool, string, array) or else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(data: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    """Set dotted keys in a nested dict (copying it); a key must exist in the schema."""
    known = set(config_keys())
    out = _deepcopy(data)
    for key, value in overrides.items():
        if key not in known:
            raise ConfigError(unknown_key(key, known))
        node = out
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return out


def _deepcopy(d: dict[str, Any]) -> dict[str, Any]:
    return {k: _deepcopy(v) if isinstance(v, dict) else v for k, v in d.items()}


def parse_sets(items: list[str]) -> dict[str, Any]:
    """``["a.b=1", ...]`` -> ``{"a.b": 1}``; a missing '=' is an error naming the item."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set '{item}': expected KEY=VALUE, e.g. riser.motion.frequency=1.5")
        out[key.strip()] = parse_value(value.strip())
    return out


def load_case(path: str | Path | None = None, overrides: dict[str, Any] | None = None) -> Case:
    """Read a TOML case file (or the defaults when ``path`` is None) and apply dotted overrides."""
    data: dict[str, Any] = {}
    if path is not None:
        p = Path(path)
        try:
            data = tomllib.loads(p.read_text())
        except FileNotFoundError:
            raise ConfigError(f"config file '{p}' does not exist") from None
        except IsADirectoryError:
            raise ConfigError(f"config file '{p}' is a folder; name a TOML file") from None
        except UnicodeDecodeError:
            raise ConfigError(f"config file '{p}' is not a text (TOML) file") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"config file '{p}' is not valid TOML: {exc}") from None
        motion = data.get("riser", {}).get("motion", {})
        for key in MOTION_FILE_KEYS:
            if isinstance(motion.get(key), str):
                motion[key] = relative_to(motion[key], p.parent)
        flow = data.get("flow", {})
        if isinstance(flow.get("flux_file"), str):
            flow["flux_file"] = relative_to(flow["flux_file"], p.parent)
    return make_case(apply_overrides(data, overrides or {}))


MOTION_FILE_KEYS = ("file", "shapes")  # riser.motion keys naming a file


def relative_to(name: str, folder: Path) -> str:
    """A file named in a case or spec file: a relative name is taken from that file's folder."""
    return name if Path(name).is_absolute() else str(folder / name)


def to_toml(case: Case) -> str:
    """The full case as TOML (every key, defaults included)."""
    return tomli_w.dumps(case.model_dump(mode="json", exclude_none=True))  # TOML has no null


def from_toml(text: str) -> Case:
    try:
        return make_case(tomllib.loads(text))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"not valid TOML: {exc}") from None
