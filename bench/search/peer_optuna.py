#!/usr/bin/env python3
"""Optuna as a generic peer of `petune pareto` (docs/search-benchmark.md,
"The peer: Optuna"): NSGA-II or TPE from Optuna, driving petune's Python
module, on a problem directory's problem.json and pareto.json.

    PYTHONPATH=build/python python3 bench/search/peer_optuna.py examples/paper \
        --sampler nsga2 --population 50 --space per-follower --budget 16000 \
        --seed 1 --out runs/peer/paper-nsga2-1
    python3 bench/search/peer_optuna.py --self-test

The space is the spec's own: every entry of pareto.json's "parameters" with
its bounds and scale (one variable per follower where the spec says
per_follower; `--space shared`: one variable for all followers wherever
the widths agree, petune's tied space). The certified parameterisations are
decoded as petune decodes them (tuning/src/space.cpp, docs/tuning.md):
numbers first, then the gains (K_poles / L_poles by SLICOT's SB01BD, the
library petune calls, with petune's arguments, through ctypes), then the
periods (T = T_fraction * T_max(max(mu1, mu2)), Ts_i = Ts_fraction_i *
Ts_max,i(K_i, L_i), the bounds read from petune.check). Every trial is
certified (petune.check) and simulated (petune.simulate) to the horizon.

A trial is feasible when petune's archive would take it: certified
(require_certified), simulated without divergence, converged, finite
objectives, every spec constraint satisfied and, with a reference point and
pareto.scope (petune's default; --scope off: not), inside the reference box
(no objective above it). Optuna sees infeasible trials through
constraints_func: the sum of [failure 1e6, not converged 1 + decades of
final_error above tol, out of scope the objectives' relative excess over
the box, the spec constraints' normalised violations], all <= 0 when
feasible. The hypervolume is taken at the spec's fixed reference point
(pareto.reference, or petune's default rule) over the feasible trials that
strictly dominate it, exactly (2 objectives).

Outputs (--out DIR): trials.csv (one row per trial) and summary.json
(hypervolume, front in the box, fewest messages at <= the starting
design's convergence time, trials, wall time, trials per second).
"""
import argparse
import csv
import ctypes
import ctypes.util
import json
import math
import os
import sys
import time

# The names petune's problem file takes per follower (docs/problem-file.md);
# mu1, mu2, kappa and T are shared only.
PER_FOLLOWER_NUMBERS = {
    "sigma", "rho", "Ts", "iota_S", "gamma_S", "iota_v", "gamma_v", "iota_psi", "gamma_psi",
    "iota_psi_bar", "iota_omega", "gamma_omega", "iota_omega_bar"}
SHARED_NUMBERS = {"mu1", "mu2", "kappa", "T"}
GAINS = {"K_poles", "L_poles"}
PERIODS = {"T_fraction", "Ts_fraction", "Ts_common_fraction"}
# Optuna's constraints (<= 0 feasible; infeasible trials rank by the sum of
# the positive values): [failure, not converged, out of scope, spec constraints...].
FAILURE_VIOLATION = 1e6  # uncertified, diverged, invalid: worse than anything simulated


# --------------------------------------------------------------------------
# Hypervolume (2 objectives, minimised), the rule of bench/search/table.py.

def front_2d(points, ref=None):
    """The non-dominated points of `points` ((f1, f2, ...) tuples, extra
    entries carried along), sorted by f1; with `ref` only those strictly
    dominating it (f1 < ref1 and f2 < ref2). Ties: the first kept."""
    pts = [p for p in points if math.isfinite(p[0]) and math.isfinite(p[1])]
    if ref is not None:
        pts = [p for p in pts if p[0] < ref[0] and p[1] < ref[1]]
    pts.sort(key=lambda p: (p[0], p[1]))
    nd, best = [], math.inf
    for p in pts:
        if p[1] < best:
            nd.append(p)
            best = p[1]
    return nd


def hypervolume_2d(points, ref):
    """The exact area dominated by `points` and bounded by `ref` (both
    objectives minimised); points not strictly dominating ref add nothing."""
    nd = front_2d(points, ref)
    area = 0.0
    for k, p in enumerate(nd):
        right = nd[k + 1][0] if k + 1 < len(nd) else ref[0]
        area += (right - p[0]) * (ref[1] - p[1])
    return area


# --------------------------------------------------------------------------
# Pole placement: SLICOT SB01BD with petune's arguments (theory/src/parameterisation.cpp).

_slicot = None


def _sb01bd():
    global _slicot
    if _slicot is None:
        name = ctypes.util.find_library("slicot") or "libslicot.so.0"
        lib = ctypes.CDLL(name)
        f = lib.sb01bd_
        f.restype = None
        _slicot = f
    return _slicot


class PlacementError(Exception):
    pass


def gain_from_poles(A, B, poles):
    """K (m x n) with eig(A + B K) = poles (real), as petune's GainFromPoles."""
    import numpy as np
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n, m = A.shape[0], B.shape[1]
    if len(poles) != n:
        raise PlacementError(f"expected {n} poles, got {len(poles)}")
    if m == 0:
        raise PlacementError("pole placement: no inputs")
    wr = np.array([float(p) for p in poles], dtype=float)
    wi = np.zeros(n)
    alpha = -2.0 * (np.linalg.norm(A) + 1.0)  # Frobenius, as Eigen's norm()
    a = np.array(A, order="F")
    b = np.array(B, order="F")
    F = np.zeros((m, n), order="F")
    Z = np.zeros((n, n), order="F")
    ldwork = max(1, 5 * m, 5 * n, 2 * n + 4 * m) + 32 * (n + m)
    dwork = np.zeros(ldwork)
    ci = ctypes.c_int
    n_, m_, np_, lda, ldf, ldw = ci(n), ci(m), ci(n), ci(n), ci(m), ci(ldwork)
    nfp, nap, nup, iwarn, info = ci(0), ci(0), ci(0), ci(0), ci(0)
    alpha_, tol = ctypes.c_double(alpha), ctypes.c_double(0.0)
    dp = ctypes.POINTER(ctypes.c_double)
    ptr = lambda x: x.ctypes.data_as(dp)  # noqa: E731
    _sb01bd()(b"C", ctypes.byref(n_), ctypes.byref(m_), ctypes.byref(np_), ctypes.byref(alpha_),
              ptr(a), ctypes.byref(lda), ptr(b), ctypes.byref(lda), ptr(wr), ptr(wi),
              ctypes.byref(nfp), ctypes.byref(nap), ctypes.byref(nup), ptr(F), ctypes.byref(ldf),
              ptr(Z), ctypes.byref(lda), ctypes.byref(tol), ptr(dwork), ctypes.byref(ldw),
              ctypes.byref(iwarn), ctypes.byref(info), ctypes.c_size_t(1))
    if info.value != 0 or nap.value < n:
        raise PlacementError(f"pole placement: SB01BD info {info.value}, {nap.value} of {n} "
                             f"poles assigned")
    placed = np.linalg.eigvals(A + B @ F)
    scale = max([1.0] + [abs(p) for p in poles])
    # Greedy matching distance, as petune's SpectrumDistance.
    used, worst = [False] * n, 0.0
    for g in placed:
        best, best_l = math.inf, 0
        for l, w in enumerate(poles):
            if not used[l] and abs(g - w) < best:
                best, best_l = abs(g - w), l
        used[best_l] = True
        worst = max(worst, best)
    if worst > 1e-5 * scale:
        raise PlacementError(f"pole placement: placed eigenvalues miss the poles by {worst:g}")
    return np.array(F)


def observer_gain_from_poles(A, Cm, poles):
    import numpy as np
    return gain_from_poles(np.asarray(A, dtype=float).T, np.asarray(Cm, dtype=float).T, poles).T


# --------------------------------------------------------------------------
# The search space of a pareto spec.

class Variable:
    """One Optuna variable: `label` (petune's parameter label, e.g.
    "iota_S.2", "K_poles.1[0]"; shared: "iota_S"), the spec parameter's
    name, the followers it sets (0-based; None: a design-level number),
    the component (poles), bounds and scale."""

    def __init__(self, label, name, followers, component, lower, upper, log):
        self.label, self.name, self.followers, self.component = label, name, followers, component
        self.lower, self.upper, self.log = lower, upper, log

    def suggest(self, trial):
        if self.name in GAINS and self.log:  # log10(-pole): the magnitude is log-uniform
            return -trial.suggest_float(self.label, -self.upper, -self.lower, log=True)
        return trial.suggest_float(self.label, self.lower, self.upper, log=self.log)

    def coordinate(self, value):
        """The Optuna parameter value of a design value, clamped into the box."""
        v = min(max(value, self.lower), self.upper)
        return -v if (self.name in GAINS and self.log) else v


def build_space(spec, base, shared):
    """The Variables of the spec's parameters on the problem (a dict of the
    problem file); `shared`: petune's tied space (one variable per
    per-follower parameter whose width is the same for all followers)."""
    followers = base["system"]["followers"]
    N = len(followers)
    variables = []
    for k, p in enumerate(spec["parameters"]):
        name = p["name"]
        where = f"parameters[{k}] ('{name}')"
        if not {name} & (SHARED_NUMBERS | PER_FOLLOWER_NUMBERS | GAINS | PERIODS):
            raise SystemExit(f"{where}: the peer does not decode '{name}' (supported: numbers, "
                             f"K_poles, L_poles, T_fraction, Ts_fraction, Ts_common_fraction)")
        lo, hi = float(p["lower"]), float(p["upper"])
        log = p.get("scale", "linear") == "log"
        if name in SHARED_NUMBERS or name in ("T_fraction", "Ts_common_fraction"):
            variables.append(Variable(name, name, None, 0, lo, hi, log))
            continue
        if p.get("per_follower"):
            targets = list(range(N))
        elif "followers" in p:
            targets = [i - 1 for i in p["followers"]]
        else:
            targets = None  # one value for every follower
        width = (lambda i: len(followers[i]["A"])) if name in GAINS else (lambda i: 1)
        widths = {width(i) for i in range(N)}
        one_value = targets is None or (shared and targets == list(range(N)) and len(widths) == 1)
        if one_value:
            w = widths.pop() if len(widths) == 1 else None
            if w is None:
                raise SystemExit(f"{where}: followers of different sizes need per_follower")
            for c in range(w):
                label = name if name not in GAINS else f"{name}[{c}]"
                variables.append(Variable(label, name, list(range(N)), c, lo, hi, log))
            continue
        for i in targets:
            for c in range(width(i)):
                label = f"{name}.{i + 1}" if name not in GAINS else f"{name}.{i + 1}[{c}]"
                variables.append(Variable(label, name, [i], c, lo, hi, log))
    return variables



def sensor_bound(check, i, petm_c):
    """Follower i's sensor-period bound from petune.check (with PETM-C the
    Ts_max_petm_c reading, as petune's SensorPeriodBound): petune.check
    returns `petune check --json`'s object, per-follower values as arrays."""
    key = "Ts_max_petm_c" if petm_c else "Ts_max"
    values = check[key]
    return values[i] if isinstance(values, list) else values

def start_coordinates(variables, spec, base, check):
    """The starting design's coordinates (petune's ParameterSpace::Coordinates:
    numbers read back, periods as fractions of their bounds, poles as the
    sorted real parts of the closed loop's eigenvalues; the spec's `initial`
    where given; clamped into the bounds). Shared variables take the mean
    over the followers."""
    import numpy as np
    d = base["design"]
    fl = base["system"]["followers"]
    initial = {p["name"]: p["initial"] for p in spec["parameters"] if "initial" in p}
    def bound(i):
        return sensor_bound(check, i, d.get("petm_c"))

    def value(v, i):
        name = v.name
        if name in initial:
            x = initial[name]
            return x if not isinstance(x, list) else x[v.component if len(x) > 1 else 0]
        if name in SHARED_NUMBERS:
            return d[name]
        if name in PER_FOLLOWER_NUMBERS:
            return d["followers"][i][name]
        if name == "T_fraction":
            return d["T"] / check["T_max"]
        if name == "Ts_fraction":
            return d["followers"][i]["Ts"] / bound(i)
        if name == "Ts_common_fraction":
            return d["followers"][0]["Ts"] / min(bound(j) for j in range(len(fl)))
        A = np.array(fl[i]["A"], dtype=float)
        if name == "K_poles":
            M = A + np.array(fl[i]["B"], dtype=float) @ np.array(d["followers"][i]["K"])
        else:
            M = A + np.array(d["followers"][i]["L"]) @ np.array(fl[i]["Cm"], dtype=float)
        return sorted(np.linalg.eigvals(M).real)[v.component]

    out = {}
    for v in variables:
        targets = v.followers if v.followers is not None else [0]
        vals = [value(v, i) for i in targets]
        out[v.label] = v.coordinate(sum(vals) / len(vals))
    return out


class Decoder:
    """A trial's values to a petune Problem, in petune's order: numbers,
    gains, period fractions."""

    def __init__(self, petune, base_dict, variables):
        self.petune, self.base, self.variables = petune, base_dict, variables

    def decode(self, values):
        import copy
        petune = self.petune
        doc = copy.deepcopy(self.base)
        d = doc["design"]
        fl = doc["system"]["followers"]
        N = len(fl)
        poles = {}
        fractions = {}
        for v in self.variables:
            x = values[v.label]
            if v.name in SHARED_NUMBERS:
                d[v.name] = x
            elif v.name in PER_FOLLOWER_NUMBERS:
                for i in v.followers:
                    d["followers"][i][v.name] = x
            elif v.name in GAINS:
                for i in v.followers:
                    poles.setdefault((v.name, i), {})[v.component] = x
            else:
                for i in (v.followers if v.followers is not None else [None]):
                    fractions[(v.name, i)] = x
        for (name, i), comps in sorted(poles.items()):
            p = [comps[c] for c in range(len(comps))]
            if name == "K_poles":
                d["followers"][i]["K"] = gain_from_poles(fl[i]["A"], fl[i]["B"], p).tolist()
            else:
                d["followers"][i]["L"] = observer_gain_from_poles(fl[i]["A"], fl[i]["Cm"],
                                                                  p).tolist()
        if not fractions:
            return petune.problem(doc)
        # The bounds at this design's mu and gains: petune.check.
        c = petune.check(petune.problem(doc))
        def bound(i):  # petune's SensorPeriodBound (with PETM-C the smaller of the two)
            b = sensor_bound(c, i, d.get("petm_c"))
            if b is None or not (math.isfinite(b) and b > 0):
                raise PlacementError(f"period bound {b} is not a positive number")
            return b

        def period(theta, b):  # petune's PeriodFromFraction
            if not (0.0 < theta < 1.0):
                raise PlacementError(f"the fraction of the bound must lie in (0, 1), got {theta}")
            if b is None or not (math.isfinite(b) and b > 0):
                raise PlacementError(f"period bound {b} is not a positive number")
            return theta * b

        for (name, i), theta in fractions.items():
            if name == "T_fraction":
                d["T"] = period(theta, c["T_max"])
            elif name == "Ts_common_fraction":
                Ts = period(theta, min(bound(j) for j in range(N)))
                for f in d["followers"]:
                    f["Ts"] = Ts
            else:
                d["followers"][i]["Ts"] = period(theta, bound(i))
        return petune.problem(doc)


# --------------------------------------------------------------------------
# Evaluation: petune's statuses (tuning/src/simulation_problem.cpp).

class Evaluator:
    def __init__(self, petune, spec, base):
        self.petune, self.spec = petune, spec
        sim = base.to_dict()["simulation"]
        self.tol = sim["convergence_tol"]
        self.horizon = sim["horizon"]
        m = spec.get("metrics", {})
        self.not_converged_penalty = m.get("not_converged_penalty",
                                           m.get("not_converged_time", 2 * self.horizon))
        self.failure_value = m.get("failure_value", 1e9)
        self.require_certified = spec.get("require_certified", True)
        if spec.get("scenarios", {}).get("count", 0):
            raise SystemExit("scenarios: the peer simulates the nominal problem only")
        self.objectives = spec["objective"]["minimize"]
        if not isinstance(self.objectives, list) or len(self.objectives) != 2:
            raise SystemExit("objective.minimize: the peer takes 2 objectives")
        self.constraints = []  # (metric, op, limit)
        for k, text in enumerate(spec["objective"].get("constraints", [])):
            for op in ("<=", ">="):
                if op in text:
                    metric, value = (s.strip() for s in text.split(op))
                    self.constraints.append((metric, op, value))
                    break
            else:
                raise SystemExit(f"objective.constraints[{k}]: expected 'metric <= value'")
        self.limits = None
        self.scope = None  # the reference point when the search is scoped

    def set_baseline(self, metrics):
        self.limits = []
        for metric, op, value in self.constraints:
            self.limits.append(metrics[metric] if value == "baseline" else float(value))

    def evaluate(self, problem):
        """{status, metrics, objectives, constraints, feasible, reason}."""
        petune = self.petune
        out = {"status": "ok", "reason": "", "metrics": {}}
        try:
            if self.require_certified:
                c = petune.check(problem)
                if not c["certified"]:
                    return self._fail(out, "uncertified", c["verdict"])
            r = petune.simulate(problem, trajectories=False)
        except Exception as e:  # petune.Error, InputError, NumericalError
            return self._fail(out, "invalid", str(e))
        if r.status != "completed":
            return self._fail(out, "diverged", r.status)
        metrics = r.to_dict()["metrics"] if self.constraints or \
            any(o not in ("messages", "convergence_time") for o in self.objectives) else \
            {"messages": r.messages, "convergence_time": r.convergence_time,
             "final_error": r.final_error}
        metrics = {k: (math.nan if v is None else float(v)) for k, v in metrics.items()}
        out["metrics"] = metrics
        for k in ("messages", "final_error"):
            if k in metrics and not math.isfinite(metrics[k]):
                return self._fail(out, "diverged", "non-finite metric")
        conv_violation = scope_violation = 0.0
        if not math.isfinite(metrics.get("convergence_time", math.nan)):
            out["status"] = "not_converged"
            out["reason"] = f"max_i |e_i| not below {self.tol} at the horizon"
            fe = metrics.get("final_error", r.final_error)
            # How far the final error is above tol, in decades (>= 1).
            conv_violation = 1.0 + min(math.log10(max(fe / self.tol, 1.0)), 10.0) \
                if math.isfinite(fe) else 11.0
        objectives = []
        for name in self.objectives:
            v = metrics.get(name, math.nan)
            if name == "convergence_time" and not math.isfinite(v):
                v = self.not_converged_penalty
            objectives.append(v if math.isfinite(v) else self.failure_value)
        g = []
        for (metric, op, _), limit in zip(self.constraints, self.limits or []):
            value = metrics.get(metric, math.nan)
            scale = abs(limit) if abs(limit) > 0 else 1.0
            gk = ((value - limit) if op == "<=" else (limit - value)) / scale
            g.append(gk if math.isfinite(gk) else FAILURE_VIOLATION)
        out["objectives"] = objectives
        if self.scope is not None:
            # petune's scope (SimulationProblem::MarkOutOfScope, the simulator's
            # scope exit): an objective above the reference, or not converged
            # (the error is above tol after the convergence limit), is out of
            # scope and never enters the front. Optuna sees how far outside.
            scope_violation = sum(max(0.0, f / r - 1.0) for f, r in zip(objectives, self.scope)
                                  if r > 0)
            if out["status"] == "not_converged" or any(
                    f > r for f, r in zip(objectives, self.scope)):
                out["reason"] = f"out of scope ({out['status']}): " + ", ".join(
                    f"{n} {f:g} (limit {r:g})" for n, f, r in
                    zip(self.objectives, objectives, self.scope))
                out["status"] = "out_of_scope"
        out["constraints"] = [0.0, conv_violation, scope_violation] + g
        out["feasible"] = out["status"] == "ok" and all(x <= 0 for x in g) and \
            all(math.isfinite(o) for o in objectives)
        return out

    def _fail(self, out, status, reason):
        out.update(status=status, reason=reason, objectives=[self.failure_value] * 2,
                   constraints=[FAILURE_VIOLATION, 0.0, 0.0] + [0.0] * len(self.constraints),
                   feasible=False)
        return out


# --------------------------------------------------------------------------

def run(args):
    import optuna
    import petune
    import warnings
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    pdir = args.problem
    spec = json.load(open(os.path.join(pdir, "pareto.json")))
    base = petune.problem(os.path.join(pdir, "problem.json"))
    base_dict = base.to_dict()
    variables = build_space(spec, base_dict, args.space == "shared")
    decoder = Decoder(petune, base_dict, variables)
    evaluator = Evaluator(petune, spec, base)
    budget = args.budget if args.budget is not None else (
        None if args.wall_time else int(spec.get("budget", 1000)))

    t0 = time.perf_counter()
    # The starting design, as petune's baseline (EvaluateBaseline: no constraints).
    start = evaluator.evaluate(base)
    evaluator.set_baseline(start["metrics"])
    if start["status"] == "ok":
        start = evaluator.evaluate(base)  # now with its constraints
    # petune's reference rules (tuning/src/pareto.cpp): --reference or
    # pareto.reference, which is also the search's scope (pareto.scope, true
    # by default; times scope_factor); else 1.1 x the starting design's
    # objectives, which only measures.
    settings = spec.get("pareto", {})
    ref, ref_rule = settings.get("reference"), "spec (pareto.reference)"
    if args.reference:
        ref, ref_rule = [float(x) for x in args.reference.split(",")], "--reference"
    if ref is not None:
        if args.scope == "spec" and settings.get("scope", True):
            factor = settings.get("scope_factor", 1.0)
            evaluator.scope = [r * factor if r >= 0 else r / factor for r in ref]
            start = evaluator.evaluate(base)
    elif start["status"] == "ok":
        ref = [1.1 * o if o > 0 else 1.0 for o in start["objectives"]]
        ref_rule = "1.1 x the starting design's objectives"
    start_coords = start_coordinates(variables, spec, base_dict, petune.check(base))

    records = []

    def objective(trial):
        values = {v.label: v.suggest(trial) for v in variables}
        if trial.number == 0 and not args.no_start:
            problem, e = base, dict(start)  # petune: the first evaluation is the starting design
        else:
            try:
                problem = decoder.decode(values)
                e = evaluator.evaluate(problem)
            except (PlacementError, petune.Error, ValueError, ArithmeticError) as err:
                e = evaluator._fail({"status": "ok", "reason": "", "metrics": {}}, "invalid",
                                    str(err))
        trial.set_user_attr("constraints", e["constraints"])
        m = e.get("metrics", {})
        records.append(dict(trial=trial.number, status=e["status"], feasible=int(e["feasible"]),
                            messages=m.get("messages", math.nan),
                            convergence_time=m.get("convergence_time", math.nan),
                            final_error=m.get("final_error", math.nan),
                            f1=e["objectives"][0], f2=e["objectives"][1],
                            violation=sum(max(c, 0.0) for c in e["constraints"]),
                            wall=time.perf_counter() - t0, reason=e["reason"][:200],
                            **values))
        return tuple(e["objectives"])

    def constraints(frozen):
        return frozen.user_attrs["constraints"]

    if args.sampler == "nsga2":
        sampler = optuna.samplers.NSGAIISampler(population_size=args.population, seed=args.seed,
                                                constraints_func=constraints)
    else:
        sampler = optuna.samplers.TPESampler(seed=args.seed, constraints_func=constraints,
                                             n_startup_trials=args.startup)
    study = optuna.create_study(directions=["minimize", "minimize"], sampler=sampler)
    if not args.no_start:
        study.enqueue_trial(start_coords)
    study.optimize(objective, n_trials=budget, timeout=args.wall_time, n_jobs=args.jobs,
                   gc_after_trial=False)
    wall = time.perf_counter() - t0

    records.sort(key=lambda r: r["trial"])
    feasible = [(r["f1"], r["f2"], r["trial"]) for r in records if r["feasible"]]
    summary = dict(
        format="petune-peer-optuna-1", problem=pdir, sampler=args.sampler,
        population=args.population if args.sampler == "nsga2" else None,
        startup_trials=args.startup if args.sampler == "tpe" else None,
        space=args.space, dimension=len(variables), seed=args.seed, budget=budget,
        wall_time_limit=args.wall_time, jobs=args.jobs, trials=len(records),
        wall_time=wall, trials_per_second=len(records) / wall if wall > 0 else None,
        objectives=evaluator.objectives, reference=ref, reference_rule=ref_rule,
        scope=evaluator.scope,
        baseline=dict(status=start["status"], objectives=start["objectives"]),
        optuna_version=optuna.__version__, petune_version=petune.__version__)
    counts = {}
    for r in records:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    summary["status_counts"] = counts
    summary["feasible"] = len(feasible)
    if ref is None:  # petune's last rule: 1.1 x the worst objectives of the first non-empty front
        first = []
        for r in records:
            if r["feasible"]:
                first.append((r["f1"], r["f2"]))
            if first and r["trial"] + 1 >= args.population:
                break
        nd = front_2d(first)
        if nd:
            ref = [1.1 * max(p[0] for p in nd), 1.1 * max(p[1] for p in nd)]
            summary.update(reference=ref, reference_rule="1.1 x the worst of the first front")
    if ref is not None:
        nd = front_2d(feasible, ref)
        summary["hypervolume"] = hypervolume_2d(feasible, ref)
        summary["front_in_box"] = [dict(trial=p[2], messages=p[0], convergence_time=p[1])
                                   for p in nd]
        summary["fewest_messages_in_box"] = nd[0][0] if nd else None
        summary["fastest_convergence_in_box"] = nd[-1][1] if nd else None
        # [trials, wall time when the last of them ended, hypervolume of those trials]:
        # a prefix of a sequential run is the run a shorter budget or wall time gives.
        curve, step = [], max(1, len(records) // 100)
        for n in list(range(step, len(records), step)) + [len(records)]:
            wall_n = max(r["wall"] for r in records[:n])
            curve.append([n, wall_n, hypervolume_2d([p for p in feasible if p[2] < n], ref)])
        summary["hypervolume_by_trials"] = curve
    else:
        summary["hypervolume"] = None
    if start["status"] == "ok":
        at = [p[0] for p in front_2d(feasible) if p[1] <= start["objectives"][1]]
        summary["fewest_messages_at_start_convergence"] = min(at) if at else None
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        keys = ["trial", "status", "feasible", "messages", "convergence_time", "final_error",
                "f1", "f2", "violation", "wall", "reason"] + [v.label for v in variables]
        with open(os.path.join(args.out, "trials.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            for r in records:
                w.writerow(r)
        with open(os.path.join(args.out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=1)
    brief = {k: summary.get(k) for k in ("hypervolume", "fewest_messages_at_start_convergence",
                                         "fewest_messages_in_box", "fastest_convergence_in_box",
                                         "trials", "wall_time", "trials_per_second",
                                         "status_counts", "dimension")}
    print(json.dumps(brief))
    return summary


# --------------------------------------------------------------------------

def self_test():
    """Checks the hypervolume on hand-computed cases, and the decoding
    against petune's own (a tiny petune.pareto run on the paper example,
    when the module is importable)."""
    ok = True

    def expect(what, got, want, tol=1e-9):
        nonlocal ok
        good = abs(got - want) <= tol * max(1.0, abs(want))
        print(f"{'ok  ' if good else 'FAIL'} {what}: {got} (expected {want})")
        ok = ok and good

    # Three points against (10, 10): (2, 8), (4, 5), (7, 2).
    # Strips: [2, 4) x (10 - 8) = 4, [4, 7) x (10 - 5) = 15, [7, 10) x (10 - 2) = 24: 43.
    three = [(2, 8), (4, 5), (7, 2)]
    expect("three points", hypervolume_2d(three, (10, 10)), 43.0)
    # The union of the three rectangles [2,10]x[8,10] (16), [4,10]x[5,10] (30),
    # [7,10]x[2,10] (24) by inclusion-exclusion: pairwise 12, 6, 15; all three 6.
    expect("inclusion-exclusion", 16 + 30 + 24 - 12 - 6 - 15 + 6, 43.0)
    # A dominated point, a duplicate and points outside the box add nothing.
    expect("dominated / outside", hypervolume_2d(three + [(5, 6), (4, 5), (11, 1), (1, 10)],
                                                 (10, 10)), 43.0)
    expect("empty", hypervolume_2d([(12, 1)], (10, 10)), 0.0)
    expect("one point", hypervolume_2d([(173, 4.58246)], (400, 10)), 227 * 5.41754)
    # A Monte-Carlo-free grid count: points on the integer grid, area by unit cells.
    cells = sum(1 for x in range(10) for y in range(10)
                if any(px <= x and py <= y for px, py in three))
    expect("unit-cell count", hypervolume_2d(three, (10, 10)), float(cells))

    try:
        import petune  # noqa: F401
    except ImportError:
        print("skip decoding check: petune is not importable (PYTHONPATH=build/python)")
        return ok
    ok = decoding_test() and ok
    return ok


def decoding_test(problems=("examples/paper", "examples/heterogeneous"), budget=120):
    """Decodes the points of a short petune.pareto run (its journal,
    unpruned) with this script's decoder and compares the gains, periods and
    objectives with petune's own. The log-scaled numbers are taken from
    petune's decoded design (10**x in Python and C++ may differ in the last
    bit); poles and period fractions are linear, so read exactly from x."""
    import sqlite3
    import tempfile
    import numpy as np
    import petune
    ok = True
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    for pdir in problems:
        pdir = os.path.join(root, pdir)
        spec = json.load(open(os.path.join(pdir, "pareto.json")))
        spec["budget"] = budget
        spec.setdefault("pareto", {})["tied_fraction"] = 0
        base = petune.problem(os.path.join(pdir, "problem.json"))
        variables = build_space(spec, base.to_dict(), False)
        dec = Decoder(petune, base.to_dict(), variables)
        ev = Evaluator(petune, spec, base)
        with tempfile.TemporaryDirectory() as tmp:
            journal = os.path.join(tmp, "run.sqlite")
            petune.pareto(base, spec, threads=1, seed=3, journal=journal, prune=False)
            rows = sqlite3.connect(journal).execute(
                "select id, x, parameters, metrics, status from evaluations order by id").fetchall()
        worst_gain, worst_period, mismatched, n, statuses = 0.0, 0.0, 0, 0, 0
        for id_, x, parameters, metrics, status in rows:
            if id_ == 0 or parameters is None:
                continue  # the starting design itself; a design that was not built
            x, theirs, metrics = json.loads(x), json.loads(parameters), json.loads(metrics)
            values = {}
            for v, xv in zip(variables, x):
                if v.name in PER_FOLLOWER_NUMBERS:
                    values[v.label] = theirs["followers"][v.followers[0]][v.name]
                elif v.name in SHARED_NUMBERS:
                    values[v.label] = theirs[v.name]
                else:
                    assert not v.log, "poles and fractions: linear in these specs"
                    values[v.label] = xv
            problem = dec.decode(values)
            mine = problem.to_dict()["design"]
            for a, b in zip(mine["followers"], theirs["followers"]):
                for key in ("K", "L"):
                    worst_gain = max(worst_gain, float(np.max(np.abs(
                        np.array(a[key]) - np.array(b[key])))))
                worst_period = max(worst_period, abs(a["Ts"] - b["Ts"]) / b["Ts"])
            worst_period = max(worst_period, abs(mine["T"] - theirs["T"]) / theirs["T"])
            e = ev.evaluate(problem)
            if status in ("ok", "not_converged", "out_of_scope"):
                want = (metrics["messages"], metrics["convergence_time"])
                got = (e["metrics"].get("messages"), e["metrics"].get("convergence_time"))
                got = tuple(None if g is None or not math.isfinite(g) else g for g in got)
                mismatched += got != want
            # Out of scope (unpruned): converged or not, outside the reference box.
            statuses += not (e["status"] == status or (
                status == "out_of_scope" and e["status"] in ("ok", "not_converged")))
            n += 1
        good = n > 0 and worst_gain == 0 and worst_period == 0 and mismatched == 0 and \
            statuses == 0
        print(f"{'ok  ' if good else 'FAIL'} decoding {os.path.basename(pdir)}: {n} designs of a "
              f"petune.pareto run, largest gain difference {worst_gain:.3g}, period "
              f"{worst_period:.3g} (relative), {mismatched} with other objectives, {statuses} "
              f"with another status")
        ok = ok and good
    return ok


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("problem", nargs="?", help="a directory with problem.json and pareto.json")
    ap.add_argument("--budget", type=int, help="trials (default: the spec's budget; "
                    "with --wall-time alone: no limit)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sampler", choices=["nsga2", "tpe"], default="nsga2")
    ap.add_argument("--population", type=int, default=50, help="NSGA-II population (50)")
    ap.add_argument("--startup", type=int, default=10, help="TPE: random trials first (10)")
    ap.add_argument("--space", choices=["per-follower", "shared"], default="per-follower")
    ap.add_argument("--wall-time", type=float, help="stop starting trials after SECONDS")
    ap.add_argument("--jobs", type=int, default=1, help="Optuna threads (1: deterministic)")
    ap.add_argument("--reference", help="F1,F2: the hypervolume reference instead of the spec's")
    ap.add_argument("--scope", choices=["spec", "off"], default="spec",
                    help="spec: designs outside the reference box are infeasible, as petune's "
                    "scope (pareto.scope, with a reference); off: the reference only measures")
    ap.add_argument("--no-start", action="store_true",
                    help="do not make the starting design the first trial")
    ap.add_argument("--out", help="DIR for trials.csv and summary.json")
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args(argv)
    if args.self_test:
        return 0 if self_test() else 1
    if not args.problem:
        ap.error("a problem directory is required")
    run(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
