"""Open every page of the built book in headless Chromium, as a reader would.

    python tools/browser_check.py                 # checks _build/html, screenshots in _build/screens
    python tools/browser_check.py DIR --screens OUT

A page fails, by name, on:

- raw TeX delimiters in the rendered text (``\\(``, ``\\[``, ``$$``, ``$x$``,
  ``\\begin{``): math that MathJax did not typeset;
- an image that does not load;
- text in an output (cell outputs and glued values) such as ``np.float64(``,
  ``nan``, ``PosixPath(`` or ``Traceback``;
- a broken internal link (a missing file, or a ``#fragment`` that names no
  element of its page);
- a request to any host outside the build. The book must render offline, so
  every http(s) request is intercepted, recorded and failed inside the browser:
  none leaves the machine.

One screenshot per page goes under ``_build/screens/`` (the top of the page, up
to ``--max-height`` pixels). Chromium is Debian's package; when it is missing and
we are root, it is installed with apt-get (``ensure_chromium``). The browser is
driven over the DevTools protocol on a pipe (``--remote-debugging-pipe``), so the
check needs nothing beyond the standard library and BeautifulSoup.
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import re
import select
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import unquote, urlsplit

REPO = Path(__file__).resolve().parent.parent
CANDIDATES = ("chromium", "chromium-browser", "google-chrome")
# Flags for this closed network (env/machines/python.md): without the
# background-networking ones Chromium keeps calling home. The host resolver
# rule makes sure that no name outside the build is even looked up.
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-extensions", "--disable-default-apps", "--mute-audio", "--hide-scrollbars",
         "--host-resolver-rules=MAP * ~NOTFOUND", "--remote-debugging-pipe"]
WIDTH, HEIGHT = 1280, 900
#: What must not appear in an output: a numpy repr, a missing value, an error.
# ... and a Markdown table left as text (its |---| row, which smartquotes turn into dashes).
BAD_OUTPUT = (r"np\.(?:float|int|uint|bool|complex|str)\w*\(|np\.(?:True|False)_|\bnan\b|Traceback|<Figure size|PosixPath\("
              r"|\|\s*(?:-{3,}|\u2014|\u2013)\s*\|")
#: Raw TeX: delimiters or environments that MathJax would have replaced.
RAW_TEX = r"\\\(|\\\)|\\\[|\\\]|\$\$|\\begin\{|(?:^|[^\\\w$])\$[^$\s](?:[^$\n]{0,200}?[^$\s\\])?\$(?!\w)"


def find_chromium() -> str | None:
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


def ensure_chromium() -> str:
    """The path of Chromium; installs Debian's package with apt-get when it is missing."""
    path = find_chromium()
    if path:
        return path
    if os.geteuid() != 0:
        raise SystemExit("Chromium is not installed and we are not root: run "
                         "`sudo apt-get install chromium` and try again.")
    print("browser check: installing Debian's chromium with apt-get ...", flush=True)
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    t0 = time.perf_counter()
    subprocess.run(["apt-get", "update", "-qq"], check=True, env=env)
    subprocess.run(["apt-get", "install", "-y", "-qq", "--no-install-recommends", "chromium"],
                   check=True, env=env, stdout=subprocess.DEVNULL)
    print(f"browser check: chromium installed in {time.perf_counter() - t0:.0f} s", flush=True)
    path = find_chromium()
    if not path:
        raise SystemExit("apt-get installed chromium but no chromium binary is on PATH")
    return path


class Browser:
    """Chromium with the DevTools protocol on a pipe: JSON messages ended by NUL."""

    def __init__(self, binary: str):
        self.profile = tempfile.mkdtemp(prefix="hirl-chromium-")
        to_child_r, self._w = os.pipe()
        self._r, from_child_w = os.pipe()

        def fds():  # Chromium reads commands on fd 3 and writes replies on fd 4
            r, w = os.dup(to_child_r), os.dup(from_child_w)   # above 4, so neither dup2 clobbers the other
            os.dup2(r, 3)
            os.dup2(w, 4)

        self.proc = subprocess.Popen([binary, *FLAGS, f"--user-data-dir={self.profile}",
                                      f"--window-size={WIDTH},{HEIGHT}", "about:blank"],
                                     preexec_fn=fds, pass_fds=(3, 4),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf = b""
        self._id = 0
        self.events: list[dict] = []
        self.blocked: list[str] = []   # http(s) URLs requested, failed in the browser

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._r, self._w):
            try:
                os.close(fd)
            except OSError:
                pass
        shutil.rmtree(self.profile, ignore_errors=True)

    def _read(self, timeout: float) -> dict | None:
        while b"\0" not in self._buf:
            ready, _, _ = select.select([self._r], [], [], timeout)
            if not ready:
                return None
            chunk = os.read(self._r, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed the DevTools pipe (did it crash?)")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def _handle(self, msg: dict) -> None:
        # Every request leaving the build is recorded and failed on the spot.
        if msg.get("method") == "Fetch.requestPaused":
            p = msg["params"]
            url = p["request"]["url"]
            if urlsplit(url).scheme in ("http", "https", "ws", "wss", "ftp"):
                self.blocked.append(url)
                self._post("Fetch.failRequest", {"requestId": p["requestId"], "errorReason": "BlockedByClient"},
                           msg.get("sessionId"))
            else:
                self._post("Fetch.continueRequest", {"requestId": p["requestId"]}, msg.get("sessionId"))
        else:
            self.events.append(msg)

    def _post(self, method: str, params: dict | None, session: str | None) -> int:
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        return self._id

    def send(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float = 60) -> dict:
        mid = self._post(method, params, session)
        deadline = time.monotonic() + timeout
        while True:
            msg = self._read(max(0.0, deadline - time.monotonic()))
            if msg is None:
                raise TimeoutError(f"no answer to {method} within {timeout} s")
            if msg.get("id") == mid:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            if "method" in msg:
                self._handle(msg)

    def wait_event(self, method: str, session: str, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while True:
            for i, e in enumerate(self.events):
                if e.get("method") == method and e.get("sessionId") == session:
                    del self.events[i]
                    return True
            msg = self._read(max(0.0, deadline - time.monotonic()))
            if msg is None:
                return False
            if "method" in msg:
                self._handle(msg)


# Run in the page after load: waits for MathJax and the images, then reports.
PAGE_SCRIPT = r"""
(async () => {
  const sleep = ms => new Promise(r => setTimeout(r, ms));
  for (let i = 0; i < 100 && window.MathJax && !(MathJax.startup && MathJax.startup.promise); i++) await sleep(50);
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    try { await MathJax.startup.promise; } catch (e) {}
  }
  for (const img of document.images) img.loading = 'eager';
  await Promise.all([...document.images].map(img => img.complete ? null :
      new Promise(r => { img.onload = img.onerror = r; setTimeout(r, 5000); })));
  const skip = 'script,style,noscript,textarea,mjx-container,mjx-assistive-mml,.cell_input';
  const raw = [], bad = [];
  const texRe = new RegExp(RAW_TEX), badRe = new RegExp(BAD_OUTPUT, 'i');
  const walker = document.createTreeWalker(document.body || document.documentElement, NodeFilter.SHOW_TEXT);
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const el = n.parentElement;
    if (!el || el.closest(skip)) continue;
    const inOutput = el.closest('.cell_output, .output, .pasted-text, .pasted-inline');
    if (el.closest('code, pre, .highlight, kbd') && !inOutput) continue;
    const t = n.textContent;
    if (texRe.test(t)) raw.push(t.trim().slice(0, 120));
    if (inOutput && badRe.test(t)) bad.push(t.trim().slice(0, 120));
  }
  const images = [...document.images].filter(i => !(i.complete && i.naturalWidth > 0))
      .map(i => (i.getAttribute('src') || '').slice(0, 120));
  return JSON.stringify({raw, bad, images, height: document.documentElement.scrollHeight});
})()
""".replace("RAW_TEX", json.dumps(RAW_TEX)).replace("BAD_OUTPUT", json.dumps(BAD_OUTPUT))


def pages_of(root: Path) -> list[Path]:
    """Every HTML page of the build, without Sphinx's own asset folders."""
    return sorted(p for p in root.rglob("*.html")
                  if not any(part.startswith("_") for part in p.relative_to(root).parts[:-1]))


def broken_links(root: Path, page: Path, ids: dict) -> list[str]:
    """Internal links of ``page`` whose file is missing or whose fragment names no element."""
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(page.read_text(errors="replace"), "html.parser")
    out = []
    for tag, attr in (("a", "href"), ("link", "href"), ("script", "src"), ("img", "src")):
        for el in soup.find_all(tag):
            ref = el.get(attr)
            if not ref or ref.startswith(("javascript:", "mailto:", "data:")):
                continue
            parts = urlsplit(ref)
            if parts.scheme or parts.netloc:
                continue   # an external link (not a request unless loaded; the browser records those)
            target = page if not parts.path else (page.parent / unquote(parts.path)).resolve()
            if not target.exists():
                out.append(f"{ref} (no such file)")
                continue
            if parts.fragment and target.suffix == ".html" and tag == "a":
                if target not in ids:
                    t = BeautifulSoup(target.read_text(errors="replace"), "html.parser")
                    ids[target] = {e.get("id") for e in t.find_all(id=True)} | {e.get("name") for e in t.find_all("a", attrs={"name": True})}
                if unquote(parts.fragment) not in ids[target]:
                    out.append(f"{ref} (no element #{parts.fragment})")
    return sorted(set(out))


def check_page(browser: Browser, root: Path, page: Path, screens: Path | None,
               max_height: int) -> list[str]:
    target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
    session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    try:
        browser.send("Fetch.enable", {"patterns": [{"urlPattern": "*"}]}, session)
        browser.send("Page.enable", {}, session)
        browser.send("Emulation.setDeviceMetricsOverride",
                     {"width": WIDTH, "height": HEIGHT, "deviceScaleFactor": 1, "mobile": False}, session)
        n_blocked = len(browser.blocked)
        browser.send("Page.navigate", {"url": page.resolve().as_uri()}, session)
        problems = []
        if not browser.wait_event("Page.loadEventFired", session, timeout=60):
            problems.append("the page did not finish loading within 60 s")
        res = browser.send("Runtime.evaluate", {"expression": PAGE_SCRIPT, "awaitPromise": True,
                                                "returnByValue": True}, session, timeout=60)
        if "exceptionDetails" in res:
            raise RuntimeError(f"the check script failed on {page}: {res['exceptionDetails']}")
        found = json.loads(res["result"]["value"])
        problems += [f"raw TeX in the rendered text: '{t}'" for t in found["raw"]]
        problems += [f"image does not load: {s}" for s in found["images"]]
        problems += [f"bad text in an output: '{t}'" for t in found["bad"]]
        problems += [f"request outside the build: {u}" for u in sorted(set(browser.blocked[n_blocked:]))]
        if screens is not None:
            out = screens / page.relative_to(root).with_suffix(".png")
            out.parent.mkdir(parents=True, exist_ok=True)
            # A viewport as tall as the page (up to max_height), seen from its top-left corner.
            h = max(HEIGHT, min(int(found["height"]), max_height))
            browser.send("Emulation.setDeviceMetricsOverride",
                         {"width": WIDTH, "height": h, "deviceScaleFactor": 1, "mobile": False}, session)
            browser.send("Runtime.evaluate", {"expression": "window.scrollTo(0, 0)"}, session)
            shot = browser.send("Page.captureScreenshot", {"format": "png"}, session)
            out.write_bytes(base64.b64decode(shot["data"]))
        return problems
    finally:
        browser.send("Target.closeTarget", {"targetId": target})
        browser.events.clear()


def check_book(root: Path, screens: Path | None = None, max_height: int = 12000,
               binary: str | None = None) -> dict[str, list[str]]:
    """Problems found, per page (path relative to ``root``); empty lists for clean pages."""
    root = Path(root).resolve()
    if not root.is_dir():
        raise ValueError(f"no built book at {root}: run `make book` (or `make html`) first")
    pages = pages_of(root)
    if not pages:
        raise ValueError(f"{root} holds no HTML page")
    binary = binary or ensure_chromium()
    result, ids = {}, {}
    browser = Browser(binary)
    try:
        for page in pages:
            name = str(page.relative_to(root))
            links = [f"broken internal link: {r}" for r in broken_links(root, page, ids)]
            # A redirect (the root index.html Jupyter Book writes) has nothing to render.
            redirect = re.search(r'http-equiv="refresh"[^>]*url=([^"]+)"', page.read_text(errors="replace"), re.I)
            if redirect:
                target = (page.parent / unquote(urlsplit(redirect.group(1)).path)).resolve()
                result[name] = links + ([] if target.exists() else [f"redirect to a missing page: {redirect.group(1)}"])
                continue
            result[name] = links + check_page(browser, root, page, screens, max_height)
    finally:
        browser.close()
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("html", nargs="?", default=str(REPO / "_build" / "html"), help="the built book")
    ap.add_argument("--screens", default=str(REPO / "_build" / "screens"), help="where screenshots go")
    ap.add_argument("--max-height", type=int, default=12000, help="tallest screenshot, in pixels")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    result = check_book(Path(args.html), Path(args.screens), args.max_height)
    failed = {p: probs for p, probs in result.items() if probs}
    for page, probs in failed.items():
        for msg in probs:
            print(f"{page}: {msg}")
    print(f"browser check: {len(result) - len(failed)} passed, {len(failed)} failed "
          f"({len(result)} pages, {time.perf_counter() - t0:.0f} s; screenshots in {args.screens})")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
