#!/usr/bin/env python3
"""Checks the relative links of Markdown files: every `[text](path)` and `[text](path#anchor)`
that is not a URL must name an existing file (relative to the linking file), and an anchor must
be the slug of a heading in the target (GitHub's rule: lower case, punctuation other than `-` and
`_` dropped, spaces to `-`). Usage: check_links.py FILE.md...; prints each broken link as
FILE:LINE and exits 1 if there is any."""
import os
import re
import sys

LINK = re.compile(r"\]\(([^)\s]+)\)")
HEADING = re.compile(r"^#{1,6}\s+(.*?)\s*$")


def slug(heading):
    text = re.sub(r"`", "", heading).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path):
    found = set()
    in_fence = False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.lstrip().startswith("```"):
                in_fence = not in_fence
            m = None if in_fence else HEADING.match(line)
            if m:
                found.add(slug(m.group(1)))
    return found


def main():
    broken = 0
    for path in sys.argv[1:]:
        with open(path, encoding="utf-8") as f:
            lines = f.read().split("\n")
        in_fence = False
        for number, line in enumerate(lines, 1):
            if line.lstrip().startswith("```"):
                in_fence = not in_fence
            if in_fence:
                continue
            for target in LINK.findall(line):
                if re.match(r"^[a-z]+:", target):
                    continue
                file_part, _, anchor = target.partition("#")
                resolved = os.path.normpath(os.path.join(os.path.dirname(path), file_part)) \
                    if file_part else path
                if not os.path.exists(resolved):
                    print(f"{path}:{number}: link to missing file '{target}'")
                    broken += 1
                elif anchor and resolved.endswith(".md") and anchor not in anchors(resolved):
                    print(f"{path}:{number}: no heading '#{anchor}' in {resolved}")
                    broken += 1
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
