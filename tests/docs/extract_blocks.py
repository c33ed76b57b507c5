#!/usr/bin/env python3
"""Turns the runnable blocks of Markdown files into one bash script per file (docs/README.md
describes the markers). Usage: extract_blocks.py OUT_DIR FILE.md...

For the n-th FILE it writes OUT_DIR/<n>.sh: its runnable blocks in order as one bash script.
Each command is preceded by `__at FILE:LINE`; a command whose comment ends in `(exit N)` runs
with errexit off and is followed by `__expect N $?`; a python block becomes
`"$DOC_PYTHON" OUT_DIR/<n>-<line>.py` (the block's text). It prints one line per block:
`run sh FILE LINE`, `run python FILE LINE` or `skip FILE LINE REASON`.
An sh or python block without a marker, a marker without a reason, or a marker in front of
anything but a fenced block is an error (exit 1, naming the file and line)."""
import os
import re
import sys

COMMAND_LANGS = {"sh", "bash", "shell", "console", "python", "py"}
MARKER = re.compile(r"^<!--\s*(runnable|not-run)\s*(?::\s*(.*?))?\s*-->$")
EXPECT = re.compile(r"#[^#'\"]*\(exit (\d+)\)\s*$")
HEREDOC = re.compile(r"<<-?\s*'?([A-Za-z_]+)'?")


def blocks(path):
    """Yields (marker, reason, lang, first_body_line, body_lines); raises ValueError on a bad file."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    pending = None  # (kind, reason, line) of a marker waiting for its block
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        m = MARKER.match(line)
        if m:
            if m.group(1) == "not-run" and not m.group(2):
                raise ValueError(f"{path}:{i + 1}: <!-- not-run --> needs a reason: <!-- not-run: why -->")
            pending = (m.group(1), m.group(2) or "", i + 1)
            i += 1
            continue
        if line.startswith("```"):
            lang = line[3:].strip().split(" ")[0].lower()
            start = i + 1
            j = start
            while j < len(lines) and not lines[j].strip().startswith("```"):
                j += 1
            if j == len(lines):
                raise ValueError(f"{path}:{i + 1}: unclosed code fence")
            body = lines[start:j]
            if lang in COMMAND_LANGS:
                if pending is None:
                    raise ValueError(
                        f"{path}:{i + 1}: ```{lang} block without <!-- runnable --> or "
                        "<!-- not-run: reason --> on the line before it")
                yield pending[0], pending[1], lang, start + 1, body
            elif pending is not None:
                raise ValueError(f"{path}:{pending[2]}: marker before a ```{lang} block "
                                 "(only sh and python blocks are run)")
            pending = None
            i = j + 1
            continue
        if pending is not None and line:
            raise ValueError(f"{path}:{pending[2]}: marker not directly before a code fence")
        i += 1


def commands(body, first_line):
    """Groups a shell block into commands: `\\` continues a line, a heredoc runs to its word."""
    k = 0
    while k < len(body):
        text = body[k]
        if not text.strip() or text.lstrip().startswith("#"):
            k += 1
            continue
        start = k
        group = [text]
        heredoc = HEREDOC.search(text)
        while group[-1].endswith("\\") and k + 1 < len(body):
            k += 1
            group.append(body[k])
        if heredoc:
            word = heredoc.group(1)
            while k + 1 < len(body) and body[k].strip() != word:
                k += 1
                group.append(body[k])
        yield first_line + start, group
        k += 1


def shell_script(path, runnable):
    """runnable: (line, body) of an sh block, or (line, script path) of a python block."""
    out = []
    for line, body in runnable:
        if isinstance(body, str):
            out.append(f"__at {path}:{line}")
            out.append(f'"$DOC_PYTHON" {body}')
            continue
        for at, group in commands(body, line):
            expect = EXPECT.search(group[-1])
            out.append(f"__at {path}:{at}")
            if expect:
                out.append("set +e; trap - ERR")
                out.extend(group)
                out.append(f"__expect {expect.group(1)} $?")
                out.append('set -e; trap "$__trap" ERR')
            else:
                out.extend(group)
    return "\n".join(out) + "\n"


def main():
    out_dir, files = sys.argv[1], sys.argv[2:]
    ok = True
    for n, path in enumerate(files):
        try:
            found = list(blocks(path))
        except ValueError as e:
            print(f"error {e}")
            ok = False
            continue
        sh = []
        for kind, reason, lang, line, body in found:
            if kind == "not-run":
                print(f"skip {path} {line} {reason}")
            elif lang in ("python", "py"):
                py = os.path.join(out_dir, f"{n}-{line}.py")
                with open(py, "w", encoding="utf-8") as f:
                    f.write("\n".join(body) + "\n")
                sh.append((line, py))
                print(f"run python {path} {line}")
            else:
                sh.append((line, body))
                print(f"run sh {path} {line}")
        with open(os.path.join(out_dir, f"{n}.sh"), "w", encoding="utf-8") as f:
            f.write(shell_script(path, sh))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
