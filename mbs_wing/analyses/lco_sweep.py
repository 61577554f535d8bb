"""Analysis 'lco_sweep': nonlinear time responses along a speed sweep up and then down at one root
angle, each speed started from the previous speed's final motion, to find where a limit cycle
exists, its amplitude and frequency, and whether its onset / offset depend on the sweep direction
(hysteresis), against the linear onset / offset of the hump mode about the static states.

At each speed: the nonlinear static aeroelastic state (root pitched, the case's gravity), the
unsteady aerodynamic states enabled, the coupled linearisation about it (the hump mode's
eigenvalue there and the seed's shape). One coupling is integrated through all speeds: at each
new speed its airspeed is switched and it goes on from the previous speed's final state
(coordinates, velocities, accelerations, aerodynamic states), as in a tunnel where the speed is
stepped with the wing in motion; where the carried oscillation is smaller than the seed (and at
the first speed) a small perturbation along the hump mode is added (the tunnel's disturbances).
Exudyn integrates the beam with the aerodynamic states (physics.dynamic.simulate); the motion is
measured about each speed's static state."""
from dataclasses import replace

import numpy as np

from ..errors import InputError, SolverError
from ..physics.aeroelastic import linearise_coupled, static_aeroelastic
from ..physics.dynamic import DynamicSettings, simulate
from ..physics.lattice_tracking import rebuild_count, time_domain_geometry
from ..physics.response import perturbed_state, wing_outputs
from ..physics.stability import sweep
from ..physics.static import StaticSettings
from ..progress import QUIET
from ..schema import REQUIRED, Field, Table
from .aero_fields import ROOT_ANGLE_FORMER, check_vlm_sizes, root_angle_field
from .base import AnalysisOutput, AnalysisType, FigureData, check_mode_count, check_speed_range, check_time_steps, speed_range
from .base import LIST, MODEL, OPEN, VALUE
from .flutter_vs_aoa import hump

MEASURED = Table("A published limit-cycle amplitude at one speed (drawn beside the sweep).", (
    Field("speed", "number", REQUIRED, "m/s", "airspeed", gt=0),
    Field("lco_amplitude_percent_span", "number", REQUIRED, "%", "half the peak-to-peak tip deflection, % of the "
          "span", ge=0),
    Field("label", "string", "published", description="series label (figure)"),
    Field("source", "string", "", description="where the number comes from"),
))

SCHEMA = Table("Nonlinear time responses along a speed sweep up and then down at one root angle: one coupled "
               "model integrated through the speeds, its airspeed switched at each and its motion carried on: "
               "limit-cycle amplitude, frequency and growth per speed, onset / offset per sweep direction "
               "(hysteresis), beside the linear onset / offset of the hump mode.", (
    Field("models", "strings", ["vlm"], description="aerodynamic models", choices=("strip", "vlm"), unique=True),
    root_angle_field(many=False),
    Field("speeds", "numbers", REQUIRED, "m/s", "ascending airspeeds: swept up through all of them, then down "
          "from the last to the first", gt=0, unique=True),
    Field("t_per_speed", "number", 3.0, "s", "simulated time at each speed", gt=0),
    Field("step_size", "number", 1e-3, "s", "time step", gt=0),
    Field("seed_amplitude", "number", 5e-4, "m", "largest structural coordinate of the perturbation along the "
          "hump mode", gt=0),
    Field("reseed", "bool", True, description="add the perturbation at every speed whose carried oscillation "
          "(largest coordinate rate / hump angular frequency) is smaller than it (a disturbed tunnel flow); false: "
          "at the first speed only"),
    Field("measure_cycles", "integer", 4, description="the amplitude is half the peak-to-peak tip deflection over "
          "the last measure_cycles periods of the linear hump frequency; the growth compares it with the "
          "measure_cycles periods before", ge=1),
    Field("settle_tolerance", "number", 0.03, "-", "relative amplitude change between the last two windows below "
          "which the response counts as settled", gt=0),
    Field("lco_min_amplitude_percent", "number", 0.05, "%", "a settled or growing oscillation above this "
          "amplitude (% of the span) counts as a limit cycle", gt=0),
    Field("n_modes", "integer", 5, description="structural modes tracked by the linear sweep", ge=1),
    Field("linear_speed_range", "numbers", None, "m/s", "[first, last, step] of the linear sweep about the static "
          "states that finds the hump mode (the first to go unstable; without an onset in this range, the least "
          "stable tracked mode, with a warning) and its onset / offset (default: the range of `speeds` in 1 m/s "
          "steps)", gt=0),
    Field("static_steps", "integer", 4, description="load steps of each static aeroelastic solve", ge=1),
    Field("spectral_radius", "number", 0.8, "-", "generalised-alpha rho_infinity: 1 is the trapezoidal rule, "
          "without numerical damping, whose energy drift in the large rotations of a limit cycle made Newton "
          "diverge within 1-1.5 s past 44 m/s (Pazy VLM); 0.8 damps what the step cannot resolve and changes the "
          "decay rate of a 36 Hz mode at 1 ms by 0.1 % (tests/test_lco_sweep.py)", ge=0, le=1),
    Field("jacobian_every_step", "bool", False, description="refresh Newton's Jacobian at every time step (Pazy "
          "VLM: 5.6 times the cost)"),
    Field("relative_tolerance", "number", 1e-6, "-", "Newton tolerance of the time integration", gt=0),
    Field("vlm_wake_length_chords", "number", None, "chords", "VLM wake length for this analysis (default: "
          "[aero.vlm])", gt=0),
    Field("vlm_spanwise_subdivisions", "integer", None, description="VLM spanwise panels per element for this "
          "analysis (default: [aero.vlm])", ge=1),
    Field("measured", "array", [], description="[[analyses.<name>.measured]] published amplitudes (figure)",
          table=MEASURED),
), renamed=ROOT_ANGLE_FORMER)


def window_amplitudes(t, y, period, n_cycles):
    """Half peak-to-peak of y over the last n_cycles periods (a_last) and over the n_cycles
    periods before (a_prev), the mean over the last window, and the frequency (Hz) from the
    upward mean crossings in the last two windows (None with fewer than two)."""
    T = n_cycles * period
    last = t >= t[-1] - T
    prev = (t >= t[-1] - 2 * T) & ~last
    a_last, a_prev = 0.5 * float(np.ptp(y[last])), 0.5 * float(np.ptp(y[prev]))
    both = last | prev
    ts, ys = t[both], y[both] - y[last].mean()
    up = np.nonzero((ys[:-1] < 0) & (ys[1:] >= 0))[0]
    crossings = ts[up] - ys[up] * (ts[up + 1] - ts[up]) / (ys[up + 1] - ys[up])
    freq = (crossings.size - 1) / (crossings[-1] - crossings[0]) if crossings.size >= 2 else None
    return a_last, a_prev, float(y[last].mean()), freq, T


def _fit(t, y, duration):
    """(sigma 1/s, frequency Hz) of one damped sinusoid fitted to the last `duration` of y
    (physics.response.fit_damped_sinusoid), or (None, None) when the fit fails."""
    from ..physics.response import fit_damped_sinusoid
    m = t >= t[-1] - duration
    try:
        f = fit_damped_sinusoid(t[m], y[m])
    except (RuntimeError, ValueError, InputError):
        return None, None
    return float(f.sigma), float(f.omega / (2 * np.pi))


def classify(a_last, a_prev, window, settle_tolerance, lco_min, linear_rate):
    """(trend 'settled' | 'growing' | 'decaying', envelope rate 1/s, limit cycle?) of a response
    whose amplitude went from a_prev to a_last over one window (s). A limit cycle: at least lco_min
    and not decaying, or still decaying where the static state is linearly unstable (linear_rate,
    Re lambda of the hump, > 0: the motion cannot die out there, it is settling from above)."""
    ratio = a_last / a_prev if a_prev > 0 else np.inf
    rate = float(np.log(ratio) / window) if 0 < ratio < np.inf else None
    settled = abs(ratio - 1.0) <= settle_tolerance
    trend = "settled" if settled else "growing" if ratio > 1 else "decaying"
    return trend, rate, bool(a_last >= lco_min and (trend != "decaying" or linear_rate > 0))


def band_edges(points):
    """onset: the first speed, in sweep order, whose motion grows or holds a limit cycle (after one
    where it decays, or at the start); offset: the first speed after that where it decays; None
    when not seen."""
    onset = offset = None
    for p in points:
        if onset is None and p["oscillating"]:
            onset = p["speed"]
        elif onset is not None and not p["oscillating"]:
            offset = p["speed"]
            break
    return onset, offset


def switch_speed(coupling, V):
    """Change the airspeed of a coupling whose aerodynamic states are Exudyn ODE1 coordinates,
    keeping its state: AeroCoupling.set_flow rebuilds the operator at V and puts its state
    matrix into the Exudyn object. The wake states keep their meaning across speeds: the full
    wake's are panel circulations, and a balanced reduction keeps one basis per flow direction
    (aero.interface: speed only scales the Gramians; measured for the Pazy lattice,
    A(44 m/s) = 1.1 A(40 m/s) to 2e-15)."""
    if coupling.flow.speed == float(V):
        return
    # in place, not passed to a solve: the run goes on with the wing in motion (the Exudyn ODE1
    # object of the states is the coupling's), only the air changes
    coupling.set_flow(replace(coupling.flow, speed=float(V)))


class _Sweeper:
    """One model's time-domain sweep: one coupling integrated through the speeds (its airspeed
    switched between the runs, its state carried on as it is, as in the tunnel, where the speed
    is stepped with the wing in motion), and per speed a separate coupling for the static state,
    the linearisation about it and the hump mode (the reference the motion is measured from, and
    the seed)."""

    def __init__(self, case, kind, settings, linear, overrides, span):
        self.case, self.kind, self.s, self.linear, self.overrides = case, kind, settings, linear, overrides
        self.span = span
        self.dyn = None        # the integrated coupling, its outputs, its last state and accelerations
        self.t_offset = 0.0
        self.histories = []
        self.prepared = {}

    def hump_guess(self, V):
        """The linear sweep's hump eigenvalue interpolated at V (rad/s)."""
        sp, lam = self.linear["speeds"], self.linear["hump_eigenvalues"]
        ok = np.isfinite(lam)
        return complex(np.interp(V, sp[ok], lam[ok].real), np.interp(V, sp[ok], lam[ok].imag))

    def prepare(self, V):
        """The coupling at V, its static state (aerodynamic states enabled), its tip deflection,
        the linearisation about it and the hump eigenpair; kept for the way back down."""
        if V not in self.prepared:
            s = self.s
            cp = self.case.coupling(self.kind, root_angle_deg=s["root_angle_deg"], speed=V,
                                    vlm_overrides=self.overrides if self.kind == "vlm" else None)
            static_aeroelastic(cp, StaticSettings(n_steps=s["static_steps"]))
            cp.enable_unsteady()
            state0 = cp.model.state()
            y_static = 100.0 * wing_outputs(cp)["tip_deflection"](cp.model) / self.span
            system = linearise_coupled(cp, state0)
            lam, Z = system.eigen()
            j = int(np.argmin(np.abs(lam - self.hump_guess(V))))
            self.prepared[V] = (cp, state0, y_static, system, lam[j], Z[:, j])
        return self.prepared[V]

    def run(self, V, direction):
        s = self.s
        cp0, state0, y_static, system, lam_j, phi_j = self.prepare(V)
        n, free = system.n_q, system.structure.free
        fresh = self.dyn is None
        if fresh:   # (first speed, or after a failed run) this speed's own coupling, from its static state
            switch_speed(cp0, V)
            self.dyn = dict(cp=cp0, outputs=wing_outputs(cp0))
            state, q_tt0 = state0.copy(), np.zeros(cp0.model.n_ode2)
        else:       # the wing as it was at the end of the previous speed, the air now at V
            switch_speed(self.dyn["cp"], V)
            state, q_tt0 = self.dyn["state"], self.dyn["q_tt"].copy()
        cp = self.dyn["cp"]
        # the carried oscillation as a displacement at the hump frequency (the quasi-static shift
        # from the previous speed's equilibrium is no disturbance)
        carried = 0.0 if fresh else float(np.abs(state.q_t[free]).max() / abs(lam_j))
        seeded = fresh or (s["reseed"] and carried < s["seed_amplitude"])
        if seeded:
            phi = phi_j * s["seed_amplitude"] / np.abs(phi_j[:n]).max()
            z = np.concatenate([phi[:n].real, (lam_j * phi[:n]).real, phi[2 * n:].real])
            if cp is not cp0:   # the aerodynamic part of the mode is in the other coupling's states
                z[2 * n:] = 0.0
            state = perturbed_state(state, system, z)
            q_tt0 += system.structure.expand((lam_j ** 2 * phi[:n]).real)   # the mode's own acceleration: no O(step) start error
        cp.model.set_state(state)
        cp.invalidate_caches()
        rates = (q_tt0, cp.aero_state_rates(0.0) if cp.ode1_node is not None else None)
        outs = self.dyn["outputs"]
        outputs = {k: outs[k] for k in ("tip_deflection", "tip_twist")}
        dyn = DynamicSettings(t_end=s["t_per_speed"], step_size=s["step_size"], spectral_radius=s["spectral_radius"],
                              initial_accelerations=False, jacobian_every_step=s["jacobian_every_step"],
                              relative_tolerance=s["relative_tolerance"], absolute_tolerance=1e-6, max_iterations=50)
        stopped = None
        rebuilds_before = rebuild_count(cp)
        try:
            history = simulate(cp.model, dyn, outputs=outputs, initial_rates=rates)
        except SolverError as error:
            history, stopped = error.partial, str(error)
        t = np.asarray(history.t)
        y = 100.0 * np.asarray(history.data["tip_deflection"], float) / self.span
        tw = np.degrees(np.asarray(history.data["tip_twist"], float))
        self.histories.append((t + self.t_offset, y, V))
        self.t_offset += float(t[-1]) + s["step_size"]
        period = 2 * np.pi / abs(lam_j.imag)
        point = dict(direction=direction, speed=float(V), static_tip_deflection_percent=float(y_static),
                     linear_eigenvalue=[float(lam_j.real), float(lam_j.imag)],
                     linear_frequency_Hz=float(lam_j.imag / (2 * np.pi)), seeded=bool(seeded),
                     carried_max_coordinate=carried, t_reached=float(t[-1]), stopped=stopped,
                     aero_geometry=time_domain_geometry(cp, rebuilds_before))
        if stopped is None and t[-1] >= 2 * s["measure_cycles"] * period:
            a, a_prev, mean, freq, window = window_amplitudes(t, y, period, s["measure_cycles"])
            tw_a = window_amplitudes(t, tw, period, s["measure_cycles"])[0]
            trend, rate, lco = classify(a, a_prev, window, s["settle_tolerance"], s["lco_min_amplitude_percent"],
                                         lam_j.real)
            fit = _fit(t, y, 2 * window)
            point.update(lco_amplitude_percent_span=a, previous_window_amplitude_percent=a_prev,
                         peak_to_peak_percent_span=2 * a, mean_tip_deflection_percent=mean, frequency_Hz=freq,
                         tip_twist_amplitude_deg=tw_a, envelope_rate=rate, fit_rate=fit[0], fit_frequency_Hz=fit[1],
                         trend=trend, settled=trend == "settled", lco=lco,
                         oscillating=bool(lco or trend == "growing"))
        else:
            point.update(lco_amplitude_percent_span=None, previous_window_amplitude_percent=None,
                         peak_to_peak_percent_span=None, mean_tip_deflection_percent=None, frequency_Hz=None,
                         tip_twist_amplitude_deg=None, envelope_rate=None, fit_rate=None, fit_frequency_Hz=None,
                         trend=None, settled=False, lco=False, oscillating=False)
        # carried to the next speed: the final state and accelerations (after a failed step the next
        # speed starts afresh from its own static state and the seed)
        if stopped is None:
            import exudyn as exu
            sd, CUR = cp.model.mbs.systemData, exu.ConfigurationType.Current
            self.dyn.update(state=cp.model.state(CUR), q_tt=np.array(sd.GetODE2Coordinates_tt(CUR)))
        else:
            self.dyn = None
        return point


def linear_speeds(settings, where="lco_sweep"):
    """Speeds of the linear sweep: linear_speed_range, default the range of `speeds` in 1 m/s."""
    if settings["linear_speed_range"] is None:
        sp = settings["speeds"]
        return np.arange(sp[0], sp[-1] + 0.5, 1.0) if sp[-1] - sp[0] >= 1.0 else np.array([sp[0], sp[-1]], float)
    return speed_range(dict(speed_range=settings["linear_speed_range"]), where).astype(float)


def linear_hump(case, kind, settings, overrides):
    """Linear sweep about the static states over the range of `speeds` in linear_speed_step:
    the hump (flutter_vs_aoa.hump) and the tracked eigenvalues of its mode (or, without an onset,
    of the least stable tracked mode)."""
    speeds = linear_speeds(settings)
    cp = case.coupling(kind, root_angle_deg=settings["root_angle_deg"], vlm_overrides=overrides if kind == "vlm" else None)
    sw = sweep(cp, speeds, n_modes=settings["n_modes"], static_settings=StaticSettings(n_steps=settings["static_steps"]),
               refine=False)
    h = hump(sw.speeds, sw.eigenvalues, sw.labels)
    j = sw.labels.index(h["mode_label"]) if h["mode_label"] is not None else \
        int(np.nanargmax(np.nanmax(sw.eigenvalues.real, axis=0)))
    return dict(h, speeds=sw.speeds, hump_eigenvalues=sw.eigenvalues[:, j], tracked_mode=sw.labels[j],
                span=float(cp.model.members[cp.member].axis.s[-1]))


def run(case, name, settings, progress=QUIET):
    """Result per model: up / down (lists of points in sweep order: speed, lco_amplitude_percent_span
    (half the peak-to-peak tip deflection over the last measure_cycles, % of the span),
    frequency_Hz, settled, trend, envelope_rate (1/s), lco, linear eigenvalue, ...), onset / offset
    speeds per direction, hysteresis, the linear onset / offset and wall-clock cost."""
    import time
    speeds = [float(v) for v in settings["speeds"]]
    overrides = {k: settings[f"vlm_{k}"] for k in ("wake_length_chords", "spanwise_subdivisions")
                 if settings[f"vlm_{k}"] is not None}
    result, figures, warnings, arrays = {}, [], [], {}
    for kind in settings["models"]:
        c0, w0 = time.process_time(), time.perf_counter()
        linear = linear_hump(case, kind, settings, overrides)
        if linear["onset_speed"] is None:
            warnings.append(f"{kind}: no hump onset in the linear sweep; the perturbation follows the least stable "
                            f"tracked mode ({linear['tracked_mode']}): widen linear_speed_range to include the onset")
        cost_linear = time.process_time() - c0
        sweeper = _Sweeper(case, kind, settings, linear, overrides, linear["span"])
        order = [(V, "up") for V in speeds] + [(V, "down") for V in speeds[-2::-1]]
        task = progress.task(f"{kind} limit-cycle sweep", len(order))
        points = {"up": [], "down": []}
        for i, (V, direction) in enumerate(order):
            p = sweeper.run(V, direction)
            points[direction].append(p)
            if p["stopped"]:
                warnings.append(f"{kind}, {V:g} m/s ({direction}): {p['stopped']}")
            task.update(i + 1, note=f"{V:g} m/s {direction}")
        up_on, up_off = band_edges(points["up"])
        down_on, down_off = band_edges(points["down"])
        keys = ("speed", "lco_amplitude_percent_span", "frequency_Hz", "settled")
        result[kind] = dict(
            root_angle_deg=settings["root_angle_deg"], up=points["up"], down=points["down"],
            summary={d: [{k: p[k] for k in keys} for p in points[d]] for d in ("up", "down")},
            onset_speed_up=up_on, offset_speed_up=up_off, onset_speed_down=down_on, offset_speed_down=down_off,
            hysteresis=bool(up_on != down_off or up_off != down_on),
            linear=dict(onset_speed=linear["onset_speed"], offset_speed=linear["offset_speed"],
                        onset_frequency_Hz=linear["onset_frequency_Hz"], mode_label=linear["tracked_mode"],
                        speeds=linear["speeds"].tolist(),
                        hump_growth_rate=linear["hump_eigenvalues"].real.tolist(),
                        hump_frequency_Hz=(linear["hump_eigenvalues"].imag / (2 * np.pi)).tolist()),
            cost=dict(cpu_s=time.process_time() - c0, wall_s=time.perf_counter() - w0, cpu_linear_sweep_s=cost_linear,
                      simulated_s=sum(float(p["t_reached"]) for d in ("up", "down") for p in points[d])))
        t = np.concatenate([h[0] for h in sweeper.histories])
        y = np.concatenate([h[1] for h in sweeper.histories])
        arrays[f"{kind}_t"], arrays[f"{kind}_tip_deflection_percent"] = t, y
        arrays[f"{kind}_speed"] = np.concatenate([np.full(h[0].size, h[2]) for h in sweeper.histories])
        amp = lambda d: [p["lco_amplitude_percent_span"] for p in points[d]]   # at the end of each dwell
        marks = [(f"linear {k}", [linear[f"{k}_speed"]], [0.0]) for k in ("onset", "offset")
                 if linear[f"{k}_speed"] is not None]
        published = {}
        for m in settings["measured"]:
            x_, y_ = published.setdefault(m["label"], ([], []))
            x_.append(m["speed"])
            y_.append(m["lco_amplitude_percent_span"])
        figures.append(FigureData(f"{case.name}_{name}_{kind}.png", "curves_and_points", dict(
            curves=[("sweep up", speeds, amp("up")),
                    ("sweep down", speeds[::-1], [points["up"][-1]["lco_amplitude_percent_span"]] + amp("down"))],
            points=marks + [(label, x_, y_) for label, (x_, y_) in published.items()], xlabel="airspeed, m/s",
            ylabel="limit-cycle amplitude (half peak-to-peak tip deflection), % of span",
            title=f"{case.name}: limit cycles along a speed sweep, root {settings['root_angle_deg']:g} deg ({kind})")))
        k = max(1, t.size // 20000)
        figures.append(FigureData(f"{case.name}_{name}_{kind}_history.png", "time_histories", dict(
            t=t[::k], series={"tip deflection": y[::k]}, ylabel="tip deflection, % of span",
            xlabel="time along the sweep (speeds up, then down), s",
            title=f"{case.name}: tip deflection along the sweep ({kind}, root {settings['root_angle_deg']:g} deg)")))
    return AnalysisOutput(result, figures, warnings, arrays=arrays)


def check(case, name, settings):
    """[aero] present; speeds ascending (two at least); step_size <= t_per_speed within the
    time-step limit (over the whole sweep); modes and VLM lattice within the limits."""
    where = f"analyses.{name}"
    case.aero_spec(where)
    sp = settings["speeds"]
    if len(sp) < 2:
        raise InputError(f"{where}.speeds", f"needs at least two speeds (up and down), got {len(sp)}")
    if any(b <= a for a, b in zip(sp, sp[1:])):
        raise InputError(f"{where}.speeds", f"must be ascending (the sweep goes up through them, then down), got {sp}")
    check_time_steps(case, dict(t_end=settings["t_per_speed"] * (2 * len(sp) - 1), step_size=settings["step_size"]),
                     where)
    if settings["step_size"] > settings["t_per_speed"]:
        raise InputError(f"{where}.step_size", f"must not exceed t_per_speed ({settings['step_size']:g} s > "
                         f"{settings['t_per_speed']:g} s)")
    if settings["linear_speed_range"] is not None:
        check_speed_range(case, dict(speed_range=settings["linear_speed_range"]), f"{where}.linear_speed_range")
    check_mode_count(case, settings["n_modes"], f"{where}.n_modes")
    check_vlm_sizes(case, name, settings)



#: the declared results (base.AnalysisType.outputs)
RESULTS = {MODEL: {
    "root_angle_deg": VALUE, "up": [OPEN], "down": [OPEN], "summary": {"up": [OPEN], "down": [OPEN]},
    "onset_speed_up": VALUE, "offset_speed_up": VALUE, "onset_speed_down": VALUE, "offset_speed_down": VALUE,
    "hysteresis": VALUE,
    "linear": {"onset_speed": VALUE, "offset_speed": VALUE, "onset_frequency_Hz": VALUE, "mode_label": VALUE,
               "speeds": LIST, "hump_growth_rate": LIST, "hump_frequency_Hz": LIST},
    "cost": {"cpu_s": VALUE, "wall_s": VALUE, "cpu_linear_sweep_s": VALUE, "simulated_s": VALUE}}}

ANALYSIS = AnalysisType("lco_sweep", SCHEMA, run, check=check, outputs=RESULTS)
