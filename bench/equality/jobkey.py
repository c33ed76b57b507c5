# Prints a run-independent name for a job (kind, environment, and a hash of its spec with ids
# removed), so two runs' children can be matched.
import hashlib, json, re, sys
d = json.load(open(sys.argv[1]))
spec = json.dumps(d.get("spec", {}), sort_keys=True)
spec = re.sub(r'j[0-9a-f]{16}', 'JOB', spec)
env = re.search(r'"env_id": "([^"]*)"', spec)
print(f"{d['kind']}_{env.group(1) if env else 'noenv'}_{hashlib.sha1(spec.encode()).hexdigest()[:10]}")
