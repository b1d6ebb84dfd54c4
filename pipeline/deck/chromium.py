"""Headless Chromium, driven over the DevTools protocol on a pipe (no port, no network).

Used to print the deck to PDF (`print_pdf`) and by the browser test (load the deck, press
keys, read the DOM, take screenshots).  Chromium talks CDP over file descriptors 3 (its
input) and 4 (its output) when started with `--remote-debugging-pipe`; messages are JSON
terminated by a NUL byte.  Every session gets a fresh `--user-data-dir` and the flags that
keep a headless browser off the (closed) network.

    with Browser() as b:
        page = b.open(Path("figures/deck/index.html"), width=1280, height=720)
        page.wait_for("window.deck && window.deck.ready")
        page.key("ArrowRight")
        print(page.eval("deck.index"))
"""

from __future__ import annotations

import base64
import fcntl
import itertools
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")
FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--disable-default-apps",
    "--disable-dev-shm-usage",
    "--mute-audio",
    "--hide-scrollbars",
    "--autoplay-policy=no-user-gesture-required",
    "--remote-debugging-pipe",
)
INSTALL_HINT = (
    "install Chromium (Debian/Ubuntu as root: `apt-get update && apt-get install -y chromium`; "
    "scripts/bootstrap.sh does this where it can) or set CHROMIUM=/path/to/chrome"
)

_KEYS = {  # key -> (code, windowsVirtualKeyCode)
    "ArrowRight": ("ArrowRight", 39), "ArrowLeft": ("ArrowLeft", 37), "ArrowUp": ("ArrowUp", 38),
    "ArrowDown": ("ArrowDown", 40), " ": ("Space", 32), "PageDown": ("PageDown", 34),
    "PageUp": ("PageUp", 33), "Home": ("Home", 36), "End": ("End", 35), "Enter": ("Enter", 13),
    "Escape": ("Escape", 27), "Backspace": ("Backspace", 8), "Tab": ("Tab", 9), "?": ("Slash", 191),
    ".": ("Period", 190),
}


class ChromiumError(RuntimeError):
    pass


class ChromiumNotFound(ChromiumError):
    pass


def find_chromium() -> str | None:
    """Path of a Chromium/Chrome binary: $CHROMIUM (or $CHROME_BIN), else the first on PATH."""
    for var in ("CHROMIUM", "CHROME_BIN"):
        v = os.environ.get(var)
        if v:
            return shutil.which(v) or (v if os.access(v, os.X_OK) else None)
    for name in CANDIDATES:
        p = shutil.which(name)
        if p:
            return p
    return None


def require_chromium() -> str:
    exe = find_chromium()
    if exe is None:
        raise ChromiumNotFound(f"no Chromium found (looked for $CHROMIUM, {', '.join(CANDIDATES)}); {INSTALL_HINT}")
    return exe


class Browser:
    """One headless Chromium process with a fresh profile; a context manager."""

    def __init__(self, executable: str | None = None, timeout: float = 60.0):
        self.executable = executable or require_chromium()
        self.timeout = timeout
        self._ids = itertools.count(1)
        self._buf = b""
        self._events: list[dict] = []
        self.proc = None

    # -- process ---------------------------------------------------------------------------
    def __enter__(self) -> Browser:
        self.profile = tempfile.mkdtemp(prefix="deck-chromium-")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def wire():  # in the child: its fd 3 reads our commands, fd 4 carries its answers
            hi_r = fcntl.fcntl(to_child_r, fcntl.F_DUPFD, 10)  # out of the way of 3 and 4 first
            hi_w = fcntl.fcntl(from_child_w, fcntl.F_DUPFD, 10)
            os.dup2(hi_r, 3)  # dup2 makes them inheritable; everything else is close-on-exec
            os.dup2(hi_w, 4)

        cmd = [self.executable, *FLAGS, f"--user-data-dir={self.profile}", "about:blank"]
        self.stderr = tempfile.TemporaryFile()
        try:
            self.proc = subprocess.Popen(
                cmd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self.stderr,
                preexec_fn=wire, close_fds=False,
            )
        except OSError as exc:
            raise ChromiumError(f"cannot start {self.executable}: {exc}") from exc
        finally:
            os.close(to_child_r)
            os.close(from_child_w)
        self.send("Target.setDiscoverTargets", {"discover": False})  # proves the pipe works
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.proc is None:
            return
        try:
            if self.proc.poll() is None:
                try:
                    self._write({"id": next(self._ids), "method": "Browser.close"})
                    self.proc.wait(timeout=5)
                except Exception:
                    pass
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait(timeout=5)
        finally:
            for fd in (self._to_child, self._from_child):
                try:
                    os.close(fd)
                except OSError:
                    pass
            self.stderr.close()
            shutil.rmtree(self.profile, ignore_errors=True)
            self.proc = None

    def _stderr_tail(self) -> str:
        try:
            self.stderr.seek(0)
            return self.stderr.read().decode(errors="replace")[-2000:]
        except Exception:
            return ""

    # -- protocol --------------------------------------------------------------------------
    def _write(self, msg: dict) -> None:
        data = json.dumps(msg).encode() + b"\0"
        while data:
            n = os.write(self._to_child, data)
            data = data[n:]

    def _read(self, deadline: float) -> dict:
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise ChromiumError("timed out waiting for Chromium")
            ready, _, _ = select.select([self._from_child], [], [], min(left, 1.0))
            if not ready:
                if self.proc.poll() is not None:
                    raise ChromiumError(f"Chromium exited ({self.proc.returncode}):\n{self._stderr_tail()}")
                continue
            chunk = os.read(self._from_child, 1 << 20)
            if not chunk:
                raise ChromiumError(f"Chromium closed the pipe:\n{self._stderr_tail()}")
            self._buf += chunk
        raw, self._buf = self._buf.split(b"\0", 1)
        return json.loads(raw)

    def send(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float | None = None) -> dict:
        mid = next(self._ids)
        msg = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self._write(msg)
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            answer = self._read(deadline)
            if answer.get("id") == mid:
                if "error" in answer:
                    raise ChromiumError(f"{method}: {answer['error'].get('message')} {answer['error'].get('data', '')}")
                return answer.get("result", {})
            if "method" in answer:
                self._events.append(answer)

    def wait_event(self, method: str, session: str | None = None, timeout: float | None = None) -> dict:
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            for i, ev in enumerate(self._events):
                if ev["method"] == method and (session is None or ev.get("sessionId") == session):
                    return self._events.pop(i)
            self._events.append(self._read(deadline))

    def open(self, target: Path | str, width: int = 1280, height: int = 720, *, mobile: bool = False,
             query: str = "", fragment: str = "") -> Page:
        """A new tab showing `target` (a file path or URL) in a width x height viewport, loaded.

        mobile: emulate a phone (a mobile viewport and a touch screen).  query / fragment:
        added to a file path's URL (``query="presenter"``, ``fragment="12.3"``)."""
        url = target if isinstance(target, str) and "://" in target else Path(target).resolve().as_uri()
        if query:
            url += "?" + query.lstrip("?")
        if fragment:
            url += "#" + fragment.lstrip("#")
        tid = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        page = self.attach(tid)
        page.set_viewport(width, height, mobile=mobile)
        page.goto(url)
        return page

    def attach(self, target_id: str) -> Page:
        """A Page for an existing tab or window (e.g. one the page opened with window.open)."""
        sid = self.send("Target.attachToTarget", {"targetId": target_id, "flatten": True})["sessionId"]
        page = Page(self, sid)
        page.target_id = target_id
        page.send("Page.enable")
        page.send("Runtime.enable")
        page.send("Network.enable")  # so page.requests() can list what the page loaded
        return page

    def targets(self) -> list[dict]:
        """The open pages: dicts with targetId, url, openerId, ..."""
        return [t for t in self.send("Target.getTargets")["targetInfos"] if t.get("type") == "page"]


class Page:
    def __init__(self, browser: Browser, session: str):
        self.browser = browser
        self.session = session
        self.target_id = ""

    def set_viewport(self, width: int, height: int, mobile: bool = False) -> None:
        """Emulate a width x height CSS-pixel window; mobile: a phone's viewport and touch screen."""
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": mobile})
        self.send("Emulation.setTouchEmulationEnabled", {"enabled": mobile, "maxTouchPoints": 5 if mobile else 1})

    def frame(self) -> None:
        """Wait until the page has laid out and painted twice (after a change); at most 0.2 s,
        since a tab in the background gets no animation frames."""
        self.eval("new Promise(r => { requestAnimationFrame(() => requestAnimationFrame(r)); setTimeout(r, 200); })")

    def front(self) -> Page:
        """Make this the foreground tab (a background tab is not painted)."""
        self.send("Page.bringToFront")
        return self

    def send(self, method: str, params: dict | None = None, timeout: float | None = None) -> dict:
        return self.browser.send(method, params, self.session, timeout)

    def goto(self, url: str) -> None:
        self.browser._events = [e for e in self.browser._events if e.get("sessionId") != self.session]
        res = self.send("Page.navigate", {"url": url})
        if res.get("errorText"):
            raise ChromiumError(f"cannot open {url}: {res['errorText']}")
        self.browser.wait_event("Page.loadEventFired", self.session)

    def requests(self) -> list[str]:
        """URLs this page has requested so far (documents, images, media, fonts, ...)."""
        self.eval("0")  # drain pending protocol events
        return [e["params"]["request"]["url"] for e in self.browser._events
                if e.get("sessionId") == self.session and e["method"] == "Network.requestWillBeSent"]

    def eval(self, expression: str, timeout: float | None = None):
        """Evaluate JavaScript (promises awaited) and return its JSON value."""
        res = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                             "awaitPromise": True}, timeout)
        if "exceptionDetails" in res:
            d = res["exceptionDetails"]
            raise ChromiumError(f"JavaScript error: {d.get('exception', {}).get('description') or d.get('text')}")
        return res.get("result", {}).get("value")

    def wait_for(self, expression: str, timeout: float = 30.0, poll: float = 0.05):
        deadline = time.monotonic() + timeout
        while True:
            value = self.eval(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise ChromiumError(f"timed out after {timeout:.0f}s waiting for: {expression}")
            time.sleep(poll)

    def key(self, key: str, shift: bool = False) -> None:
        """Press and release a key as the keyboard would (keydown reaches the page's handlers)."""
        code, vk = _KEYS.get(key, (key, ord(key.upper()[0])))
        base = {"key": key, "code": code, "windowsVirtualKeyCode": vk, "nativeVirtualKeyCode": vk,
                "modifiers": 8 if shift else 0}
        text = {"text": key} if len(key) == 1 else {"text": "\r"} if key == "Enter" else {}
        self.send("Input.dispatchKeyEvent", {"type": "keyDown", **base, **text})
        self.send("Input.dispatchKeyEvent", {"type": "keyUp", **base})

    def click(self, x: float, y: float) -> None:
        """A left click at (x, y) CSS pixels of the viewport, as the mouse would."""
        for kind in ("mousePressed", "mouseReleased"):
            self.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1})

    def drag(self, x0: float, y0: float, x1: float, y1: float, steps: int = 8, button: str = "left") -> None:
        """A mouse drag from (x0, y0) to (x1, y1) with `button` held (pointer events, as a hand would)."""
        buttons = {"left": 1, "right": 2, "middle": 4}[button]
        self.send("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": x0, "y": y0})
        self.send("Input.dispatchMouseEvent", {"type": "mousePressed", "x": x0, "y": y0, "button": button,
                                               "buttons": buttons, "clickCount": 1})
        for i in range(1, steps + 1):
            f = i / steps
            self.send("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": x0 + f * (x1 - x0),
                                                   "y": y0 + f * (y1 - y0), "button": button, "buttons": buttons})
        self.send("Input.dispatchMouseEvent", {"type": "mouseReleased", "x": x1, "y": y1, "button": button,
                                               "buttons": 0, "clickCount": 1})

    def wheel(self, x: float, y: float, delta_y: float) -> None:
        """A mouse-wheel turn at (x, y): delta_y > 0 scrolls down (zooms a 3D view out)."""
        self.send("Input.dispatchMouseEvent", {"type": "mouseWheel", "x": x, "y": y, "deltaX": 0, "deltaY": delta_y})

    def swipe(self, x0: float, y0: float, x1: float, y1: float, steps: int = 6) -> None:
        """A one-finger swipe from (x0, y0) to (x1, y1) on the touch screen."""
        self.send("Input.dispatchTouchEvent", {"type": "touchStart", "touchPoints": [{"x": x0, "y": y0}]})
        for i in range(1, steps + 1):
            f = i / steps
            self.send("Input.dispatchTouchEvent", {"type": "touchMove",
                                                   "touchPoints": [{"x": x0 + f * (x1 - x0), "y": y0 + f * (y1 - y0)}]})
        self.send("Input.dispatchTouchEvent", {"type": "touchEnd", "touchPoints": []})

    def screenshot(self, path: Path | str | None = None, clip: tuple[float, float, float, float] | None = None):
        """A PNG of the viewport (or of clip = (x, y, width, height) in CSS pixels); written to
        `path` when given (returns the path), else returned as bytes."""
        params: dict = {"format": "png"}
        if clip is not None:
            x, y, w, h = clip
            params["clip"] = {"x": x, "y": y, "width": w, "height": h, "scale": 1}
        data = base64.b64decode(self.send("Page.captureScreenshot", params)["data"])
        if path is None:
            return data
        path = Path(path)
        path.write_bytes(data)
        return path

    def print_pdf(self, path: Path | str) -> Path:
        """Print with the page's own @page size and backgrounds, no header/footer, streamed."""
        res = self.send("Page.printToPDF", {
            "printBackground": True, "preferCSSPageSize": True, "displayHeaderFooter": False,
            "marginTop": 0, "marginBottom": 0, "marginLeft": 0, "marginRight": 0,
            "transferMode": "ReturnAsStream",
        }, timeout=300)
        path = Path(path)
        with open(path, "wb") as f:
            handle = res["stream"]
            while True:
                chunk = self.send("IO.read", {"handle": handle, "size": 1 << 22})
                data = chunk.get("data", "")
                f.write(base64.b64decode(data) if chunk.get("base64Encoded") else data.encode("latin-1"))
                if chunk.get("eof"):
                    break
            self.send("IO.close", {"handle": handle})
        return path


def print_deck(index: Path | str, pdf: Path | str, handout: bool = False, timeout: float = 60.0) -> int:
    """Print a built deck (its index.html) to `pdf` at 1280x720 px a page; returns the number
    of pages the page itself announces (meta deck:slides, or deck:handout-pages for the
    handout: index.html?handout, every step of every multi-step figure on a page of its own).

    >>> print_deck("figures/deck/index.html", "figures/deck/deck-handout.pdf", handout=True)  # doctest: +SKIP
    96
    """
    with Browser() as b:
        page = b.open(index, 1280, 720, query="handout" if handout else "")
        page.wait_for("window.deck && window.deck.ready", timeout=timeout)
        page.wait_for("Array.prototype.every.call(document.images, i => i.complete)", timeout=timeout)
        name = "deck:handout-pages" if handout else "deck:slides"
        expected = int(page.eval(f"document.querySelector('meta[name=\"{name}\"]').content"))
        page.print_pdf(pdf)
    return expected


def main(argv: list[str] | None = None) -> int:
    """python -m pipeline.deck.chromium handout [figures/deck]: the handout PDF of a built deck."""
    import argparse
    import re

    ap = argparse.ArgumentParser(prog="python -m pipeline.deck.chromium", description=main.__doc__)
    ap.add_argument("what", choices=["handout", "pdf"], help="handout: every step a page; pdf: a page per slide")
    ap.add_argument("deck", nargs="?", default="figures/deck", help="the built deck's folder (default figures/deck)")
    ap.add_argument("-o", "--out", help="the PDF (default <deck>/deck-handout.pdf or <deck>/deck.pdf)")
    args = ap.parse_args(argv)
    folder = Path(args.deck)
    index = folder / "index.html"
    if not index.exists():
        ap.error(f"no deck at {folder} (build one with `make deck`)")
    out = Path(args.out or folder / ("deck-handout.pdf" if args.what == "handout" else "deck.pdf"))
    expected = print_deck(index, out, handout=args.what == "handout")
    pages = len(re.findall(rb"/Type\s*/Page(?![a-zA-Z])", out.read_bytes()))
    print(f"{out}: {pages} pages")
    if pages != expected:
        print(f"error: {pages} pages for the {expected} the deck announces (a slide overflowed its page?)")
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
