# Prints a run-independent name for a job (kind, environment, and a hash of its spec with ids
# removed), so two runs' children can be matched.
import hashlib, json, re, sys
d = json.load(open(sys.argv[1]))


def strip_defaults(x):
    # Fields added with a default that keeps the old behaviour (random_state 0, added with
    # scikit-learn's tie order) do not make a job another job.
    if isinstance(x, dict):
        return {k: strip_defaults(v) for k, v in x.items()
                if not (k == "random_state" and v in (0, "0"))}
    if isinstance(x, list):
        return [strip_defaults(v) for v in x]
    return x


spec = json.dumps(strip_defaults(d.get("spec", {})), sort_keys=True)
spec = re.sub(r'j[0-9a-f]{16}', 'JOB', spec)
env = re.search(r'"env_id": "([^"]*)"', spec)
print(f"{d['kind']}_{env.group(1) if env else 'noenv'}_{hashlib.sha1(spec.encode()).hexdigest()[:10]}")
