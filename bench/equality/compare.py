# compare.py BEFORE AFTER: compares two record.sh outputs. Files are compared byte for byte, except
# JSON files of jobs (jobs/*.json, pipeline.json, children.json), which are compared after removing
# job ids, times and versions. Prints every difference and a summary line.
import json, os, re, sys
before, after = sys.argv[1], sys.argv[2]
ID = re.compile(r'j[0-9a-f]{16}')
VOLATILE = {"create_time_ms", "start_time_ms", "end_time_ms", "version", "sequence", "wall_seconds",
            "id", "parent", "seconds", "steps_per_second"}
def norm(x):
    if isinstance(x, dict):
        # random_state 0 (the default added with scikit-learn's tie order) is the old behaviour.
        return {k: norm(v) for k, v in sorted(x.items()) if k not in VOLATILE and not k.endswith("_seconds") and not k.endswith("_time_ms") and not (k == "random_state" and v in (0, "0"))}
    if isinstance(x, list):
        return [norm(v) for v in x]
    if isinstance(x, str):
        return ID.sub("JOB", x)
    return x
TIME = re.compile(r'-?\d+(\.\d+)?(e-?\d+)? ?(s|ms|µs)\b')
def mask(f, text, root):
    # Job ids, the output directory, and timings: "13.21 s" / "0.66 ms" cells and the CSV's
    # fit_seconds column. Everything else must be equal.
    text = ID.sub("JOB", text).replace(os.path.abspath(root), "OUT")
    lines = text.splitlines()
    if f.endswith(".csv"):
        rows = [l.split(",") for l in lines]
        col = rows[0].index("fit_seconds") if "fit_seconds" in rows[0] else None
        if col is not None:
            for r in rows[1:]:
                r[len(r) - (len(rows[0]) - col)] = "T"
        return [",".join(r) for r in rows]
    return [TIME.sub("T", l) for l in lines]
def files(root):
    out = set()
    for d, _, fs in os.walk(root):
        for f in fs:
            out.add(os.path.relpath(os.path.join(d, f), root))
    return out
fb, fa = files(before), files(after)
skip = {"xrld.log", "summary.txt"}
diffs = 0; same = 0
for f in sorted(fb | fa):
    if f in skip or f.endswith(".err"): continue
    if f not in fa or f not in fb:
        print("only in", "before" if f in fb else "after", f); diffs += 1; continue
    a = open(os.path.join(before, f), "rb").read(); b = open(os.path.join(after, f), "rb").read()
    if a == b: same += 1; continue
    if f.endswith(".json"):
        ja, jb = norm(json.loads(a)), norm(json.loads(b))
        if f.endswith("children.json"):
            ja = sorted(json.dumps(j, sort_keys=True) for j in ja["jobs"]); jb = sorted(json.dumps(j, sort_keys=True) for j in jb["jobs"])
        if ja == jb: same += 1; continue
    if f.endswith((".txt", ".csv", ".html")):
        la, lb = mask(f, a.decode(), before), mask(f, b.decode(), after)
        if la == lb: same += 1; continue
        if len(la) == len(lb):
            # Lines that differ only in timing cells ("13.21 s", "0.66 ms", seconds columns).
            print("timing-only?", f)
            for x, y in zip(la, lb):
                if x != y: print("   -", x[:160]); print("   +", y[:160])
            diffs += 1; continue
    print("differs:", f); diffs += 1
print(f"{same} files equal, {diffs} differ")
sys.exit(1 if diffs else 0)
