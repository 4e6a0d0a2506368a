"""The Python module petune against independent truth: the paper example's
counts (README: PETM-A 17 23 23 43, PETM-B 27 26 19 21, 173 messages,
4.582 s; with sigma = rho = 0, PETM-B 971 971 972 971), error paths, and
short tune / pareto runs checked by their invariants."""

import json
import math
import os
import pathlib
import re
import sys
import threading

import numpy as np
import pytest
import scipy.signal

import petune

SOURCE = pathlib.Path(os.environ.get("PETUNE_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
EXAMPLES = SOURCE / "examples"
PAPER = EXAMPLES / "paper" / "problem.json"


def paper_counts_ok(result):
    assert result.messages == 173
    assert result.counts["PETM-A"] == [17, 23, 23, 43]
    assert result.counts["PETM-B"] == [27, 26, 19, 21]
    assert result.counts["PETM-C"] == [0, 0, 0, 0]
    assert result.convergence_time == pytest.approx(4.582, abs=5e-4)


def test_paper_example_counts_events_and_trajectories():
    r = petune.simulate(petune.examples.paper())
    paper_counts_ok(r)
    assert r.status == "completed"
    for channel, times in r.event_times.items():
        assert [len(t) for t in times] == r.counts[channel]
        for t in times:
            assert isinstance(t, np.ndarray)
            assert np.all(np.diff(t) > 0) and np.all((t > 0) & (t <= 15 + 1e-9))
    tr = r.trajectories
    n = tr["t"].shape[0]
    assert tr["t"][0] == 0 and tr["t"][-1] == pytest.approx(15)
    assert tr["v"].shape == (2, n)
    assert len(tr["e"]) == 4 and tr["e"][0].shape == (1, n)
    # e_norm is |e_i|; after the convergence time every follower is within tol.
    for e, e_norm in zip(tr["e"], tr["e_norm"]):
        assert np.allclose(np.abs(e[0]), e_norm)
        assert np.all(e_norm[tr["t"] > r.convergence_time + 1e-9] < 0.02)
    # The leader is a harmonic oscillator: |v| is constant.
    assert np.allclose(np.linalg.norm(tr["v"], axis=0), math.hypot(0.9, -0.5), rtol=1e-6)
    assert r.to_dict()["metrics"]["messages"] == 173


def test_problem_from_file_dict_numpy_and_round_trip():
    paper_counts_ok(petune.simulate(PAPER))
    document = json.loads(PAPER.read_text())
    paper_counts_ok(petune.simulate(document))
    for f in document["system"]["followers"]:
        f["A"] = np.array(f["A"])
        f["x0"] = np.array(f["x0"])
    document["system"]["leader"]["S"] = np.array([[0.0, 1.0], [-1.0, 0.0]])
    paper_counts_ok(petune.simulate(petune.problem(document)))
    p = petune.problem(petune.examples.paper().to_dict())
    paper_counts_ok(petune.simulate(p))


def test_overrides_reproduce_table_3():
    r = petune.simulate(petune.examples.paper().set("sigma=0", rho=0), trajectories=False)
    assert r.counts["PETM-B"] == [971, 971, 972, 971]
    assert r.trajectories is None


def test_input_errors_carry_the_field_path():
    document = json.loads(PAPER.read_text())
    document["system"]["followers"][1]["A"] = [[0, 1, 0], [0, -0.4, 0]]
    with pytest.raises(petune.InputError) as info:
        petune.problem(document)
    assert info.value.path == "system.followers[1].A"  # JSON indices, from 0
    assert "expected 2x2, got 2x3" in str(info.value)
    assert isinstance(info.value, ValueError) and isinstance(info.value, petune.Error)

    document = json.loads(PAPER.read_text())
    document["design"]["iota_s"] = 1
    with pytest.raises(petune.InputError, match="did you mean iota_S") as info:
        petune.problem(document)
    assert info.value.path == "design.iota_s"

    with pytest.raises(petune.InputError) as info:
        petune.examples.paper().set("iota_s=1")
    assert "unknown parameter" in str(info.value)
    with pytest.raises(petune.InputError):
        petune.problem(str(EXAMPLES / "missing.json"))


def test_check_certifies_the_paper_design():
    c = petune.check(petune.examples.paper())
    assert c["certified"] is True and c["failures"] == []
    assert c["T_max"] == pytest.approx(0.0535, abs=5e-4)
    assert c["problem"] is None  # not read from a file
    assert all(ch["passed"] for ch in c["assumptions"] + c["bounds"] if ch["required"])
    assert all(ts <= ts_max for ts, ts_max in zip(c["Ts"], c["Ts_max"]))
    assert "phi8_max" not in c  # PETM-C is off in the paper's example
    slow = petune.check(petune.examples.paper().set(T=0.06))
    assert slow["certified"] is False and slow["failures"]
    with_c = petune.check(petune.examples.paper().set(petm_c=True))
    assert with_c["phi8_max"] == max(with_c["phi8"])
    with pytest.raises(petune.InputError) as info:
        petune.check(PAPER, phi_reading="typeset")
    assert info.value.path == "phi_reading"


def run_cli(*args):
    import subprocess

    done = subprocess.run([os.environ["PETUNE_EXE"], *map(str, args)], capture_output=True,
                          text=True)
    return done.returncode, done.stdout


@pytest.mark.skipif("PETUNE_EXE" not in os.environ, reason="needs the petune executable")
def test_check_is_the_cli_certificate():
    # One writer: petune.check equals `petune check --json`, key for key.
    for reading in ("paper", "derived"):
        code, out = run_cli("check", PAPER, "--json", "--phi-reading", reading)
        assert code in (0, 1)  # certified or not: the JSON is printed either way
        assert petune.check(str(PAPER), phi_reading=reading) == json.loads(out)
    code, out = run_cli("check", PAPER, "--set", "petm_c=true", "--json")
    c = petune.check(petune.problem(PAPER).set(petm_c=True))
    assert c == dict(json.loads(out), problem=None)


def test_robustness_nominal_scenario_is_the_simulation():
    # With no perturbed scenario the study is one simulation of the design:
    # every quantile of every metric is simulate's value.
    p = petune.examples.paper()
    study = petune.robustness(p, {"scenarios": {"count": 0}})
    metrics = petune.simulate(p, trajectories=False).to_dict()["metrics"]
    assert study["scenarios"] == 1 and study["certified"] == 1
    assert study["converged_share"] == 1 and study["source"] is None
    assert study["design"] == "the given problem"
    for name, m in study["metrics"].items():
        values = set(m["quantiles"].values()) | {m["mean"]}
        assert values == {metrics[name]}, name


def test_robustness_of_perturbed_scenarios():
    calls = []
    spec = {"scenarios": {"count": 6, "x0_spread": 0.5, "seed": 3}}
    a = petune.robustness(PAPER, spec, threads=1, progress=calls.append)
    b = petune.robustness(PAPER, spec, threads=2)
    assert a == b  # each scenario depends on its seed alone
    assert a["scenarios"] == 7 and a["scenario_seed"] == 3 and a["source"] == str(PAPER)
    assert calls and calls[-1] == {"done": 7, "total": 7}
    m = a["metrics"]["messages"]
    assert m["quantiles"]["0"] <= m["quantiles"]["0.5"] <= m["quantiles"]["1"]
    assert petune.robustness(PAPER, spec, count=2)["scenarios"] == 3
    with pytest.raises(petune.InputError) as info:
        petune.robustness(PAPER, spec, count=0)
    assert info.value.path == "count"
    with pytest.raises(petune.InputError) as info:
        petune.robustness(PAPER, {"scenarios": {"x0_sprad": 1}})
    assert info.value.path.startswith("scenarios")


@pytest.mark.skipif("PETUNE_EXE" not in os.environ, reason="needs the petune executable")
def test_robustness_is_the_cli_study(tmp_path):
    spec = tmp_path / "scenarios.json"
    spec.write_text(json.dumps({"scenarios": {"count": 4, "v0_spread": 0.2}, "seed": 9}))
    code, out = run_cli("robustness", PAPER, "--scenarios", spec, "--json", "--threads", 1)
    assert code == 0
    assert petune.robustness(str(PAPER), spec) == json.loads(out)


def test_design_is_certified_and_simulates():
    d = petune.design(petune.examples.paper(), decay_rate=0.5)
    assert d["success"] and d["reason"] == ""
    designed = petune.problem(d["problem"])
    c = petune.check(designed)
    assert c["certified"]
    # The periods are the design's fraction (0.5 by default) of their bounds.
    assert d["T"] == pytest.approx(0.5 * d["T_max"], rel=1e-9)
    assert c["T_max"] == pytest.approx(d["T_max"], rel=1e-6)
    assert c["Ts"] == pytest.approx([0.5 * t for t in d["Ts_max"]], rel=1e-9)
    assert petune.simulate(designed, trajectories=False).status == "completed"
    # A problem file without gains: the design sets them.
    document = json.loads(PAPER.read_text())
    shared = document["design"]["followers"]
    for f in shared if isinstance(shared, list) else [shared]:
        f.pop("K", None), f.pop("L", None)
    assert petune.check(petune.design(document)["problem"])["certified"]
    with pytest.raises(petune.InputError) as info:
        petune.design(PAPER, decay_rate=-1)
    assert info.value.path.startswith("decay_rate")


@pytest.mark.skipif("PETUNE_EXE" not in os.environ, reason="needs the petune executable")
def test_design_is_the_cli_design():
    code, out = run_cli("design", PAPER, "--spec", EXAMPLES / "paper" / "design.json", "--json")
    assert code == 0
    assert petune.design(PAPER, EXAMPLES / "paper" / "design.json") == json.loads(out)


def test_state_space_objects():
    doc = json.loads(PAPER.read_text())["system"]
    plants = [scipy.signal.StateSpace(np.array(f["A"]), np.array(f["B"]), np.array(f["C"]),
                                      np.zeros((1, 1))) for f in doc["followers"]]
    p = petune.from_state_space(plants, S=doc["leader"]["S"], v0=doc["leader"]["v0"],
                                F=[[-1.0, 0.0]], x0=[np.array(f["x0"]) for f in doc["followers"]],
                                graph=doc["graph"])
    paper_counts_ok(petune.simulate(p))


def test_simulations_on_threads_agree():
    p = petune.examples.paper()
    results = [None] * 4

    def run(k):
        results[k] = petune.simulate(p, trajectories=False).messages

    threads = [threading.Thread(target=run, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [173] * 4


def tune_spec(budget):
    spec = json.loads((EXAMPLES / "paper" / "tune.json").read_text())
    spec["budget"] = budget
    return spec


def test_short_tune_with_progress_and_journal(tmp_path):
    calls = []
    journal = tmp_path / "run.sqlite"
    t = petune.tune(petune.examples.paper(), tune_spec(40), threads=1, journal=journal,
                    progress=calls.append)
    assert t.evaluations == 40 and [c["done"] for c in calls] == list(range(1, 41))
    s = t.summary
    assert s["baseline_metrics"]["messages"] == 173
    assert s["best_feasible"] and s["best_metrics"]["messages"] <= 173
    assert s["best_metrics"]["convergence_time"] <= s["baseline_metrics"]["convergence_time"] + 1e-9
    # The tuned problem reproduces its metrics and is certified.
    assert petune.simulate(t.best).messages == s["best_metrics"]["messages"]
    assert petune.check(t.best)["certified"]


def test_progress_exception_stops_the_run_and_resume_completes_it(tmp_path):
    calls = []

    def progress(p):
        calls.append(p)
        if p["done"] == 5:
            raise KeyboardInterrupt

    journal = tmp_path / "run.sqlite"
    with pytest.raises(KeyboardInterrupt):
        petune.tune(petune.examples.paper(), tune_spec(30), threads=1, journal=journal,
                    progress=progress)
    assert 5 <= len(calls) < 30
    # Resumed, the run ends where an uninterrupted one ends.
    resumed = petune.tune(petune.examples.paper(), tune_spec(30), threads=1, journal=journal,
                          resume=True)
    whole = petune.tune(petune.examples.paper(), tune_spec(30), threads=1)
    assert resumed.evaluations == 30 and resumed.summary["replayed"] >= 5
    assert resumed.summary["best_metrics"] == whole.summary["best_metrics"]
    assert resumed.summary["best_index"] == whole.summary["best_index"]


def test_short_pareto_front_is_non_dominated():
    spec = json.loads((EXAMPLES / "paper" / "pareto.json").read_text())
    spec["budget"] = 240
    generations = []
    r = petune.pareto(petune.examples.paper(), spec, threads=2, progress=generations.append)
    points = r.points
    names = r.front["objectives"]
    assert points and generations and generations[-1]["done"] <= 240
    objectives = [[p["objectives"][n] for n in names] for p in points]
    for a in objectives:
        for b in objectives:
            assert not (all(x <= y for x, y in zip(a, b)) and a != b)
    assert r.front["hypervolume"] > 0
    # The knee, picked and simulated, gives its front objectives.
    (knee,) = [p for p in points if p["id"] == r.front["knee"]]
    sim = petune.simulate(r.pick("knee"), trajectories=False)
    assert sim.messages == knee["objectives"]["messages"]
    assert sim.convergence_time == pytest.approx(knee["objectives"]["convergence_time"], rel=1e-12)


def test_export_formats():
    p = petune.examples.paper()
    text = petune.export(p)
    paper_counts_ok(petune.simulate(json.loads(text)))
    header = petune.export(p, format="c-header")
    assert "#define" in header or "static const" in header
    files = petune.export(p, format="c")
    assert set(files) == {"petune_controller.h", "petune_controller.c", "petune_example.c"}
    with pytest.raises(petune.InputError) as info:
        petune.export(p, format="xml")
    assert info.value.path == "format"


def test_units_name_every_metric():
    metrics = petune.simulate(petune.examples.paper()).to_dict()["metrics"]
    unknown = [k for k in metrics if petune.unit(k) is None]
    assert not unknown


def test_docs_python_quick_start():
    # docs/library.md's ```python blocks, run as written.
    text = (SOURCE / "docs" / "library.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "docs/library.md", "exec"), {})


@pytest.mark.skipif("PETUNE_EXE" not in os.environ, reason="needs the petune executable")
def test_cli_output_directories_name_every_unit(tmp_path):
    import subprocess

    exe = os.environ["PETUNE_EXE"]
    runs = {
        "sim": ["simulate", str(PAPER)],
        "tune": ["tune", str(PAPER), "--spec", str(EXAMPLES / "paper" / "tune.json"),
                 "--budget", "20", "--threads", "1"],
        "pareto": ["pareto", str(PAPER), "--spec", str(EXAMPLES / "paper" / "pareto.json"),
                   "--budget", "80", "--threads", "1"],
    }
    for name, args in runs.items():
        out = tmp_path / name
        subprocess.run([exe, *args, "--out", str(out)], check=True, capture_output=True)
        units = json.loads((out / "units.json").read_text())
        assert units["format"] == "petune-units-1"
        csvs = sorted(p.name for p in out.glob("*.csv"))
        assert csvs and sorted(units["files"]) == csvs
        for csv in csvs:
            header = (out / csv).read_text().splitlines()[0].split(",")
            assert list(units["files"][csv]) == header
            assert all(units["files"][csv].values()), (csv, units["files"][csv])
        assert units["metrics"] and all(units["metrics"].values())
    sim = json.loads((tmp_path / "sim" / "units.json").read_text())
    assert sim["files"]["trajectories.csv"]["t"] == "s"
    assert sim["files"]["trajectories.csv"]["u1_1"] == "input"
    assert sim["metrics"]["convergence_time"] == "s"
    tune = json.loads((tmp_path / "tune" / "units.json").read_text())
    assert tune["files"]["history.csv"]["K_poles.1[0]"] == "1/s"


# Ctrl-C while C++ works (issue 31, item 7): a child process inside a long
# call, sent SIGINT, ends with KeyboardInterrupt within seconds, where it
# went on to the call's end (minutes). Every step is bounded by a timeout.
# Uninterrupted, each call takes many minutes (simulate: ~450 s).
INTERRUPTED_CALLS = {
    "simulate": ("petune.simulate(petune.examples.paper().set(horizon=1e7, step_limit=1e10, memory_limit=1e12), "
                 "trajectories=False)"),
    "tune": "petune.tune(petune.examples.paper(), TUNE, threads=1, journal=JOURNAL)",
    "pareto": "petune.pareto(petune.examples.paper(), PARETO, threads=1, journal=JOURNAL)",
    "robustness": ("petune.robustness(petune.examples.paper().set(horizon=1000), "
                   "{'scenarios': {'count': 100000, 'x0_spread': 0.5}}, threads=1)"),
}
INTERRUPTED_CHILD = """
import json, signal, sys
import petune
signal.signal(signal.SIGINT, signal.default_int_handler)  # whatever the parent ignores
TUNE = json.load(open(sys.argv[1])); TUNE["budget"] = 10**6
PARETO = json.load(open(sys.argv[2])); PARETO["budget"] = 10**6
JOURNAL = sys.argv[3]
print("calling", flush=True)
{call}
print("returned", flush=True)
"""


def interrupt_child(tmp_path, call, delay=1.5, limit=30):
    import signal
    import subprocess
    import time

    script = INTERRUPTED_CHILD.format(call=INTERRUPTED_CALLS[call])
    child = subprocess.Popen(
        [sys.executable, "-c", script, str(EXAMPLES / "paper" / "tune.json"),
         str(EXAMPLES / "paper" / "pareto.json"), str(tmp_path / "run.sqlite")],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    watchdog = threading.Timer(limit + 30, child.kill)  # a child that never prints
    watchdog.start()
    try:
        assert child.stdout.readline() == "calling\n", child.stderr.read()
        time.sleep(delay)  # inside the C++ call by now
        assert child.poll() is None, child.stderr.read()
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        try:
            out, err = child.communicate(timeout=limit)
        except subprocess.TimeoutExpired:
            child.kill()
            child.communicate()
            pytest.fail(f"petune.{call} still running {limit} s after SIGINT")
        return child.returncode, out, err, time.monotonic() - sent
    finally:
        watchdog.cancel()
        if child.poll() is None:
            child.kill()
            child.wait()


@pytest.mark.parametrize("call", sorted(INTERRUPTED_CALLS))
def test_ctrl_c_interrupts_long_calls(tmp_path, call):
    code, out, err, seconds = interrupt_child(tmp_path, call)
    assert "returned" not in out and "KeyboardInterrupt" in err, err
    assert code != 0
    # Seconds, not minutes: uninterrupted the call runs for minutes, and on a
    # loaded 2-core machine (load 9) stopping took up to 11 s (a scenario
    # in flight sees the cancel flag at its next check).
    assert seconds < 20, f"{call} took {seconds:.1f} s to stop"
    if call in ("tune", "pareto"):
        # Nothing journalled is lost: the journal holds the evaluations done
        # and resume goes on from them.
        import sqlite3

        if sys.version_info >= (3, 11):  # exception notes
            assert f"the journal {tmp_path / 'run.sqlite'} holds the evaluations done" in err
        with sqlite3.connect(tmp_path / "run.sqlite") as db:
            rows = db.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
        assert rows > 0
        if call == "tune":
            resumed = petune.tune(petune.examples.paper(), tune_spec(10**6), threads=1,
                                  journal=tmp_path / "run.sqlite", resume=True, budget=rows + 2)
            assert resumed.summary["replayed"] == rows and resumed.evaluations == rows + 2


def test_progress_runs_in_the_calling_thread():
    # The work runs on a second thread while the caller watches for Ctrl-C;
    # the callbacks still run in the caller's thread, as before.
    threads = set()
    petune.tune(petune.examples.paper(), tune_spec(6), threads=2,
                progress=lambda p: threads.add(threading.get_ident()))
    petune.robustness(petune.examples.paper(), {"scenarios": {"count": 3}}, threads=2,
                      progress=lambda p: threads.add(threading.get_ident()))
    assert threads == {threading.get_ident()}


# Issue 31, item 1, in Python: files and JSON texts go through the CLI's
# reader, so a value nested 130 000 levels deep is refused naming where (it
# would overflow the stack when copied) and a repeated key is an error.
def test_json_texts_are_read_like_files(tmp_path):
    deep = PAPER.read_text().replace('"horizon": 15', '"horizon": ' + "[" * 130000 + "]" * 130000)
    assert deep != PAPER.read_text()
    path = tmp_path / "deep.json"
    path.write_text(deep)
    with pytest.raises(petune.InputError) as info:
        petune.problem(str(path))
    assert "nested deeper than 256" in str(info.value)
    assert info.value.path.startswith("simulation.horizon[0][0]")
    text = PAPER.read_text().replace('"horizon": 15', '"horizon": 15, "horizon": 20')
    assert text != PAPER.read_text()
    path.write_text(text)
    with pytest.raises(petune.InputError) as info:
        petune.problem(str(path))
    assert info.value.path == "simulation.horizon" and "duplicate key" in str(info.value)


# Python validation (issue 31, item 16).
def test_non_finite_numbers_name_their_field():
    document = json.loads(PAPER.read_text())
    document["system"]["leader"]["S"][0][1] = float("nan")
    with pytest.raises(petune.InputError) as info:
        petune.problem(document)
    assert info.value.path == "system.leader.S[0][1]"
    assert str(info.value) == "system.leader.S[0][1]: NaN is not a number JSON can hold"

    document = json.loads(PAPER.read_text())
    document["system"]["followers"][1]["A"] = np.array([[0.0, 1.0], [-np.inf, 0.0]])
    with pytest.raises(petune.InputError) as info:
        petune.simulate(document)
    assert str(info.value) == "system.followers[1].A[1][0]: -inf is not a number JSON can hold"

    with pytest.raises(petune.InputError) as info:
        petune.problem(system=json.loads(PAPER.read_text())["system"],
                       simulation={"horizon": np.float64("inf")})
    assert info.value.path == "simulation.horizon" and isinstance(info.value, ValueError)

    with pytest.raises(petune.InputError) as info:
        petune.examples.paper().set(T=float("nan"))
    assert info.value.path == "T"

    spec = tune_spec(5)
    spec["parameters"][0]["upper"] = float("inf")
    with pytest.raises(petune.InputError) as info:
        petune.tune(petune.examples.paper(), spec)
    assert info.value.path == "parameters[0].upper"
    with pytest.raises(petune.InputError) as info:
        petune.design(petune.examples.paper(), decay_rate=float("nan"))
    assert info.value.path == "decay_rate"


def test_pareto_reference_must_be_finite_and_one_per_objective():
    spec = json.loads((EXAMPLES / "paper" / "pareto.json").read_text())
    spec["budget"] = 40
    for reference, path, message in (
            ([float("nan"), 1], "reference[0]", "must be a finite number, got nan"),
            ([400, float("inf")], "reference[1]", "must be a finite number, got inf"),
            ([400, 10, 1], "reference", "expected 2 numbers (one per objective), got 3"),
            ([400], "reference", "expected 2 numbers (one per objective), got 1"),
            (["many", 10], "reference", "expected a list of numbers")):
        with pytest.raises(petune.InputError) as info:
            petune.pareto(petune.examples.paper(), spec, threads=1, reference=reference)
        assert info.value.path == path and message in str(info.value), reference
    r = petune.pareto(petune.examples.paper(), spec, threads=1, reference=np.array([400.0, 10.0]))
    assert r.front["reference"] == [400, 10] and r.points


def test_counts_are_refused_naming_the_argument():
    p = petune.examples.paper()
    spec = tune_spec(5)
    pareto_spec = json.loads((EXAMPLES / "paper" / "pareto.json").read_text())
    scenarios = {"scenarios": {"count": 1}}
    calls = {
        "tune": lambda **kw: petune.tune(p, spec, **kw),
        "pareto": lambda **kw: petune.pareto(p, pareto_spec, **kw),
        "robustness": lambda **kw: petune.robustness(p, scenarios, **kw),
    }
    for name, call in calls.items():
        for threads in (-1, 1.5, True, petune.MAX_THREADS + 1, 2**64):
            with pytest.raises(petune.InputError) as info:
                call(threads=threads)
            assert info.value.path == "threads", (name, threads)
        assert str(info.value).startswith(
            f"threads: must be an integer in [0, {petune.MAX_THREADS}] (0: all cores), got")
    for kw, path in (({"budget": 0}, "budget"), ({"budget": 2.5}, "budget"),
                     ({"seed": -1}, "seed"), ({"seed": 2**63}, "seed")):
        for name in ("tune", "pareto"):
            with pytest.raises(petune.InputError) as info:
                calls[name](threads=1, **kw)
            assert info.value.path == path, (name, kw)
    with pytest.raises(petune.InputError) as info:
        petune.robustness(p, scenarios, count=2.5)
    assert info.value.path == "count"
    with pytest.raises(petune.InputError) as info:
        petune.robustness(p, scenarios, seed=-1)
    assert info.value.path == "seed"
    # 0 is all cores, as the CLI's --threads 0; numpy integers are integers.
    assert petune.tune(p, spec, threads=0).evaluations == 5
    assert petune.tune(p, spec, threads=np.int64(1), seed=np.uint8(3)).evaluations == 5


# One writer per journal directory (issue 31, item 14).
def test_a_second_run_on_a_journal_directory_is_refused(tmp_path):
    journal = tmp_path / "run.sqlite"
    inside, finish = threading.Event(), threading.Event()
    first = {}

    def progress(p):
        inside.set()
        assert finish.wait(60)

    def run():
        try:
            first["result"] = petune.tune(petune.examples.paper(), tune_spec(20), threads=1,
                                          journal=journal, progress=progress)
        except BaseException as error:  # reported below
            first["error"] = error
            inside.set()

    worker = threading.Thread(target=run)
    worker.start()
    try:
        assert inside.wait(60) and "error" not in first, first
        for call in (
                lambda: petune.tune(petune.examples.paper(), tune_spec(20), threads=1,
                                    journal=journal, resume=True),
                lambda: petune.tune(petune.examples.paper(), tune_spec(20), threads=1,
                                    journal=tmp_path / "other.sqlite"),
                lambda: petune.pareto(petune.examples.paper(),
                                      json.loads((EXAMPLES / "paper" / "pareto.json").read_text()),
                                      threads=1, journal=journal)):
            with pytest.raises(petune.InputError) as info:
                call()
            assert info.value.path == "journal"
            assert str(info.value) == (
                f"journal: {tmp_path} is in use by another petune run (pid {os.getpid()}); "
                "wait for it to end or choose another directory")
    finally:
        finish.set()
        worker.join(120)
    assert "error" not in first, first
    assert first["result"].evaluations == 20
    # The first run's journal is whole: a resume replays all of it.
    resumed = petune.tune(petune.examples.paper(), tune_spec(20), threads=1, journal=journal,
                          resume=True)
    assert resumed.summary["replayed"] == 20


@pytest.mark.skipif("PETUNE_EXE" not in os.environ, reason="needs the petune executable")
def test_the_cli_and_python_share_the_lock(tmp_path):
    import subprocess

    inside, finish = threading.Event(), threading.Event()

    def progress(p):
        inside.set()
        assert finish.wait(60)

    worker = threading.Thread(target=lambda: petune.tune(
        petune.examples.paper(), tune_spec(5), threads=1, journal=tmp_path / "run.sqlite",
        progress=progress))
    worker.start()
    try:
        assert inside.wait(60)
        done = subprocess.run([os.environ["PETUNE_EXE"], "tune", str(PAPER), "--spec",
                               str(EXAMPLES / "paper" / "tune.json"), "--budget", "5",
                               "--out", str(tmp_path)], capture_output=True, text=True,
                              timeout=60)
    finally:
        finish.set()
        worker.join(120)
    assert done.returncode == 2
    assert f"is in use by another petune run (pid {os.getpid()})" in done.stderr


# Issue 27, item 7: Python that feels like Python.

def paper_plants():
    doc = json.loads(PAPER.read_text())["system"]
    return doc, [scipy.signal.StateSpace(np.array(f["A"]), np.array(f["B"]), np.array(f["C"]),
                                         np.zeros((1, 1))) for f in doc["followers"]]


def test_state_space_with_two_measured_outputs_and_Dm():
    # Cm with two rows: Dm defaults to zeros(2, 1) (the problem file's
    # default), where it was D (1 x 1) and refused: "expected 2x1, got 1x1".
    doc, plants = paper_plants()
    gains = {"followers": {"K": [[-5.0, -5.0]], "L": [[-5.0, 0.0], [0.0, -5.0]], "rho": 0.0}}
    kwargs = dict(S=doc["leader"]["S"], v0=doc["leader"]["v0"], F=[[-1.0, 0.0]],
                  x0=[np.array(f["x0"]) for f in doc["followers"]], graph=doc["graph"],
                  design=gains)
    p = petune.from_state_space(plants, Cm=np.eye(2), **kwargs)
    f = p.follower(0)
    assert f.ny == 2 and np.array_equal(f.Cm, np.eye(2)) and np.array_equal(f.Dm, np.zeros((2, 1)))
    assert petune.simulate(p, trajectories=False).status == "completed"
    q = petune.from_state_space(plants, Cm=np.eye(2), Dm=[[0.0], [0.5]], **kwargs)
    assert np.array_equal(q.follower(3).Dm, [[0.0], [0.5]])
    # Without Cm the measurement is the plant's output: Cm = C, Dm = D.
    plant = scipy.signal.StateSpace(plants[0].A, plants[0].B, plants[0].C, [[0.25]])
    r = petune.from_state_space([plant] * 4, **dict(kwargs, design=None))
    assert np.array_equal(r.follower(0).Dm, [[0.25]]) and np.array_equal(r.follower(0).D, [[0.25]])


def test_state_space_from_transfer_functions(monkeypatch):
    doc, plants = paper_plants()
    kwargs = dict(S=doc["leader"]["S"], v0=doc["leader"]["v0"], F=[[-1.0, 0.0]],
                  x0=[0.0, 0.0], graph=doc["graph"],
                  design={"followers": {"K": [[-1.0, -1.0]], "L": [[-1.0], [-1.0]]}})
    # scipy.signal.TransferFunction (an lti): converted by to_ss().
    tf = scipy.signal.TransferFunction([1.0], [1.0, 0.3, 0.0])
    p = petune.from_state_space([tf] * 4, **kwargs)
    ss = tf.to_ss()
    assert np.allclose(p.follower(2).A, ss.A) and np.allclose(p.follower(2).C, ss.C)
    # Anything else without A, B, C, D: a TypeError saying how to convert,
    # where it was a bare AttributeError.
    with pytest.raises(TypeError, match=r"plants\[0\]: .*control\.tf2ss.*scipy\.signal\.tf2ss"):
        petune.from_state_space([object()] * 4, **kwargs)

    # python-control's TransferFunction: converted by control.ss when
    # python-control is importable (a stand-in module here).
    class TransferFunction:
        pass
    TransferFunction.__module__ = "control.xferfcn"
    with pytest.raises(TypeError, match="control.tf2ss"):
        petune.from_state_space([TransferFunction()] * 4, **kwargs)  # no python-control
    import types
    control = types.ModuleType("control")
    control.ss = lambda sys: ss
    monkeypatch.setitem(sys.modules, "control", control)
    q = petune.from_state_space([TransferFunction()] * 4, **kwargs)
    assert np.allclose(q.follower(0).A, ss.A)


def test_a_missing_file_is_file_not_found(tmp_path):
    missing = tmp_path / "nothing.json"
    for call in (petune.problem, petune.load, petune.simulate, petune.check, petune.export,
                 lambda f: petune.tune(f, tune_spec(1)), lambda f: petune.design(f),
                 lambda f: petune.robustness(f, {"scenarios": {"count": 1}})):
        with pytest.raises(FileNotFoundError) as info:
            call(missing)
        assert info.value.filename == str(missing) and isinstance(info.value, OSError)
        assert isinstance(info.value, petune.InputError)  # as before: except InputError holds
        assert str(info.value) == f"[Errno 2] No such file or directory: '{missing}'"
    with pytest.raises(FileNotFoundError):
        petune.tune(PAPER, tmp_path / "no-spec.json")
    # Bad content stays an InputError.
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    with pytest.raises(petune.InputError):
        petune.problem(bad)


def test_warnings_are_warnings_and_kept_on_the_result():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the paper's design: no warning at all
        r = petune.simulate(petune.examples.paper())
    assert r.warnings == [] and r.certified is True and r.to_dict()["certified"] is True
    # T above T_max: not certified; simulated all the same, with a warning.
    with pytest.warns(petune.PetuneWarning, match="design is not certified") as caught:
        r = petune.simulate(petune.examples.paper().set(T=0.1), trajectories=False)
    assert r.certified is False and r.warnings[0].startswith("design is not certified: ")
    assert issubclass(petune.PetuneWarning, UserWarning)
    assert caught[0].filename == __file__  # stacklevel: the caller's line
    # Table 1's third row: PETM-A thresholds fall below round-off near 13 s.
    low = petune.examples.paper().set(iota_S=0.5, iota_v=0.5, gamma_S=2.5, gamma_v=2.5)
    with pytest.warns(petune.PetuneWarning, match="PETM-A"):
        r = petune.simulate(low, trajectories=False)
    assert any("PETM-A" in w for w in r.warnings)
    assert [w for w in r.warnings if "PETM-A" in w] == r.to_dict()["warnings"]
    # certify=False: no certificate, no certificate warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = petune.simulate(petune.examples.paper().set(T=0.1), certify=False)
    assert r.certified is None and r.warnings == []


def test_tuned_and_pareto_designs_warn_like_simulate(tmp_path):
    # Issue 27, item 3: a tuned design whose PETM-A thresholds fall below
    # round-off (Table 1's third row, kept by a spec that frees only mu1)
    # warned in `petune simulate best.json` only.
    low = petune.examples.paper().set(iota_S=0.5, iota_v=0.5, gamma_S=2.5, gamma_v=2.5)
    spec = {"parameters": [{"name": "mu1", "lower": 2.9, "upper": 3.1}],
            "objective": {"minimize": "events_total"}, "method": "sbplx", "budget": 3}
    with pytest.warns(petune.PetuneWarning, match="below the round-off level") as caught:
        t = petune.tune(low, spec, threads=1)
    assert t.warnings and t.warnings == t.summary["warnings"]
    assert [str(w.message) for w in caught if w.category is petune.PetuneWarning] == t.warnings
    # The same as simulate of the best design says, and the floors named.
    with pytest.warns(petune.PetuneWarning):
        again = petune.simulate(t.best, trajectories=False)
    assert t.warnings == again.warnings
    assert all("iota_S_bar / iota_v_bar" in w for w in t.warnings)
    assert "## Warnings about the best design" in t.report
    # The paper's design tuned for messages: follower 4 (no receivers)
    # broadcasts for free, and says so.
    with pytest.warns(petune.PetuneWarning, match="follower 4 has no receivers"):
        free = petune.tune(petune.examples.paper(), EXAMPLES / "paper" / "tune.json", budget=600,
                           threads=2)
    assert any(w.startswith("follower 4 has no receivers") for w in free.warnings)
    # petune.design() of the paper's example (mu 0.8 at gamma 1): as
    # `petune design` says it.
    with pytest.warns(petune.PetuneWarning, match="gamma_S = 1 1/s"):
        d = petune.design(PAPER, EXAMPLES / "paper" / "design.json")
    assert len(d["warnings"]) == 2
    # A Pareto run's knee, likewise.
    pspec = json.loads((EXAMPLES / "paper" / "pareto.json").read_text())
    pspec["parameters"] = spec["parameters"]
    pspec["budget"] = 16
    with pytest.warns(petune.PetuneWarning, match="knee: PETM-A"):
        r = petune.pareto(low, pspec, threads=1)
    assert r.warnings and all(w.startswith("knee: ") for w in r.warnings)


def shared_spec(budget):
    # Two parameters shared by every follower (docs/library.md's spec).
    return {"parameters": [{"name": "iota_psi", "lower": 0.1, "upper": 10, "scale": "log"},
                           {"name": "gamma_psi", "lower": 0.1, "upper": 3}],
            "objective": {"minimize": "messages", "constraints": ["convergence_time <= baseline"]},
            "method": {"name": "sbplx"}, "budget": budget}


def test_tune_history_best_params_and_dataframe(monkeypatch):
    spec = shared_spec(25)
    names = [q["name"] for q in spec["parameters"]]
    t = petune.tune(petune.examples.paper(), spec, threads=1)
    h = t.history
    assert [row["index"] for row in h] == list(range(25))
    assert set(t.best_params) == set(names) == set(t.param_names)
    best = h[t.summary["best_index"]]
    assert best["params"] == t.best_params
    assert best["metrics"]["messages"] == t.summary["best_metrics"]["messages"]
    assert best["feasible"] == t.summary["best_feasible"]
    assert best["objective"] == pytest.approx(t.summary["best_objective"], rel=1e-12)
    for row in h:
        for q in spec["parameters"]:
            assert q["lower"] - 1e-9 <= row["params"][q["name"]] <= q["upper"] + 1e-9
        assert row["status"] in ("ok", "not_converged", "uncertified", "diverged", "invalid",
                                 "out_of_scope")
    # The best design simulates to its parameters' metrics.
    assert petune.simulate(t.best, trajectories=False).messages == best["metrics"]["messages"]
    # pandas, when present: one row per evaluation, history.csv's columns.
    pandas = pytest.importorskip("pandas")
    df = t.trials_dataframe()
    assert isinstance(df, pandas.DataFrame) and len(df) == 25
    assert {"index", "status", "feasible", "objective", "messages", *names} <= set(df.columns)
    assert df.loc[t.summary["best_index"], names[0]] == t.best_params[names[0]]
    assert t.to_pandas().equals(df)
    monkeypatch.setitem(sys.modules, "pandas", None)  # pandas absent
    with pytest.raises(ImportError, match="python3-pandas"):
        t.to_pandas()


def test_pareto_history():
    spec = json.loads((EXAMPLES / "paper" / "pareto.json").read_text())
    spec["budget"] = 120
    r = petune.pareto(petune.examples.paper(), spec, threads=2)
    h = r.history
    assert len(h) == r.summary["evaluations"] and r.objective_names == r.front["objectives"]
    assert [row["index"] for row in h] == list(range(len(h)))
    for point in r.points:  # a front point is an evaluation of the history
        row = h[point["id"]]
        assert row["feasible"]
        for name in r.objective_names:
            assert row["objectives"][name] == pytest.approx(point["objectives"][name])
    pytest.importorskip("pandas")
    df = r.to_pandas()
    assert len(df) == len(h) and set(r.objective_names) <= set(df.columns)


def test_progress_gets_the_parameters():
    calls = []
    spec = shared_spec(12)
    names = {q["name"] for q in spec["parameters"]}
    t = petune.tune(petune.examples.paper(), spec, threads=1, progress=calls.append)
    for c in calls:  # the old keys stay
        assert {"done", "budget", "replayed", "best_objective", "best_feasible", "elapsed",
                "eta"} <= set(c)
        assert set(c["params"]) == names and c["status"]
    assert [c["index"] for c in calls] == list(range(12))
    assert [c["params"] for c in calls] == [row["params"] for row in t.history]
    assert calls[-1]["best_params"] == t.best_params
    assert calls[-1]["best_index"] == t.summary["best_index"]


def test_problem_accessors_repr_and_docstrings():
    import inspect
    import pydoc
    p = petune.examples.paper()
    doc = json.loads(PAPER.read_text())
    assert repr(p) == "Problem(4 followers, nv=2, T=0.01, horizon=15)"
    assert len(p) == p.n_followers == p.followers == 4
    f = p.follower(1)
    assert isinstance(f, petune.Follower) and f.index == 1 and f.number == 2
    assert np.array_equal(f.A, doc["system"]["followers"][1]["A"])
    assert f.B.shape == (2, 1) and f.D.shape == (1, 1) and f.E.shape == (2, 2)
    assert f.design["K"].shape == (1, 2) and f.design["L"].shape == (2, 1)
    assert p.follower(-1).number == 4 and [g.number for g in p] == [1, 2, 3, 4]
    with pytest.raises(IndexError):
        p.follower(4)
    assert np.array_equal(p.S, [[0, 1], [-1, 0]]) and p.nv == 2
    assert np.allclose(p.v0, doc["system"]["leader"]["v0"])
    assert p.leader_to == [1] and p.edges == [(1, 2), (1, 3), (2, 4), (3, 4)]
    assert p.T == 0.01 and p.horizon == 15
    assert p.set(T=0.02).T == 0.02
    # Every public name has a docstring of its own; help() shows the arguments.
    for name in petune.__all__:
        obj = getattr(petune, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
    assert "progress" in inspect.signature(petune.tune).parameters
    assert "Dm" in inspect.signature(petune.from_state_space).parameters
    text = pydoc.render_doc(petune.Problem)
    for word in ("follower(", "n_followers", "leader_to", "set(", "to_dict("):
        assert word in text, word
    assert "leader" in petune.Problem.__doc__
