#!/usr/bin/env python3
# Mutation campaign over the real log (issue 21; docs/raw_log.md "Windows"): each mutated copy
# (two columns swapped, a column negated or scaled, a single spike row) through
# `align --window auto`; exit 0 with an attitude farther than 3 sigma (the clean run's reported
# sigma) from the clean answer counts as nonsense.
#   tools/mutation_campaign.py [BUILD/sinsalign] [WORKDIR]     (about 3 minutes)
# Exit status 1 when any mutation is nonsense.
import json, os, random, subprocess, sys
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
B = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, 'build', 'sinsalign')
WORK = sys.argv[2] if len(sys.argv) > 2 else '/tmp/sinsalign-mutations'
os.makedirs(WORK, exist_ok=True)
CFG = os.path.join(ROOT, 'scenarios', 'lasergyro_config.toml')
SRC = os.path.join(ROOT, 'tests', 'data', 'lasergyro.imu')
lines = open(SRC).read().split('\n')
head = [i for i, l in enumerate(lines) if l and not l.startswith('%')][:3]
first = head[-1] + 1
rows = [l.split() for l in lines[first:] if l.strip()]
def run(name, data_rows):
    p = os.path.join(WORK, name + '.imu')
    with open(p, 'w') as f:
        f.write('\n'.join(lines[:first]) + '\n' + '\n'.join(' '.join(r) for r in data_rows) + '\n')
    j = os.path.join(WORK, name + '.json')
    r = subprocess.run([B, 'align', CFG, '--data', p, '--window', 'auto', '--json', j, '-q'],
                       capture_output=True, text=True, timeout=120)
    out = None
    if r.returncode == 0:
        out = json.load(open(j))
    os.remove(p)
    return r.returncode, out, r.stderr.strip().split('\n')[-1][:150]
rc, clean, _ = run('clean', rows)
cf = clean['filter']; ce = cf['euler_ned_deg']; sg = cf.get('sigma', {}).get('euler_ned_arcmin')
print('clean', ce, 'sigma', sg)
def wrap(d): return (d + 180.0) % 360.0 - 180.0
def col(rs, c, fn): return [r[:c] + [fn(r[c])] + r[c + 1:] for r in rs]
fmt = lambda v: str(int(round(v)))
muts = []
for a, b in [(0, 1), (0, 2), (1, 2), (3, 4), (3, 5), (4, 5), (0, 3), (1, 4), (2, 5)]:
    muts.append((f'swap{a}{b}', [r[:a] + [r[b]] + r[a+1:b] + [r[a]] + r[b+1:] for r in rows]))
for c in range(6):
    muts.append((f'neg{c}', col(rows, c, lambda s: fmt(-float(s)))))
    for k in (0.5, 0.98, 1.02, 2.0, 10.0):
        muts.append((f'scale{c}_{k}', col(rows, c, lambda s, k=k: fmt(float(s) * k))))
rng = random.Random(7)
for n in range(24):
    i = rng.randrange(len(rows)); c = rng.randrange(6); k = rng.choice([50.0, 1e3, 1e6])
    rs = [list(r) for r in rows]; rs[i][c] = fmt(float(rs[i][c]) * k + k)
    muts.append((f'spike{n}_r{i}_c{c}_{k:g}', rs))
bad = 0; refused = 0; ok = 0
for name, rs in muts:
    rc, out, msg = run(name, rs)
    if rc != 0:
        refused += 1; print(f'{name:28s} refused rc={rc}: {msg}'); continue
    e = out['filter']['euler_ned_deg']
    d = {k: wrap(e[k] - ce[k]) * 60.0 for k in ('yaw', 'pitch', 'roll')}
    worst = max(abs(d[k]) / max(sg[k] if sg else 1.0, 1e-9) for k in d) if sg else 0
    flag = worst > 3.0
    bad += flag; ok += not flag
    print(f'{name:28s} exit 0  d(yaw,pitch,roll) = {d["yaw"]:+9.2f} {d["pitch"]:+8.3f} {d["roll"]:+8.3f} arcmin  {worst:6.2f} sigma {"NONSENSE" if flag else ""}')
print(f'mutations {len(muts)}: refused {refused}, exit 0 within 3 sigma {ok}, exit 0 beyond 3 sigma {bad}')
sys.exit(1 if bad else 0)
