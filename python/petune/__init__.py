"""petune: periodic event-triggered control of leader-follower multi-agent systems.

The Python face of petune's C++ library (docs/library.md). A problem is the
problem file of the CLI (docs/problem-file.md); results are the
CLI's, with numpy arrays for event times and trajectories. Errors are
petune.InputError (a ValueError; ``.path`` names the field, e.g.
``system.followers[2].A``), petune.NumericalError and petune.Error; a
missing file is FileNotFoundError. Warnings (round-off, an uncertified
design) go through ``warnings.warn`` as petune.PetuneWarning and are kept
in the results' ``.warnings``.
"""

import functools as _functools
import json as _json
import math as _math
import operator as _operator
import os as _os
import types as _types
import warnings as _warnings

from ._petune import Error, InputError, NumericalError, Problem, __version__
from . import _petune

__all__ = [
    "Error", "InputError", "NumericalError", "MissingFileError", "PetuneWarning", "Problem",
    "Follower",
    "SimulationResult", "TuneResult", "ParetoResult", "CHANNELS", "unit", "examples", "problem",
    "load", "from_state_space", "check", "simulate", "tune", "pareto", "export", "robustness",
    "design", "MAX_THREADS",
]


class PetuneWarning(UserWarning):
    """A warning of petune's (``petune: warning:`` of the CLI): thresholds
    below round-off in a simulation, a design that is not certified. Raised
    through ``warnings.warn``, so ``warnings.simplefilter("error",
    petune.PetuneWarning)`` makes them errors and ``"ignore"`` silences them;
    the results keep them in ``.warnings`` either way."""


def _warn(messages, stacklevel=3):
    for message in messages:
        _warnings.warn(message, PetuneWarning, stacklevel=stacklevel)


class MissingFileError(FileNotFoundError, InputError):
    """A file petune was given is not there: a FileNotFoundError (an
    OSError; ``.filename`` is the path) and, as before, a petune.InputError
    (``.path`` is "")."""


def _existing(path):
    """The path as a str, or MissingFileError when there is nothing there;
    bad content remains an InputError."""
    path = _os.fspath(path)
    if not _os.path.exists(path):
        import errno
        error = MissingFileError(errno.ENOENT, _os.strerror(errno.ENOENT), path)
        error.path = ""
        raise error
    return path

# The channels' names in the channel table's order (core/channels.hpp).
CHANNELS = _petune.CHANNELS

def unit(name):
    """The unit of a metric, output column or tuning parameter (docs/library.md,
    "Units"), e.g. "s" for convergence_time, "output" for e1_norm; None when
    petune does not know the name."""
    return _petune.unit_of(str(name)) or None


def _plain(value):
    """json.dumps default: numpy arrays and scalars as lists and numbers."""
    if hasattr(value, "tolist"):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not a number, list or matrix")


def _input_error(path, message):
    """petune.InputError as the C++ core raises it: "PATH: message", .path."""
    error = InputError(f"{path}: {message}" if path else message)
    error.path = path
    return error


def _check_finite(value, path):
    """JSON has no NaN or infinity: the first one met is an InputError naming
    its field (``system.leader.S[0][1]``), where json.dumps named none."""
    if isinstance(value, float):
        if value != value or value in (_math.inf, -_math.inf):
            name = "NaN" if value != value else ("inf" if value > 0 else "-inf")
            raise _input_error(path, f"{name} is not a number JSON can hold")
    elif isinstance(value, dict):
        for key, item in value.items():
            _check_finite(item, f"{path}.{key}" if path else str(key))
    elif isinstance(value, (list, tuple)):
        for k, item in enumerate(value):
            _check_finite(item, f"{path}[{k}]")
    elif hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        _check_finite(value.tolist(), path)  # numpy arrays and scalars


def _dumps(document, path=""):
    """JSON text of a document (numpy values as lists and numbers); ``path``:
    the document's own field path, for the messages."""
    _check_finite(document, path)
    return _json.dumps(document, default=_plain, allow_nan=False)


def _integer(name, value, lower=None, upper=None, meaning=""):
    """An integer argument (numpy integers too; no floats, no bools), in
    [lower, upper] when given (else the core checks its range), or an
    InputError naming it, as the CLI refuses ``--threads -1``."""
    try:
        if isinstance(value, bool):
            raise TypeError
        number = _operator.index(value)
    except TypeError:
        number = None
    if lower is None:
        if number is None or not -2**63 <= number < 2**63:
            raise _input_error(name, f"must be an integer, got {value!r}")
    elif number is None or not lower <= number <= upper:
        raise _input_error(name, f"must be an integer in [{lower}, {upper}]{meaning}, "
                                 f"got {value!r}")
    return number


_INT64_MAX = 2**63 - 1


def _threads(threads):
    return _integer("threads", threads, 0, _petune.MAX_THREADS, " (0: all cores)")


def _seed(seed):
    return None if seed is None else _integer("seed", seed, 0, _INT64_MAX)


def _budget(budget):
    return None if budget is None else _integer("budget", budget, 1, _INT64_MAX)


def _problem_dict(p):
    return _json.loads(p.to_json())


def _problem_set(p, *assignments, **values):
    """A copy with parameters changed by name, as ``--set``:
    ``p.set("sigma.3=0.5", horizon=20)``."""
    items = list(assignments) + [f"{k}={_dumps(v, k)}" for k, v in values.items()]
    return _petune.apply_overrides(p, items)


def _array(value, rows=None, cols=None):
    import numpy
    if value is None:
        return numpy.zeros((rows, cols)) if cols is not None else numpy.zeros(rows)
    return numpy.array(value, dtype=float)


class Follower:
    """Follower i of a Problem (``p.follower(i)``, ``list(p)``): the plant
    ``A, B, C, D, E, F, Cm, Dm, Fm`` (2-D numpy arrays; zeros where the file
    leaves them out), ``x0`` (1-D), ``index`` (from 0, as the problem
    file's ``system.followers[i]``), ``number`` (i + 1, as messages and the
    graph count), ``n``, ``m``, ``ne``, ``ny`` (states, inputs, regulated
    and measured outputs) and ``design`` (its entry of ``design.followers``:
    ``K``, ``L`` as numpy arrays, ``sigma``, ``rho``, ``Ts``, ...)."""

    def __init__(self, index, plant, design, nv):
        self.index, self.number = index, index + 1
        for key in ("A", "B", "C", "F", "Cm"):
            setattr(self, key, _array(plant[key]))
        self.x0 = _array(plant["x0"])
        self.n, self.m = self.A.shape[0], self.B.shape[1]
        self.ne, self.ny = self.C.shape[0], self.Cm.shape[0]
        self.D = _array(plant.get("D"), self.ne, self.m)
        self.E = _array(plant.get("E"), self.n, nv)
        self.Dm = _array(plant.get("Dm"), self.ny, self.m)
        self.Fm = _array(plant.get("Fm"), self.ny, nv)
        self.design = {k: (_array(v) if k in ("K", "L") else v) for k, v in design.items()}

    def __repr__(self):
        return (f"Follower({self.number}: n={self.n}, m={self.m}, ne={self.ne}, "
                f"ny={self.ny})")


def _problem_follower(p, i):
    """Follower i (from 0; negative counts from the end) as a Follower."""
    n = p.followers
    i = _operator.index(i)
    if not -n <= i < n:
        raise IndexError(f"follower index {i} out of range for {n} followers")
    i %= n
    document = p.to_dict()
    system = document["system"]
    shared = document.get("design", {}).get("followers", {})
    design = shared[i] if isinstance(shared, list) else shared
    return Follower(i, system["followers"][i], design, len(system["leader"]["S"]))


def _problem_iter(p):
    return (_problem_follower(p, i) for i in range(p.followers))


def _problem_repr(p):
    d = p.to_dict()
    return (f"Problem({p.followers} followers, nv={len(d['system']['leader']['S'])}, "
            f"T={d['design']['T']:g}, horizon={d['simulation']['horizon']:g})")


Problem.to_dict = _problem_dict
Problem.set = _problem_set
Problem.follower = _problem_follower
Problem.__len__ = lambda p: p.followers
Problem.__iter__ = _problem_iter
Problem.__repr__ = _problem_repr
Problem.n_followers = property(lambda p: p.followers, doc="N, the number of followers.")
Problem.S = property(lambda p: _array(p.to_dict()["system"]["leader"]["S"]),
                     doc="The leader's S (nv x nv numpy array): v' = S v.")
Problem.v0 = property(lambda p: _array(p.to_dict()["system"]["leader"]["v0"]),
                      doc="The leader's initial state v(0) (numpy array).")
Problem.nv = property(lambda p: len(p.to_dict()["system"]["leader"]["S"]),
                      doc="The leader's state dimension.")
Problem.leader_to = property(lambda p: list(p.to_dict()["system"]["graph"]["leader_to"]),
                             doc="The followers the leader sends to (numbered from 1).")
Problem.edges = property(
    lambda p: [tuple(e) for e in p.to_dict()["system"]["graph"]["edges"]],
    doc="The graph's edges (j, i): follower i receives from follower j (from 1).")
Problem.T = property(lambda p: p.to_dict()["design"]["T"],
                     doc="The PETM-A sampling period T (s).")
Problem.horizon = property(lambda p: p.to_dict()["simulation"]["horizon"],
                           doc="The simulated horizon (s).")


def problem(source=None, **sections):
    """A validated problem from a file name, a dict (the problem file's
    document; numpy arrays anywhere), a Problem, or keyword sections
    (``system=..., design=..., simulation=..., theory=...``). A file that
    is not there is FileNotFoundError; bad content an InputError naming the
    field."""
    if source is None:
        return _petune.parse_problem(_dumps(sections))
    if sections:
        raise TypeError("give a source or sections, not both")
    if isinstance(source, Problem):
        return source
    if isinstance(source, (str, _os.PathLike)):
        return _petune.load_problem(_existing(source))
    if isinstance(source, dict):
        return _petune.parse_problem(_dumps(source))
    raise TypeError(f"cannot make a problem from {type(source).__name__}")


load = problem


def _matrix(x):
    if hasattr(x, "tolist"):
        x = x.tolist()
    return [list(map(float, row)) for row in x]


def _vector(x):
    if hasattr(x, "tolist"):
        x = x.tolist()
    return [float(v) for v in x]


def _state_space(plant, i):
    """plants[i] as an object with A, B, C, D: state-space objects as they
    are, scipy.signal.lti objects (TransferFunction, ZerosPolesGain) by
    their to_ss(), python-control's TransferFunction by control.ss (when
    python-control is there); anything else is a TypeError saying how."""
    if all(hasattr(plant, key) for key in ("A", "B", "C", "D")):
        return plant
    if callable(getattr(plant, "to_ss", None)):  # scipy.signal.lti
        return plant.to_ss()
    if type(plant).__module__.split(".")[0] == "control":
        try:
            import control
        except ImportError:
            control = None
        if control is not None:
            return control.ss(plant)
    raise TypeError(
        f"plants[{i}]: a {type(plant).__name__} has no A, B, C, D; give a state-space object "
        "(convert a transfer function with control.tf2ss(sys), scipy.signal.tf2ss(num, den) "
        "or scipy.signal.lti(num, den).to_ss())")


def from_state_space(plants, S, v0, F, x0, *, graph, Cm=None, Dm=None, Fm=None, E=None,
                     design=None, simulation=None, theory=None):
    """A problem whose follower i is the plant ``plants[i]``.

    ``plants``: state-space objects (anything with A, B, C, D:
    scipy.signal.StateSpace, control.StateSpace), or transfer functions
    (scipy.signal.TransferFunction / lti, converted by ``to_ss()``;
    python-control's TransferFunction by ``control.ss`` when python-control
    is installed; x0 is then in the realisation's coordinates).
    Follower i: x' = A x + B u + E v, regulated output e = C x + D u + F v,
    measured y_m = Cm x + Dm u + Fm v. ``Cm`` defaults to C; ``Dm`` to D
    when Cm is C (not given), else to zero (the problem file's default, any
    number of measured outputs); ``Fm``, ``E``: zero.
    ``S``, ``v0``: the leader; ``F``, ``x0``, ``E``, ``Cm``, ``Dm``, ``Fm``:
    one value for all followers or a list of one per follower; ``graph``:
    ``{"leader_to": [...], "edges": [[j, i], ...]}`` (followers from 1);
    ``design``, ``simulation``, ``theory``: problem file sections."""
    plants = [_state_space(plant, i) for i, plant in enumerate(plants)]

    def depth(value):
        if hasattr(value, "tolist"):
            value = value.tolist()
        return 1 + depth(value[0]) if isinstance(value, (list, tuple)) and value else 0

    # One value for all followers, or a list of one per follower (a matrix
    # has depth 2, a vector 1).
    def each(value, i, rank=2):
        return value[i] if depth(value) > rank else value

    followers = []
    for i, plant in enumerate(plants):
        f = {
            "A": _matrix(plant.A), "B": _matrix(plant.B), "C": _matrix(plant.C),
            "D": _matrix(plant.D), "F": _matrix(each(F, i)),
            "x0": _vector(each(x0, i, rank=1)),
        }
        if Cm is None:
            f["Cm"] = f["C"]
            f["Dm"] = _matrix(plant.D if Dm is None else each(Dm, i))
        else:
            f["Cm"] = _matrix(each(Cm, i))
            if Dm is not None:
                f["Dm"] = _matrix(each(Dm, i))
        if E is not None:
            f["E"] = _matrix(each(E, i))
        if Fm is not None:
            f["Fm"] = _matrix(each(Fm, i))
        followers.append(f)
    document = {"system": {"leader": {"S": _matrix(S), "v0": _vector(v0)},
                           "followers": followers, "graph": graph}}
    for key, value in (("design", design), ("simulation", simulation), ("theory", theory)):
        if value is not None:
            document[key] = value
    return problem(document)


class _Examples:
    """The bundled examples."""

    @staticmethod
    def paper():
        """The paper's Section 4 example (examples/paper/problem.json)."""
        return _petune.paper_example()


examples = _Examples()


def check(p, *, phi_reading="paper"):
    """The paper's assumptions and bounds, the object ``petune check --json``
    prints: "certified", "verdict", "T", "T_max", "mu_max", per follower
    "Ts" and "Ts_max", the "assumptions" and "bounds" checks, "failures"
    and, with PETM-C, "phi8_max" ("problem": the file when ``p`` is a
    path). ``phi_reading``: "paper", "printed" or "derived" (``--phi-reading``)."""
    file = _existing(p) if isinstance(p, (str, _os.PathLike)) else ""
    return _petune.certify(problem(p), str(phi_reading), file)


class SimulationResult:
    """One simulation: metrics as attributes, events and trajectories as
    numpy arrays (time in s). ``warnings``: what ``petune simulate`` prints
    as ``petune: warning:`` (the design not certified, PETM-A thresholds
    that decay faster than the observer can follow, thresholds below
    round-off); ``certified``: the design's certificate (None when
    simulated with ``certify=False``)."""

    def __init__(self, simulation):
        self._s = simulation
        self.warnings = list(simulation.design_warnings) + list(simulation.round_off_warnings)
        if simulation.certified is False:
            self.warnings.insert(0, f"design is not certified: {simulation.certificate}")

    certified = property(lambda self: self._s.certified,
                         doc="True / False: the design's certificate (check(p)); None: not checked")

    status = property(lambda self: self._s.status)
    messages = property(lambda self: self._s.messages, doc="PETM-A broadcasts x receivers + PETM-B + PETM-C")
    convergence_time = property(lambda self: self._s.convergence_time, doc="s; nan: not converged")
    final_error = property(lambda self: self._s.final_error)
    max_error = property(lambda self: self._s.max_error)
    iae = property(lambda self: self._s.iae)
    ise = property(lambda self: self._s.ise)
    control_effort = property(lambda self: self._s.control_effort)
    problem = property(lambda self: self._s.problem)

    @property
    def counts(self):
        """{"PETM-A": [per follower], "PETM-B": [...], "PETM-C": [...]}: triggers at t > 0."""
        return {name: self._s.counts(k) for k, name in enumerate(CHANNELS)}

    @property
    def event_times(self):
        """{"PETM-A": [array per follower], ...}: trigger instants t > 0 (s)."""
        return {name: self._s.event_times(k) for k, name in enumerate(CHANNELS)}

    @property
    def trajectories(self):
        """{"t": (samples,), "v": (nv, samples), "r"/"y"/"e"/"u": [per follower
        (rows, samples)], "e_norm": [per follower (samples,)]}, or None when
        simulated without trajectories."""
        return self._s.trajectories() if self._s.has_trajectories else None

    def to_dict(self):
        """The JSON of ``petune simulate --json`` ("warnings": the design's
        and the round-off ones; "certified" when checked)."""
        out = self._s.to_dict()
        if self._s.certified is not None:
            out["certified"] = self._s.certified
        return out

    def __repr__(self):
        return (f"<petune.SimulationResult {self.status}, {self.messages} messages, "
                f"convergence {self.convergence_time:.4g} s>")


def simulate(p, *, trajectories=True, certify=True):
    """Simulates a problem (anything problem() takes) and returns a
    SimulationResult. ``trajectories``: record them (False: metrics and
    events only). ``certify``: check the design's certificate, as ``petune
    simulate`` does; a design that is not certified is simulated all the
    same, with a PetuneWarning (``warnings.warn``), as are thresholds that
    fall below round-off; ``result.warnings`` keeps them."""
    result = SimulationResult(_petune.simulate(problem(p), trajectories, bool(certify)))
    _warn(result.warnings)
    return result


def _spec_text(spec):
    if isinstance(spec, (str, _os.PathLike)) and not str(spec).lstrip().startswith("{"):
        with open(_existing(spec), encoding="utf-8") as f:
            return f.read()
    if isinstance(spec, str):
        return spec
    return _dumps(spec)


class _journal_note:
    """Adds to a KeyboardInterrupt (Ctrl-C) leaving a run where its journal is."""

    def __init__(self, journal):
        self.journal = journal

    def __enter__(self):
        return self

    def __exit__(self, kind, error, traceback):
        if (self.journal and isinstance(error, KeyboardInterrupt)
                and hasattr(error, "add_note")):
            error.add_note(f"petune: the journal {self.journal} holds the evaluations done; "
                           "resume=True goes on with it")
        return False


MAX_THREADS = _petune.MAX_THREADS


def _dataframe(rows, objectives, params):
    """pandas.DataFrame of history rows: history.csv's columns (index,
    status, objective(s), g0.., the parameters, the metrics, wall_time,
    reason) and feasible."""
    try:
        import pandas
    except ImportError:
        raise ImportError("trials_dataframe() / to_pandas() need pandas (Debian: apt install "
                          "python3-pandas; pip install pandas); .history is the same as a "
                          "list of dicts") from None
    metric_names = sorted({k for r in rows for k in r["metrics"]})
    constraints = max((len(r["constraints"]) for r in rows), default=0)
    columns = (["index", "status", "feasible"] + list(objectives)
               + [f"g{k}" for k in range(constraints)] + list(params)
               + [m for m in metric_names if m not in params] + ["wall_time", "reason"])
    records = []
    for r in rows:
        row = {"index": r["index"], "status": r["status"], "feasible": r["feasible"],
               "wall_time": r["wall_time"], "reason": r["reason"]}
        if "objective" in r:
            row["objective"] = r["objective"]
        else:
            row.update(r["objectives"])
        row.update({f"g{k}": g for k, g in enumerate(r["constraints"])})
        row.update({m: v for m, v in r["metrics"].items() if m not in params})
        row.update(r["params"])
        records.append(row)
    return pandas.DataFrame.from_records(records, columns=columns)


class TuneResult:
    """A tuning run: ``summary`` (summary.json of ``petune tune``), ``best``
    (the tuned Problem), ``best_params`` ({free parameter: value} of the best
    evaluation, in the parameters' units; None when nothing was evaluated),
    ``history`` (every evaluation, in order, as a dict: "index", "status",
    "feasible", "objective", "constraints" (g_k, <= 0 holds), "params",
    "metrics", "wall_time", "reason"), ``trials_dataframe()`` /
    ``to_pandas()`` (history as a pandas DataFrame, history.csv's columns)
    and ``report`` (report.md). ``warnings``: what the best design warns of
    (summary.json's "warnings", as ``petune simulate`` of best.json and
    report.md say them), each also raised through ``warnings.warn``."""

    def __init__(self, result):
        self.summary = result.summary
        self.best = _petune.parse_problem(result.best_problem_json)
        self.report = result.report
        self.best_params = result.best_params
        self.param_names = list(result.param_names)
        self.warnings = list(self.summary.get("warnings") or [])
        self._result = result

    status = property(lambda self: self.summary["status"])
    evaluations = property(lambda self: self.summary["evaluations"])
    best_value = property(lambda self: self.summary["best_objective"],
                          doc="The best evaluation's objective (None: undefined).")
    hint = property(lambda self: self.summary.get("hint"),
                    doc="A run without a feasible design: what its evaluations were and what to "
                        "try (summary.json's hint); None otherwise.")

    @_functools.cached_property
    def history(self):
        """Every evaluation of the run (replayed ones included), in order."""
        return self._result.history

    def trials_dataframe(self):
        """The history as a pandas.DataFrame, one row per evaluation (as
        Optuna's Study.trials_dataframe); needs pandas."""
        return _dataframe(self.history, ["objective"], self.param_names)

    to_pandas = trials_dataframe

    def __repr__(self):
        return f"<petune.TuneResult {self.status}, {self.evaluations} evaluations>"


def tune(p, spec, *, threads=0, journal=None, resume=False, seed=None, budget=None,
         progress=None):
    """Runs a tuning spec (dict, JSON text or file; docs/tuning.md) from the
    problem's design and returns a TuneResult. ``journal``: the SQLite run
    journal (``resume`` goes on with it); ``progress(dict)`` is called
    after each evaluation with "done", "budget", "replayed",
    "best_objective", "best_feasible", "elapsed", "eta", and that
    evaluation's "index", "status", "objective" and "params" ({name:
    value}), the best's "best_index" and "best_params"; an exception raised in it stops the run
    and is raised here, as is Ctrl-C's KeyboardInterrupt (the simulations in
    flight stop; the journal keeps every evaluation recorded, and
    ``resume=True`` goes on). ``threads``: 0 (all cores) to MAX_THREADS. The
    journal's directory is locked for the run (``DIR/.petune-lock``, as
    ``petune tune --out DIR``): a second run there is refused."""
    p, spec, threads = problem(p), _spec_text(spec), _threads(threads)
    seed, budget = _seed(seed), _budget(budget)
    journal = "" if journal is None else _os.fspath(journal)
    with _journal_note(journal):
        result = TuneResult(_petune.tune(p, spec, threads, journal, bool(resume), seed, budget,
                                         progress))
    _warn(result.warnings)
    return result


class ParetoResult:
    """A Pareto run: ``front`` (front.json of ``petune pareto``: points,
    knee, reference), ``points``, ``pick()``, ``summary``, ``report``,
    ``history`` (every evaluation as a dict, as TuneResult.history with
    "objectives": {name: value} for "objective") and
    ``trials_dataframe()`` / ``to_pandas()``. ``warnings``: what the knee's
    design warns of (as ``petune simulate`` of it, "knee: ..."), each also
    raised through ``warnings.warn``."""

    def __init__(self, result):
        self.front = result.front
        self._front_json = result.front_json
        self.summary = result.summary
        self.report = result.report
        self.param_names = list(result.param_names)
        self.objective_names = list(result.objective_names)
        self._result = result
        self.warnings = []
        if self.front.get("knee") is not None:
            knee = _petune.simulate(self.pick("knee"), False, True)
            self.warnings = [f"knee: {w}" for w in
                             list(knee.design_warnings) + list(knee.round_off_warnings)]

    @property
    def points(self):
        """The front's points (front.json's "points")."""
        return self.front["points"]

    @_functools.cached_property
    def history(self):
        """Every evaluation of the run, in order."""
        return self._result.history

    def trials_dataframe(self):
        """The history as a pandas.DataFrame, one row per evaluation; needs pandas."""
        return _dataframe(self.history, self.objective_names, self.param_names)

    to_pandas = trials_dataframe

    def __repr__(self):
        return (f"<petune.ParetoResult {self.summary.get('status')}, {len(self.points)} front "
                f"points, {self.summary.get('evaluations')} evaluations>")

    def pick(self, which="knee"):
        """The Problem of a front point: "knee", "best:METRIC" or an id."""
        text, _ = _petune.pick_front_point(self._front_json, str(which))
        return _petune.parse_problem(text)


def pareto(p, spec, *, threads=0, journal=None, resume=False, seed=None, budget=None,
           reference=None, prune=True, progress=None):
    """Runs a multi-objective spec (docs/pareto.md). ``progress(dict)`` is
    called after each generation (done, budget, front_size, hypervolume, ...).
    ``reference``: one finite number per objective. Ctrl-C, ``threads``,
    the journal's lock: as tune()."""
    p, spec, threads = problem(p), _spec_text(spec), _threads(threads)
    seed, budget = _seed(seed), _budget(budget)
    journal = "" if journal is None else _os.fspath(journal)
    if reference is None:
        reference = []
    else:
        if hasattr(reference, "tolist"):
            reference = reference.tolist()
        try:
            reference = [float(r) for r in reference]
        except (TypeError, ValueError):
            raise _input_error("reference", "expected a list of numbers, one per objective, "
                                            f"got {reference!r}") from None
    with _journal_note(journal):
        result = ParetoResult(_petune.pareto(p, spec, threads, journal, bool(resume), seed,
                                             budget, reference, bool(prune), progress))
    _warn(result.warnings)
    return result


def export(source, *, pick=None, format="json"):
    """A design as a problem file ("json", text), a C header ("c-header",
    text) or the deployable C controller ("c": {file name: text}).
    ``source``: a Problem, a TuneResult, a ParetoResult (``pick``: knee,
    best:METRIC or an id), or a path as ``petune export`` takes."""
    provenance = {"petune_version": __version__}
    if isinstance(source, ParetoResult):
        text, prov = _petune.pick_front_point(source._front_json, pick or "knee")
        return _petune.export_text(text, prov, format)
    if isinstance(source, TuneResult):
        source = source.best
    if isinstance(source, Problem):
        return _petune.export_text(source.to_json(), _dumps(provenance), format)
    text, prov, _ = _petune.load_export_source(_existing(source), pick)
    return _petune.export_text(text, prov, format)


def _export_source(source, pick):
    """(problem file text, what it is, source path or None), as ``petune
    export`` and ``petune robustness`` read a design."""
    if isinstance(source, ParetoResult):
        text, provenance = _petune.pick_front_point(source._front_json, pick or "knee")
        return text, f"point #{_json.loads(provenance)['point_id']}", None
    if isinstance(source, TuneResult):
        return source.best.to_json(), "the tuned design", None
    if isinstance(source, Problem):
        return source.to_json(), "the given problem", None
    path = _existing(source)
    text, _, what = _petune.load_export_source(path, pick)
    return text, what, path


def robustness(source, scenarios, *, pick=None, count=None, seed=None, threads=0,
               progress=None):
    """A Monte-Carlo study of one design over a scenario set, as ``petune
    robustness --json`` (docs/robustness.md): robustness.json's dict
    (scenario count, status counts, converged share, certified count, worst
    margins, per metric its unit, mean and quantiles) with "design",
    "source" and "scenario_seed". ``source``: a Problem, a TuneResult, a
    ParetoResult (``pick``) or a path as ``petune export`` takes;
    ``scenarios``: a dict, JSON text or file holding a "scenarios" section
    (a tuning spec will do) or the section alone; ``count``, ``seed``
    override it. ``progress(dict)`` (done, total) is called after each
    batch of scenarios."""
    text, what, path = _export_source(source, pick)
    return _petune.robustness(text, what, path, _spec_text(scenarios),
                              None if count is None else _integer("count", count),
                              None if seed is None else _integer("seed", seed),
                              _threads(threads), progress)


def design(p, spec=None, **settings):
    """A certified design from the theory alone (Ipopt), as ``petune design
    --json``: {"status", "success", "reason", "iterations", "mu", "T_max",
    "T_max_start", "Ts_max", "Ts_max_start", "T", "K_poles", "L_poles",
    "messages", "convergence_time", "messages_start",
    "convergence_time_start", "not_simulated", "warnings", "problem"} where "problem"
    is the designed problem file (``petune.problem(d["problem"])``),
    messages / convergence_time are one simulation of it (``_start``: of
    ``p``; null when not simulated, see "not_simulated") and "warnings"
    what that simulation warns of (each also a PetuneWarning).
    ``p`` may leave out K and L (a path or dict); ``spec``: a design spec
    (dict, JSON text or file; docs/tuning.md), ``settings`` its keys
    (decay_rate=1.0, ...) on top."""
    if isinstance(p, Problem):
        text = p.to_json()
    elif isinstance(p, (str, _os.PathLike)):
        with open(_existing(p), encoding="utf-8") as f:
            text = f.read()
    elif isinstance(p, dict):
        text = _dumps(p)
    else:
        raise TypeError(f"cannot make a problem from {type(p).__name__}")
    document = {} if spec is None else _json.loads(_spec_text(spec))
    document.update(settings)
    result = _petune.design(text, _dumps(document) if document else "")
    _warn(result.get("warnings") or [])
    return result
