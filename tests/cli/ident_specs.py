"""Spec variants for tests/cli/identify.sh and tests/bench/identify_bench.sh.
   python3 ident_specs.py matrices SPEC OUT  the hover_model section of SPEC (block style, as the shipped
       specs and `amcgen identify` write it) as JSON: states, inputs, outputs, A, B (Debian's python3
       has no YAML module)
   python3 ident_specs.py perturb SPEC OUT   the spec with every free entry of its hover model (the
       non-kinematic rows' nonzeros of A, all of B) scaled by 1.3 or 0.7 in turn: a start away from the
       truth for amcgen identify"""
import re
import sys

mode, src, out = sys.argv[1:4]
lines = open(src).read().split('\n')
NUM = r'-?[0-9.]+(?:[eE][-+]?[0-9]+)?'


def scaled_row(line, f):
    return re.sub(NUM, lambda m: repr(float(m.group(0)) * f(m)), line)


if mode == 'matrices':
    start = next(i for i, l in enumerate(lines) if l.startswith('hover_model:'))
    h, key = {}, None
    for l in lines[start + 1:]:
        if l and not l.startswith(' '):
            break
        body = l.split('#')[0].rstrip()
        m = re.match(r'^  (\w+):\s*(.*)$', body)
        if m:
            key = m.group(1)
            if m.group(2).startswith('[') and key in ('states', 'inputs', 'outputs'):
                h[key] = [x.strip() for x in m.group(2).strip('[]').split(',')]
            else:
                h[key] = []
        elif key in ('A', 'B') and re.match(r'^\s+- \[', body):
            h[key].append([float(x) for x in re.findall(NUM, body)])
    import json
    open(out, 'w').write(json.dumps(h))
    sys.exit(0)
elif mode == 'perturb':
    start = next(i for i, l in enumerate(lines) if l.startswith("hover_model:"))
    k = [0]

    def factor(m):
        if float(m.group(0)) == 0.0 or m.group(0) in ('1', '1.0'):
            return 1.0
        k[0] += 1
        return 1.3 if k[0] % 2 else 0.7

    section = None
    for i in range(start + 1, len(lines)):
        l = lines[i]
        if l and not l.startswith(' '):
            break
        if re.match(r'^\s+(A|B):', l):
            section = l.strip()[0]
            continue
        if section and re.match(r'^\s+- \[', l):
            body, _, comment = l.partition('#')
            lines[i] = scaled_row(body, factor) + ('#' + comment if comment else '')
        elif not re.match(r'^\s+- \[', l):
            section = None
else:
    sys.exit('mode: matrices or perturb')
open(out, 'w').write('\n'.join(lines))
