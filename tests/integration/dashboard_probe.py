"""Opens a page in headless Chromium and reads its DOM over time, through the DevTools protocol on
a pipe (--remote-debugging-pipe: no port, no websocket library). A page that follows a live
event stream never goes idle, so --dump-dom cannot read it while it runs; this can.

Usage: dashboard_probe.py USER_DATA_DIR URL STEPS_JSON
STEPS_JSON: [[seconds_to_wait, javascript_expression], ...], the first wait counted from the
page's load; prints the expressions' values, in
order, as one JSON list. Exits 1 when Chromium fails or a step errs.
"""
import json
import os
import subprocess
import sys
import time


def main():
    user_dir, url, steps = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
    to_chrome_r, to_chrome_w = os.pipe()
    from_chrome_r, from_chrome_w = os.pipe()

    def child_fds():
        # Chromium reads commands on fd 3 and writes replies on fd 4.
        a, b = os.dup(to_chrome_r), os.dup(from_chrome_w)
        os.dup2(a, 3)
        os.dup2(b, 4)

    chrome = subprocess.Popen(
        ["chromium", "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", "--user-data-dir=" + user_dir,
         "--remote-debugging-pipe", "about:blank"],
        pass_fds=(3, 4), preexec_fn=child_fds,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(to_chrome_r)
    os.close(from_chrome_w)
    out = os.fdopen(to_chrome_w, "wb", buffering=0)
    inp = os.fdopen(from_chrome_r, "rb", buffering=0)
    pending = b""
    next_id = [0]

    def call(method, params=None, session=None):
        nonlocal pending
        next_id[0] += 1
        msg = {"id": next_id[0], "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        out.write(json.dumps(msg).encode() + b"\0")
        while True:
            while b"\0" not in pending:
                chunk = inp.read(65536)
                if not chunk:
                    raise RuntimeError("chromium closed the pipe")
                pending += chunk
            raw, pending = pending.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == next_id[0]:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]

    try:
        target = call("Target.createTarget", {"url": url})["targetId"]
        session = call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        # The steps' clock starts once the page has loaded (at most 30 s).
        deadline = time.time() + 30
        ready = "location.protocol.startsWith('http') && document.readyState === 'complete'"
        while not call("Runtime.evaluate", {"expression": ready, "returnByValue": True},
                       session)["result"].get("value"):
            if time.time() > deadline:
                raise RuntimeError(f"{url} did not load")
            time.sleep(0.1)
        results = []
        for wait, expression in steps:
            time.sleep(wait)
            r = call("Runtime.evaluate", {"expression": expression, "returnByValue": True},
                     session)
            if "exceptionDetails" in r:
                raise RuntimeError(f"{expression}: {r['exceptionDetails']}")
            results.append(r["result"].get("value"))
        print(json.dumps(results))
        call("Browser.close")
    finally:
        try:
            chrome.wait(timeout=5)
        except subprocess.TimeoutExpired:
            chrome.kill()
            chrome.wait()


if __name__ == "__main__":
    try:
        main()
    except Exception as e:  # the test reads the exit code and the message
        print(f"dashboard_probe: {e}", file=sys.stderr)
        sys.exit(1)
