"""petune: periodic event-triggered control of leader-follower multi-agent systems.

The Python face of petune's C++ library (docs/library.md). A problem is the
problem file of the CLI (docs/problem-file.md); results are the
CLI's, with numpy arrays for event times and trajectories. Errors are
petune.InputError (a ValueError; ``.path`` names the field, e.g.
``system.followers[2].A``), petune.NumericalError and petune.Error.
"""

import json as _json
import math as _math
import operator as _operator
import os as _os
import types as _types

from ._petune import Error, InputError, NumericalError, Problem, __version__
from . import _petune

__all__ = [
    "Error", "InputError", "NumericalError", "Problem", "SimulationResult", "TuneResult",
    "ParetoResult", "CHANNELS", "unit", "examples", "problem", "load", "from_state_space",
    "check", "simulate", "tune", "pareto", "export", "robustness", "design", "MAX_THREADS",
]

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


Problem.to_dict = _problem_dict
Problem.set = _problem_set
Problem.__repr__ = lambda p: f"<petune.Problem, {p.followers} followers>"


def problem(source=None, **sections):
    """A validated problem from a file name, a dict (the problem file's
    document; numpy arrays anywhere), a Problem, or keyword sections
    (``system=..., design=..., simulation=..., theory=...``)."""
    if source is None:
        return _petune.parse_problem(_dumps(sections))
    if sections:
        raise TypeError("give a source or sections, not both")
    if isinstance(source, Problem):
        return source
    if isinstance(source, (str, _os.PathLike)):
        return _petune.load_problem(_os.fspath(source))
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


def from_state_space(plants, S, v0, F, x0, *, graph, Cm=None, Fm=None, E=None, design=None,
                     simulation=None, theory=None):
    """A problem whose follower i is the state-space object plants[i]
    (anything with A, B, C, D: scipy.signal.StateSpace, control.StateSpace):
    x' = A x + B u + E v, regulated output e = C x + D u + F v, measured
    y_m = Cm x + Dm u + Fm v with Cm = C, Dm = D unless given (Fm, E: 0).
    S, v0: the leader; F, x0, E, Cm, Fm: one value for all or a list per
    follower; graph: {"leader_to": [...], "edges": [[j, i], ...]}."""
    plants = list(plants)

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
            "Cm": _matrix(plant.C if Cm is None else each(Cm, i)), "Dm": _matrix(plant.D),
            "x0": _vector(each(x0, i, rank=1)),
        }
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
    file = _os.fspath(p) if isinstance(p, (str, _os.PathLike)) else ""
    return _petune.certify(problem(p), str(phi_reading), file)


class SimulationResult:
    """One simulation: metrics as attributes, events and trajectories as
    numpy arrays (time in s)."""

    def __init__(self, simulation):
        self._s = simulation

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
        """The JSON of ``petune simulate --json``."""
        return self._s.to_dict()

    def __repr__(self):
        return (f"<petune.SimulationResult {self.status}, {self.messages} messages, "
                f"convergence {self.convergence_time:.4g} s>")


def simulate(p, *, trajectories=True):
    """Simulates a problem (anything problem() takes)."""
    return SimulationResult(_petune.simulate(problem(p), trajectories))


def _spec_text(spec):
    if isinstance(spec, (str, _os.PathLike)) and not str(spec).lstrip().startswith("{"):
        with open(spec, encoding="utf-8") as f:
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


class TuneResult:
    """A tuning run: ``summary`` (summary.json of ``petune tune``), ``best``
    (the tuned Problem), ``report`` (report.md)."""

    def __init__(self, result):
        self.summary = result.summary
        self.best = _petune.parse_problem(result.best_problem_json)
        self.report = result.report

    status = property(lambda self: self.summary["status"])
    evaluations = property(lambda self: self.summary["evaluations"])

    def __repr__(self):
        return f"<petune.TuneResult {self.status}, {self.evaluations} evaluations>"


def tune(p, spec, *, threads=0, journal=None, resume=False, seed=None, budget=None,
         progress=None):
    """Runs a tuning spec (dict, JSON text or file; docs/tuning.md) from the
    problem's design. ``journal``: the SQLite run journal (``resume`` goes
    on with it); ``progress(dict)`` is called after each evaluation (done,
    budget, best_objective, ...); an exception raised in it stops the run
    and is raised here, as is Ctrl-C's KeyboardInterrupt (the simulations in
    flight stop; the journal keeps every evaluation recorded, and
    ``resume=True`` goes on). ``threads``: 0 (all cores) to MAX_THREADS. The
    journal's directory is locked for the run (``DIR/.petune-lock``, as
    ``petune tune --out DIR``): a second run there is refused."""
    p, spec, threads = problem(p), _spec_text(spec), _threads(threads)
    seed, budget = _seed(seed), _budget(budget)
    journal = "" if journal is None else _os.fspath(journal)
    with _journal_note(journal):
        return TuneResult(_petune.tune(p, spec, threads, journal, bool(resume), seed, budget,
                                       progress))


class ParetoResult:
    """A Pareto run: ``front`` (front.json of ``petune pareto``: points,
    knee, reference), ``summary``, ``report``."""

    def __init__(self, result):
        self.front = result.front
        self._front_json = result.front_json
        self.summary = result.summary
        self.report = result.report

    @property
    def points(self):
        return self.front["points"]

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
        return ParetoResult(_petune.pareto(p, spec, threads, journal, bool(resume), seed, budget,
                                           reference, bool(prune), progress))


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
    text, prov, _ = _petune.load_export_source(_os.fspath(source), pick)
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
    path = _os.fspath(source)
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
    "convergence_time_start", "not_simulated", "problem"} where "problem"
    is the designed problem file (``petune.problem(d["problem"])``) and
    messages / convergence_time are one simulation of it (``_start``: of
    ``p``; null when not simulated, see "not_simulated").
    ``p`` may leave out K and L (a path or dict); ``spec``: a design spec
    (dict, JSON text or file; docs/tuning.md), ``settings`` its keys
    (decay_rate=1.0, ...) on top."""
    if isinstance(p, Problem):
        text = p.to_json()
    elif isinstance(p, (str, _os.PathLike)):
        with open(p, encoding="utf-8") as f:
            text = f.read()
    elif isinstance(p, dict):
        text = _dumps(p)
    else:
        raise TypeError(f"cannot make a problem from {type(p).__name__}")
    document = {} if spec is None else _json.loads(_spec_text(spec))
    document.update(settings)
    return _petune.design(text, _dumps(document) if document else "")
