#!/usr/bin/env python3
"""report.html in a real browser: headless Chromium driven by Selenium opens,
from file://, the report of a pareto run (the main job's spec on a small
budget), of a tune run and of a simulate run into a hostile directory name,
and checks what a user sees against the run's own files (read here with the
csv and json modules): the front zoomed to the reference box, the tooltip of
a hovered point (id, objectives, parameters = front.csv's row), the detail
panel of a clicked point (the export command, the per-follower trigger
counts = front.json's), two points pinned side by side, the tune's progress
and designs; no console error, no request but the page itself. Screenshots
under --out. Exit status 77 (ctest: skipped) when chromium, chromium-driver
or python3-selenium is missing, saying which.

    test_report_browser.py --petune build/cli/petune --source . --out DIR
"""
import argparse
import csv
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import time

SKIP = 77


def skip(why):
    print(f"report_browser: SKIPPED: {why}")
    sys.exit(SKIP)


try:
    from selenium import webdriver
    from selenium.common.exceptions import NoAlertPresentException
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait
except ImportError as e:
    skip(f"python3-selenium is not installed ({e}); scripts/install-deps.sh installs it")

FAILURES = []


def check(condition, what):
    if not condition:
        FAILURES.append(what)
        print(f"FAIL: {what}")


def close(a, b, rel=2e-5):
    return abs(float(a) - float(b)) <= rel * max(1.0, abs(float(b)))


def run(cmd, timeout=120):
    t0 = time.monotonic()
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=timeout)
    if r.returncode not in (0, 1):
        print(r.stdout)
        sys.exit(f"report_browser: {' '.join(cmd)} failed with status {r.returncode}")
    return r.stdout, time.monotonic() - t0


def browser():
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver") or (
        "/usr/bin/chromedriver" if os.path.exists("/usr/bin/chromedriver") else None)
    if chromium is None:
        skip("chromium is not installed; scripts/install-deps.sh installs it")
    if driver is None:
        skip("chromedriver is not installed (Debian: chromium-driver); "
             "scripts/install-deps.sh installs it")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              "--window-size=1400,1000", "--no-first-run", "--disable-extensions",
              "--disable-background-networking", "--disable-sync",
              "--disable-component-update", "--disable-default-apps"):
        options.add_argument(a)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL", "performance": "ALL"})
    d = webdriver.Chrome(service=Service(executable_path=driver), options=options)
    d.set_page_load_timeout(30)
    d.set_script_timeout(10)
    return d


def open_page(d, page):
    d.get_log("performance")  # what came before this page
    d.get(page.resolve().as_uri())
    WebDriverWait(d, 20).until(
        lambda drv: drv.execute_script("return document.body.dataset.ready === 'true'"))
    errors = [e for e in d.get_log("browser") if e.get("level") == "SEVERE"]
    check(not errors, f"{page}: console errors: {errors}")
    # No request but the page itself: every request the browser logged is
    # for the file, and the page fetched no resource.
    urls = []
    for entry in d.get_log("performance"):
        message = json.loads(entry["message"])["message"]
        if message.get("method") == "Network.requestWillBeSent":
            urls.append(message["params"]["request"]["url"])
    check(all(u == page.resolve().as_uri() for u in urls), f"{page}: requests {urls}")
    resources = d.execute_script("return performance.getEntriesByType('resource').length")
    check(resources == 0, f"{page}: {resources} resources fetched")


def text(d, css, within=None):
    node = (within or d).find_element(By.CSS_SELECTOR, css)
    return node.get_attribute("textContent")


def kv_rows(node):
    """data-key -> value text of the key/value tables inside `node` (one
    round trip: the page is read as it stands)."""
    return node.parent.execute_script("""
      const out = {};
      for (const row of arguments[0].querySelectorAll('tr[data-key]'))
        out[row.dataset.key] = row.querySelector('td').textContent;
      return out;""", node)


def cells(d, css):
    """(data-channel, data-follower) -> text of the cells `css` selects, and
    the same of the raster paths' data-count."""
    return d.execute_script("""
      const out = {};
      for (const c of document.querySelectorAll(arguments[0]))
        out[c.dataset.channel + ' ' + c.dataset.follower] = c.textContent || c.dataset.count;
      return out;""", css)


def pareto_page(d, run_dir, shots):
    page = run_dir / "report.html"
    front = json.loads((run_dir / "front.json").read_text())
    with open(run_dir / "front.csv", newline="") as f:
        rows = {int(r["id"]): r for r in csv.DictReader(f)}
    open_page(d, page)
    check(len(front["points"]) > 1, f"the front has {len(front['points'])} points")
    names = front["objectives"]

    # Zoomed to the reference box by default.
    svg = d.find_element(By.ID, "front-plot")
    box = [float(svg.get_attribute(a)) for a in ("data-x-min", "data-x-max", "data-y-min", "data-y-max")]
    ref = front["reference"]
    check(box[1] == ref[0] and box[3] == ref[1] and box[0] == 0 and box[2] == 0,
          f"the front's view {box} is not the reference box (0, 0)-({ref[0]}, {ref[1]})")
    circles = d.find_elements(By.CSS_SELECTOR, "#front-plot circle.front-point")
    check(sorted(int(c.get_attribute("data-id")) for c in circles) == sorted(rows),
          "the drawn points are not front.csv's ids")
    knee = d.find_elements(By.CSS_SELECTOR, "#front-plot [data-role=knee]")
    check(len(knee) == 1 and int(knee[0].get_attribute("data-id")) == front["knee"],
          "the knee is not marked as front.json's")
    check(len(d.find_elements(By.CSS_SELECTOR, "#front-plot [data-role=start]")) == 1,
          "the starting design is not marked")
    # The hypervolume, with the tied stage's end marked.
    tied = [s for s in front["stages"] if s["name"] == "tied"]
    if tied and tied[0]["end"] < front["evaluations"]:
        marks = d.find_elements(By.CSS_SELECTOR, "#hv-plot [data-stage=tied]")
        check(len(marks) == 1 and int(marks[0].get_attribute("data-end")) == tied[0]["end"],
              "the tied stage's end is not marked on the hypervolume")
    check(len(d.find_elements(By.CSS_SELECTOR, "#hv-plot path.series")) == 1,
          "no hypervolume curve")

    # Points whose centre is their own (not under a neighbour): hover, click.
    visible = d.execute_script("""
      return Array.from(document.querySelectorAll('#front-plot circle.front-point')).filter(c => {
        const r = c.getBoundingClientRect();
        return document.elementFromPoint(r.x + r.width / 2, r.y + r.height / 2) === c;
      }).map(c => Number(c.dataset.id));""")
    check(len(visible) >= 2, f"fewer than two points can be hovered: {visible}")
    targets = [front["knee"]] if front["knee"] in visible else []
    targets += [i for i in visible if i not in targets][: 2 - len(targets)]
    for pid in targets:
        circle = d.find_element(By.CSS_SELECTOR, f"#front-plot circle[data-id='{pid}']")
        d.execute_script("arguments[0].scrollIntoView({block: 'center'})", circle)
        ActionChains(d).move_to_element(circle).perform()
        tip = d.find_element(By.ID, "tooltip")
        WebDriverWait(d, 5).until(lambda drv: tip.get_attribute("hidden") is None)
        values = kv_rows(tip)
        row = rows[pid]
        check(values.get("id") == str(pid), f"tooltip of #{pid} names {values.get('id')}")
        for n in names:
            check(close(values[n], row[n]), f"tooltip of #{pid}: {n} {values[n]} != front.csv {row[n]}")
        parameters = [k for k in front["points"][0]["parameters"]]
        check(len(parameters) > 0 and all(k in values for k in parameters),
              f"tooltip of #{pid} lacks parameters")
        for k in parameters:
            check(close(values[k], row[k]), f"tooltip of #{pid}: {k} {values[k]} != front.csv {row[k]}")
        if pid == targets[0]:
            d.save_screenshot(str(shots / "pareto-hover.png"))

        circle.click()
        detail = d.find_element(By.ID, "detail")
        WebDriverWait(d, 5).until(lambda drv: detail.get_attribute("data-id") == str(pid))
        command = text(d, "#export-command")
        check(command == f"petune export {run_dir} --pick {pid}",
              f"export command of #{pid}: {command!r}")
        point = next(p for p in front["points"] if p["id"] == pid)
        for i in range(1, 5):
            for channel, key in (("PETM-A", "a"), ("PETM-B", "b")):
                cell = text(d, f"#detail table.counts td[data-channel='{channel}'][data-follower='{i}']")
                want = point["metrics"][f"events_{key}.{i}"]
                check(float(cell) == want, f"#{pid} {channel} follower {i}: {cell} != front.json {want}")
            raster = d.find_element(By.CSS_SELECTOR,
                                    f"#detail-events path[data-channel='PETM-A'][data-follower='{i}']")
            check(int(raster.get_attribute("data-count")) == point["metrics"][f"events_a.{i}"],
                  f"#{pid}: the PETM-A raster of follower {i} has {raster.get_attribute('data-count')} triggers")
        objectives = kv_rows(detail.find_element(By.CSS_SELECTOR, "table.objectives"))
        check(close(objectives["messages"], rows[pid]["messages"]),
              f"#{pid}: the panel's messages {objectives['messages']} != front.csv {rows[pid]['messages']}")
        check(len(d.find_elements(By.CSS_SELECTOR, "#detail-errors path.series")) == 4,
              f"#{pid}: no error trajectory per follower")
        d.find_element(By.ID, "pin").click()
    d.save_screenshot(str(shots / "pareto-detail.png"))

    # The pinned comparison: both points, side by side, with front.csv's numbers.
    pinned = [int(h.get_attribute("data-pinned-id"))
              for h in d.find_elements(By.CSS_SELECTOR, "#compare th[data-pinned-id]")]
    check(pinned == targets, f"pinned {pinned}, expected {targets}")
    for pid in targets:
        cell = text(d, f"#compare tr[data-key='messages'] td[data-pinned-id='{pid}']")
        check(close(cell, rows[pid]["messages"]), f"pinned #{pid}: messages {cell}")
    compare = d.find_element(By.ID, "compare")
    d.execute_script("arguments[0].scrollIntoView()", compare)
    d.save_screenshot(str(shots / "pareto-pinned.png"))

    # Every evaluated point: as many dots as evaluations.csv has rows that
    # ended ok, the feasible ones apart.
    with open(run_dir / "evaluations.csv", newline="") as f:
        evaluations = list(csv.DictReader(f))
    check(len(evaluations) == front["evaluations"], "evaluations.csv has every evaluation")
    d.find_element(By.ID, "show-evaluated").click()
    dots = {p.get_attribute("class"): p.get_attribute("d").count("M")
            for p in d.find_elements(By.CSS_SELECTOR, "#front-plot path[data-role=evaluated]")}
    ok = [r for r in evaluations if r["status"] == "ok"]
    check(dots.get("evaluated feasible") == sum(r["feasible"] == "1" for r in ok) and
          dots.get("evaluated infeasible") == sum(r["feasible"] == "0" for r in ok),
          f"evaluated points drawn {dots}, evaluations.csv has {len(ok)} ok")

    # Zoom out to every point and back to the reference box.
    d.find_element(By.ID, "zoom-all").click()
    d.find_element(By.ID, "zoom-reference").click()
    svg = d.find_element(By.ID, "front-plot")
    check(float(svg.get_attribute("data-x-max")) == ref[0] and
          float(svg.get_attribute("data-y-max")) == ref[1], "zoom back to the reference box")
    every_detail_panel(d, run_dir)
    d.execute_script("window.scrollTo(0, 0)")
    d.save_screenshot(str(shots / "pareto.png"))
    errors = [e for e in d.get_log("browser") if e.get("level") == "SEVERE"]
    check(not errors, f"console errors after hovering, clicking, pinning, zooming: {errors}")
    check(text(d, "#provenance tr[data-key='seed'] td") == str(front["seed"]), "provenance: seed")
    check(text(d, "#provenance tr[data-key='spec hash'] td") == front["spec_hash"],
          "provenance: spec hash")


def every_detail_panel(d, run_dir):
    """Every front point's detail panel: its export command, trigger counts
    (front.json's) and rasters. Clicked by an event on the point itself: a
    neighbour drawn over it would take a real click."""
    front = json.loads((run_dir / "front.json").read_text())
    for point in front["points"]:
        pid = point["id"]
        circle = d.find_element(By.CSS_SELECTOR, f"#front-plot circle[data-id='{pid}']")
        d.execute_script("arguments[0].dispatchEvent(new MouseEvent('click', {bubbles: true}))",
                         circle)
        detail = d.find_element(By.ID, "detail")
        check(detail.get_attribute("data-id") == str(pid), f"no detail panel for #{pid}")
        check(text(d, "#export-command") == f"petune export {run_dir} --pick {pid}",
              f"#{pid}: export command")
        followers = len([k for k in point["metrics"] if k.startswith("events_a.")])
        counts = cells(d, "#detail table.counts td[data-channel]")
        rasters = cells(d, "#detail-events path[data-channel]")
        for i in range(1, followers + 1):
            for channel, key in (("PETM-A", "a"), ("PETM-B", "b"), ("PETM-C", "c")):
                want = point["metrics"][f"events_{key}.{i}"]
                cell = counts.get(f"{channel} {i}")
                check(cell is not None and float(cell) == want,
                      f"#{pid} {channel} follower {i}: {cell} != {want}")
                if want > 0:
                    drawn = rasters.get(f"{channel} {i}")
                    check(drawn is not None and int(drawn) == want,
                          f"#{pid}: {channel} raster of follower {i}: {drawn} != {want}")
        check(len(d.find_elements(By.CSS_SELECTOR, "#detail-errors path.series")) == followers,
              f"#{pid}: an error trajectory per follower")
    return len(front["points"])


def tune_page(d, run_dir, shots):
    summary = json.loads((run_dir / "summary.json").read_text())
    with open(run_dir / "history.csv", newline="") as f:
        history = list(csv.DictReader(f))
    open_page(d, run_dir / "report.html")
    dots = d.find_elements(By.CSS_SELECTOR, "#progress-plot circle.eval")
    check(len(dots) == len([r for r in history if r["objective"] not in ("nan", "")]),
          f"{len(dots)} evaluations drawn of {len(history)}")
    constraints = [k for k in history[0] if k[0] == "g" and k[1:].isdigit()]
    feasible = [float(r["objective"]) for r in history
                if r["status"] == "ok" and all(float(r[g]) <= 0 for g in constraints)]
    best = float(d.find_element(By.CSS_SELECTOR, "#progress-plot path.best-so-far")
                 .get_attribute("data-best"))
    check(close(best, min(feasible)), f"best so far {best} != history.csv's {min(feasible)}")
    check(close(best, summary["best_objective"]), "best so far is not summary.json's")
    for side, metrics in (("start", summary["baseline_metrics"]), ("best", summary["best_metrics"])):
        values = kv_rows(d.find_element(By.CSS_SELECTOR, f"#{side} table.metrics"))
        check(close(values["messages"], metrics["messages"]), f"{side}: messages {values['messages']}")
        for i in range(1, 5):
            cell = text(d, f"#{side} table.counts td[data-channel='PETM-B'][data-follower='{i}']")
            check(float(cell) == metrics[f"events_b.{i}"], f"{side}: PETM-B {i} {cell}")
    # Hovering an evaluation shows its objective and status (history.csv's).
    hoverable = d.execute_script("""
      // Inside the frame (a clipped value sits on its edge), on top.
      const f = document.querySelector('#progress-plot rect.frame').getBoundingClientRect();
      return Array.from(document.querySelectorAll('#progress-plot circle.eval')).filter(c => {
        const r = c.getBoundingClientRect(), x = r.x + r.width / 2, y = r.y + r.height / 2;
        return x > f.left + 4 && x < f.right - 4 && y > f.top + 4 && y < f.bottom - 4 &&
               document.elementFromPoint(x, y) === c;
      }).map(c => c.dataset.index);""")
    check(len(hoverable) > 0, "no evaluation can be hovered")
    last = next(r for r in history if r["index"] == hoverable[-1])
    dot = d.find_element(By.CSS_SELECTOR, f"#progress-plot circle[data-index='{last['index']}']")
    d.execute_script("arguments[0].scrollIntoView({block: 'center'})", dot)
    ActionChains(d).move_to_element(dot).perform()
    tip = d.find_element(By.ID, "tooltip")
    WebDriverWait(d, 5).until(lambda drv: tip.get_attribute("hidden") is None)
    values = kv_rows(tip)
    check(values.get("status") == last["status"] and close(values["objective"], last["objective"]),
          f"tooltip of evaluation {last['index']}: {values}")
    d.save_screenshot(str(shots / "tune.png"))


def robustness_page(d, run_dir, shots):
    study = json.loads((run_dir / "robustness.json").read_text())
    with open(run_dir / "scenarios.csv", newline="") as f:
        scenarios = list(csv.DictReader(f))
    open_page(d, run_dir / "report.html")
    # The histogram counts every scenario with a value, each once.
    bars = d.find_elements(By.CSS_SELECTOR, "#hist-messages rect.bar")
    defined = [r for r in scenarios if r["messages"] not in ("nan", "")]
    check(sum(int(b.get_attribute("data-count")) for b in bars) == len(defined),
          "the messages histogram does not count every scenario once")
    rows = d.find_elements(By.CSS_SELECTOR, "#quantiles tr[data-key]")
    check(sorted(r.get_attribute("data-key") for r in rows) == sorted(study["metrics"]),
          "the quantile table's metrics are not robustness.json's")
    median = text(d, "#quantiles tr[data-key='messages'] td[data-level='0.5']")
    want = study["metrics"]["messages"]["quantiles"]["0.5"]
    check(close(median, want), f"median messages {median} != robustness.json's {want}")
    failing = d.find_elements(By.CSS_SELECTOR, "#failing li")
    want = [r["scenario"] for r in scenarios if r["status"] != "ok"]
    check([f.get_attribute("data-scenario") for f in failing] == want,
          f"failing scenarios listed {len(failing)}, scenarios.csv has {len(want)}")
    d.save_screenshot(str(shots / "robustness.png"))


def hostile_page(d, run_dir, shots):
    open_page(d, run_dir / "report.html")
    try:
        alert = d.switch_to.alert
        check(False, f"the hostile name ran a script: alert {alert.text!r}")
        alert.dismiss()
    except NoAlertPresentException:
        pass
    check(text(d, "h1") == f"petune simulate: {run_dir}", f"title {text(d, 'h1')!r}")
    check(not d.find_elements(By.CSS_SELECTOR, "img"), "the hostile name made an element")
    check(len(d.find_elements(By.CSS_SELECTOR, "#events-raster path.events")) >= 8, "no raster")
    d.save_screenshot(str(shots / "simulate.png"))


def main():
    a = argparse.ArgumentParser()
    a.add_argument("--petune", required=True)
    a.add_argument("--source", required=True)
    a.add_argument("--out", required=True)
    a.add_argument("--pareto", help="check only this pareto directory's report (e.g. the main job's)")
    args = a.parse_args()
    if args.pareto:
        d = browser()
        try:
            open_page(d, pathlib.Path(args.pareto) / "report.html")
            print(f"{every_detail_panel(d, pathlib.Path(args.pareto).resolve())} detail panels checked")
        finally:
            d.quit()
        print("report_browser: ok" if not FAILURES else f"report_browser: {len(FAILURES)} failures")
        return 1 if FAILURES else 0
    out = pathlib.Path(args.out).resolve()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    example = pathlib.Path(args.source) / "examples" / "paper"
    t0 = time.monotonic()
    d = browser()
    print(f"chromium started: {time.monotonic() - t0:.1f} s")
    try:
        pareto = out / "pareto"
        log, seconds = run([args.petune, "pareto", str(example / "problem.json"), "--spec",
                            str(example / "pareto.json"), "--budget", "400", "--threads", "2",
                            "--out", str(pareto)])
        print(f"pareto (budget 400) with its report: {seconds:.1f} s; report.html "
              f"{(pareto / 'report.html').stat().st_size / 1024:.0f} KB")
        tune = out / "tune"
        run([args.petune, "tune", str(example / "problem.json"), "--spec",
             str(example / "tune.json"), "--budget", "60", "--out", str(tune)])
        robust = out / "robustness"
        run([args.petune, "robustness", str(example / "problem.json"), "--scenarios",
             str(example / "robust.json"), "--count", "24", "--set", "loss_b=0.3",
             "--threads", "2", "--out", str(robust)])
        hostile = out / "sim <img src=x onerror=alert(1)> '&\""
        run([args.petune, "simulate", str(example / "problem.json"), "--out", str(hostile)])
        t0 = time.monotonic()
        for page, run_dir in ((pareto_page, pareto), (tune_page, tune),
                              (robustness_page, robust), (hostile_page, hostile)):
            page(d, run_dir, out)
            print(f"{page.__name__}: {time.monotonic() - t0:.1f} s")
            t0 = time.monotonic()
    finally:
        d.quit()
    print(f"screenshots: {out}/*.png")
    if FAILURES:
        print(f"report_browser: {len(FAILURES)} failures")
        return 1
    print("report_browser: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
