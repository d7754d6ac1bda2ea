"""Headless Chromium for the report tests: load a page, let its scripts run, read back what happened.

A probe script is put at the top of a copy of the page. It records script errors, rejected promises,
``console.error`` calls and ``alert`` calls. After the page has loaded it reads what the tests check (the
summary table's and the people table's headers and cells, the sections, whether each figure drew its SVG,
its traces as plotly holds them, with the values of short ones, and the points it drew; the rows of the
tables of difficulty bins and of worlds where planners disagree), sorts the trial table by sim time and filters
it for "collision", and writes all of it as JSON into a ``<pre id="lpbench-probe">`` element;
``--dump-dom`` then returns the DOM with it. A trial page gets a probe of its own (:data:`TRIAL_PROBE`), which
drives the page's ``window.lpbenchTrial`` and reads back what it drew.
"""

from __future__ import annotations

import html
import json
import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NoReturn

import pytest

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync", "--hide-scrollbars")
VIRTUAL_TIME_MS = 15000
TIMEOUT_S = 900
"""Wall seconds one Chromium run may take (some 5 s here): only a hang reaches it, however loaded the machine."""

WATCH = """  var seen = [];
  window.addEventListener("error", function (e) { seen.push("error: " + e.message); });
  window.addEventListener("unhandledrejection", function (e) { seen.push("rejection: " + e.reason); });
  var consoleError = console.error;
  console.error = function () {
    seen.push("console.error: " + Array.from(arguments).join(" "));
    consoleError.apply(console, arguments);
  };
  window.alert = function (m) { seen.push("alert: " + m); };
"""
"""Probe code that collects into ``seen`` every script error, rejected promise, ``console.error`` and ``alert``."""

PROBE = "<script>\n(function () {\n" + WATCH + """  window.addEventListener("load", function () { setTimeout(function () {
    var texts = function (selector) {
      return Array.from(document.querySelectorAll(selector)).map(function (e) { return e.textContent.trim(); });
    };
    var figures = {};
    document.querySelectorAll("[data-figure]").forEach(function (holder) {
      var div = document.getElementById(holder.dataset.figure);
      figures[holder.dataset.figure] = {
        svg: !!(div && div.querySelector(".main-svg")), text: div ? div.textContent : "",
        traces: (div && div._fullData || []).map(function (t) {
          return { name: t.name, visible: t.visible, mode: t.mode || "", points: t.x ? t.x.length : 0,
                   y: t.y && t.y.length <= 20 ? Array.from(t.y) : null };
        }),
        drawnPoints: div ? div.querySelectorAll(".scatterlayer .trace .point").length : 0,
        legend: div ? Array.from(div.querySelectorAll(".legendtext")).map(function (e) { return e.textContent; }) : [],
        colorbar: !!(div && div.querySelector(".colorbar"))
      };
    });
    var summaryText = document.getElementById("summary-table").innerText;
    var peopleTable = document.getElementById("people-table");
    var people = peopleTable && {
      scenarios: texts("#people-table tbody th[scope=row] .label"),
      metrics: texts("#people-table th.metric .label"),
      planners: texts("#people-table th.planner"),
      cells: texts("#people-table tbody td"),
      best: texts("#people-table td.best")
    };
    var bySimTime = Array.from(document.querySelectorAll("#trials thead th"))
      .find(function (h) { return h.textContent.trim() === "sim_time_s"; });
    bySimTime.click();
    var shortest = document.querySelector("#trials tbody tr").cells[0].textContent;
    var filter = document.getElementById("trial-filter");
    filter.value = "collision";
    filter.dispatchEvent(new Event("input"));
    var filtered = Array.from(document.querySelectorAll("#trials tbody tr")).filter(function (r) { return !r.hidden; });
    var probe = document.createElement("pre");
    probe.id = "lpbench-probe";
    probe.textContent = JSON.stringify({
      errors: seen,
      scenarios: texts("#summary-table tbody th[scope=row] .label"),
      metrics: texts("#summary-table th.metric .label"),
      planners: texts("#summary-table th.planner"),
      best: texts("#summary-table td.best"),
      significant: texts("#summary-table td.significant"),
      figures: figures,
      trials: document.querySelectorAll("#trials tbody tr").length,
      scripts: Array.from(document.scripts).map(function (s) { return s.textContent.trim(); })
        .filter(function (t) { return t.length < 100; }),
      summaryText: summaryText,
      sections: Array.from(document.querySelectorAll("main > section")).map(function (e) { return e.id; }),
      nav: texts("nav a"),
      people: people,
      bins: Array.from(document.querySelectorAll("#bins-table tbody tr")).map(function (r) {
        return Array.from(r.cells).map(function (c) { return c.textContent.trim(); });
      }),
      disagreements: Array.from(document.querySelectorAll("#disagreement-table tbody tr")).map(function (r) {
        return Array.from(r.cells).map(function (c) { return c.textContent.trim(); });
      }),
      disagreementLinks: Array.from(document.querySelectorAll("#disagreement-table a")).map(function (a) {
        return a.getAttribute("href");
      }),
      trialColumns: texts("#trials thead th"),
      shortest: shortest,
      filtered: filtered.length,
    });
    document.body.appendChild(probe);
  }, 0); });
})();
</script>"""


TRIAL_PROBE = "<script>\n(function () {\n  var times = PROBE_TIMES, sliderTime = PROBE_SLIDER_TIME;\n" + WATCH + """  var texts = function (selector) {
    return Array.from(document.querySelectorAll(selector)).map(function (e) { return e.textContent.trim(); });
  };
  var ink = function (canvas) {  // pixels that are not the white background
    var pixels = canvas.getContext("2d").getImageData(0, 0, canvas.width, canvas.height).data, count = 0;
    for (var i = 0; i < pixels.length; i += 4) {
      if (pixels[i + 3] > 0 && (pixels[i] < 250 || pixels[i + 1] < 250 || pixels[i + 2] < 250)) count += 1;
    }
    return count;
  };
  var report = function (out) {
    out.errors = seen;
    var probe = document.createElement("pre");
    probe.id = "lpbench-probe";
    probe.textContent = JSON.stringify(out);
    document.body.appendChild(probe);
  };
  window.addEventListener("load", function () { setTimeout(function () {
    var api = window.lpbenchTrial, out = { ready: !!api };
    if (!api) { report(out); return; }
    out.range = api.range();
    out.at = times.map(function (t) {
      api.setTime(t);
      return { asked: t, time: api.time(), pose: api.footprintPose(), map: api.map(), charts: api.charts(),
               ink: ink(document.getElementById("map")) };
    });
    var slider = document.getElementById("time");
    slider.value = String(sliderTime);
    slider.dispatchEvent(new Event("input"));
    out.slider = { time: api.time(), pose: api.footprintPose(), map: api.map() };
    var chart = api.charts()[0], canvas = document.querySelector("#chart-" + chart.id + " canvas");
    var rect = canvas.getBoundingClientRect();
    canvas.dispatchEvent(new PointerEvent("pointerdown", { bubbles: true, pointerId: 1, button: 0, buttons: 1,
      clientX: rect.left + (chart.plot.left + chart.plot.right) / 2, clientY: rect.top + chart.plot.top + 10 }));
    window.dispatchEvent(new PointerEvent("pointerup", { bubbles: true, pointerId: 1 }));
    out.clicked = { time: api.time(), plot: chart.plot };
    var select = document.querySelector("#chart-diagnostics select");
    out.diagnostics = {};
    if (select) Array.from(select.options).forEach(function (option) {
      api.selectDiagnostic(option.value);
      var diagnostics = api.charts().filter(function (c) { return c.id === "diagnostics"; })[0];
      out.diagnostics[option.value] = diagnostics.drawn[option.value];
    });
    out.chartInk = Array.from(document.querySelectorAll("#charts canvas")).map(ink);
    out.header = document.querySelector("header").innerText;
    out.key = document.getElementById("trial-key").textContent;
    out.peopleLegend = texts("#people-legend");
    out.peopleCount = texts("#people-count");
    out.plans = texts("#plans li");
    out.events = texts("#event-list tbody tr");
    out.links = Array.from(document.querySelectorAll("[src], [href]")).map(function (e) {
      return e.getAttribute("src") || e.getAttribute("href");
    });
    api.setTime(out.range.start);
    api.play();
    setTimeout(function () {
      out.played = { time: api.time(), playing: api.playing() };
      api.pause();
      report(out);
    }, 1000);
  }, 0); });
})();
</script>"""


PAGE_PROBE = "<script>\n(function () {\n" + WATCH + """  window.addEventListener("load", function () { setTimeout(function () {
    var figures = {};
    document.querySelectorAll("[data-figure]").forEach(function (holder) {
      var div = document.getElementById(holder.dataset.figure);
      figures[holder.dataset.figure] = !!(div && div.querySelector(".main-svg"));
    });
    var out = document.createElement("pre");
    out.id = "lpbench-probe";
    out.textContent = JSON.stringify({errors: seen, figures: figures,
      tables: document.querySelectorAll("table").length, text: document.body.innerText});
    document.body.appendChild(out);
  }, 0); });
})();
</script>"""
"""Probe for any other page lpbench writes (comparison, tuning): script errors, whether each ``data-figure``
holder's plotly figure drew its SVG, the number of tables and the page's text."""


def unavailable(reason: str) -> NoReturn:
    """Skip a test that needs the browser, or fail it in CI (``CI=true``), where the browser tests must run."""
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"CI=true and the report's browser tests cannot run: {reason}", pytrace=False)
    pytest.skip(reason)


def chromium() -> str:
    """The Chromium executable; installed with apt-get when missing (see :func:`unavailable` when impossible)."""
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found:
        return found
    if not shutil.which("apt-get") or os.geteuid() != 0:
        unavailable("headless Chromium is not installed and cannot be installed here (needs apt-get as root)")
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    for command in (["apt-get", "update"], ["apt-get", "install", "-y", "chromium"]):
        done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=900, check=False)
        if done.returncode != 0:
            unavailable(f"could not install Chromium ({' '.join(command)}): {done.stderr.strip()[-300:]}")
    found = shutil.which("chromium")
    if not found:
        unavailable("apt-get installed chromium but no chromium executable is on PATH")
    return found


@dataclass(frozen=True)
class Page:
    """What the probe saw in the loaded page, and the DOM as Chromium serialised it."""

    probe: dict[str, Any]
    dom: str


def _run(binary: str, profile: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([binary, *FLAGS, f"--user-data-dir={profile}", f"--virtual-time-budget={VIRTUAL_TIME_MS}",
                           *args], capture_output=True, text=True, timeout=TIMEOUT_S, check=True)


def load(binary: str, report: Path, work: Path) -> Page:
    """Open a probed copy of ``report`` and return what the probe recorded."""
    return _probed(binary, report, work, PROBE)


def load_page(binary: str, page: Path, work: Path) -> Page:
    """Open a copy of ``page`` with :data:`PAGE_PROBE` and return what it recorded."""
    return _probed(binary, page, work, PAGE_PROBE)


def load_trial(binary: str, page: Path, work: Path, times: list[float], slider_time: float) -> Page:
    """Open a probed copy of a trial ``page``: the probe sets the time to each of ``times`` (s) through the
    page's ``lpbenchTrial`` and records what it drew, moves the slider to ``slider_time``, clicks the middle of
    the first timeline, selects each diagnostic, reads the lists, then plays for a second."""
    probe = TRIAL_PROBE.replace("PROBE_TIMES", json.dumps(times)).replace("PROBE_SLIDER_TIME", json.dumps(slider_time))
    return _probed(binary, page, work, probe)


def _probed(binary: str, page_file: Path, work: Path, probe: str) -> Page:
    """Open a copy of ``page_file`` with ``probe`` at the top of its head; return what the probe recorded."""
    probed = work / f"probed-{page_file.name}"
    page = page_file.read_text(encoding="utf-8")
    probed.write_text(page.replace("<head>", "<head>" + probe, 1), encoding="utf-8")
    dom = _run(binary, work / "profile", "--dump-dom", probed.as_uri()).stdout
    found = re.search(r'<pre id="lpbench-probe">(.*?)</pre>', dom, re.DOTALL)
    assert found, "the probe never reported: the page did not finish loading"
    return Page(json.loads(html.unescape(found.group(1))), dom)


def screenshot(binary: str, report: Path, png: Path, width: int = 1400, height: int = 5000) -> Path:
    """A PNG of the top ``height`` pixels of the rendered report."""
    _run(binary, png.parent / "profile", f"--window-size={width},{height}", f"--screenshot={png}", report.as_uri())
    return png
