"""Open a Snakemake report in headless Chromium, click through it, and save what a reader sees.

    python tests/report/browse_report.py report.html OUTDIR "Figures>5a: accuracy#1" "Figures>9: grasping#0"

Each argument after OUTDIR is one view: the report is loaded afresh, then the texts separated by ``>``
are clicked in turn (the visible element whose text starts with it; ``TEXT#N`` clicks the N-th button
of that row instead: in a category's list, ``#0`` is the eye, which shows the figure, and ``#1`` the
info button, which shows the caption). Each view is written as ``OUTDIR/view<i>.png`` (a screenshot,
1400 px wide, as tall as the page up to 4000 px) and ``OUTDIR/view<i>.txt`` (the page's visible text,
to check a caption without looking). Prints one line per click and exits 1 when a text is not found.

Needs ``chromium`` on PATH (Debian: ``apt-get install chromium``) and the ``websockets`` package (in
environment.txt); talks to the browser over the DevTools protocol on a free local port. Not part of
the test suite: a tool for looking at the report as a reader would.
"""

from __future__ import annotations

import argparse
import asyncio
import base64
import json
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import websockets

WIDTH, MAX_HEIGHT = 1400, 4000

# Click the visible element whose text starts with `t` (the innermost such one), or, with `nth`, the
# nth button (a[type=button]) of the nearest enclosing row that has that many.
CLICK_JS = """(() => { const t = %s; const nth = %s;
  const els = [...document.querySelectorAll('a, button, li, span, div, td, tr')]
    .filter(e => e.offsetParent !== null && e.textContent.trim().startsWith(t));
  if (!els.length) return 'not found: ' + t;
  let el = els.find(e => !els.some(o => o !== e && e.contains(o))) || els[0];
  if (nth !== '') {
    let row = el;
    while (row && row.querySelectorAll('a[type=button]').length <= +nth) row = row.parentElement;
    if (!row) return 'not found: button ' + nth + ' near ' + t;
    el = row.querySelectorAll('a[type=button]')[+nth];
  }
  el.dispatchEvent(new MouseEvent('click', {bubbles: true, cancelable: true, view: window}));
  return 'clicked ' + el.tagName + ' ' + (el.textContent.trim().slice(0, 60) || '(button ' + nth + ')'); })()"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class DevTools:
    """The few DevTools calls needed, over one page's websocket."""

    def __init__(self, ws):
        self.ws, self.n = ws, 0

    async def call(self, method: str, **params) -> dict:
        self.n += 1
        await self.ws.send(json.dumps({"id": self.n, "method": method, "params": params}))
        while True:
            msg = json.loads(await self.ws.recv())
            if msg.get("id") == self.n:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    async def evaluate(self, expression: str):
        return (await self.call("Runtime.evaluate", expression=expression, returnByValue=True))["result"].get("value")

    async def size(self, height: int) -> None:
        await self.call("Emulation.setDeviceMetricsOverride", width=WIDTH, height=height, deviceScaleFactor=1,
                        mobile=False)


async def browse(report: Path, outdir: Path, views: list[str], settle_s: float = 3.0) -> bool:
    """Write ``outdir/view<i>.png`` and ``.txt`` for every view; False when a click found nothing."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
    if chromium is None:
        raise SystemExit("browse_report: no chromium on PATH (apt-get install chromium)")
    outdir.mkdir(parents=True, exist_ok=True)
    port, profile = _free_port(), tempfile.mkdtemp(prefix="browse-report-")
    proc = subprocess.Popen([chromium, "--headless=new", "--no-sandbox", "--disable-gpu",
                             f"--remote-debugging-port={port}",
                             f"--user-data-dir={profile}", f"--window-size={WIDTH},1000", "about:blank"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    ok = True
    try:
        for _ in range(120):
            try:
                tabs = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json", timeout=2))
                page = next(t for t in tabs if t["type"] == "page")
                break
            except (OSError, StopIteration):
                time.sleep(0.5)
        else:
            raise SystemExit("browse_report: chromium did not answer on its DevTools port")
        async with websockets.connect(page["webSocketDebuggerUrl"], max_size=2**28) as ws:
            dt = DevTools(ws)
            for i, view in enumerate(views):
                await dt.size(1000)
                await dt.call("Page.navigate", url="about:blank")  # a fresh load, not a same-page '#' jump
                await asyncio.sleep(0.5)
                await dt.call("Page.navigate", url=report.resolve().as_uri())
                await asyncio.sleep(settle_s)
                for step in [s for s in view.split(">") if s]:
                    text, _, nth = step.partition("#")
                    result = await dt.evaluate(CLICK_JS % (json.dumps(text), json.dumps(nth)))
                    print(f"view {i} [{view}]: {result}")
                    ok &= not str(result).startswith("not found")
                    await asyncio.sleep(settle_s / 2)
                height = min(int(await dt.evaluate("Math.max(document.body.scrollHeight, 1000)")), MAX_HEIGHT)
                await dt.size(height)
                await asyncio.sleep(0.5)
                shot = await dt.call("Page.captureScreenshot", format="png")
                (outdir / f"view{i}.png").write_bytes(base64.b64decode(shot["data"]))
                (outdir / f"view{i}.txt").write_text(await dt.evaluate("document.body.innerText"))
                print(f"view {i}: wrote {outdir / f'view{i}.png'} ({WIDTH}x{height})")
    finally:
        proc.terminate()
        proc.wait(timeout=30)
        shutil.rmtree(profile, ignore_errors=True)
    return ok


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("report", type=Path, help="the report.html of snakemake --report")
    ap.add_argument("outdir", type=Path, help="where the screenshots and texts go")
    ap.add_argument("views", nargs="*", default=[""], help="click paths, e.g. 'Figures>5a: accuracy#1'")
    ap.add_argument("--settle-s", type=float, default=3.0, help="wait after loading (half of it after a click)")
    args = ap.parse_args(argv)
    return 0 if asyncio.run(browse(args.report, args.outdir, args.views, args.settle_s)) else 1


if __name__ == "__main__":
    sys.exit(main())
