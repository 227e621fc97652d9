"""Issue 15's tolerances for tests/cli/identify.sh: every entry of B_b above 1 in magnitude within 5 % of
the truth, every non-kinematic entry of A_b above 0.05 within 10 %, and none of them flagged insensitive.
Prints each entry with its error and Cramer-Rao bound; exits 1 when one is outside.
   python3 ident_tolerances.py TRUTH_JSON IDENTIFY_JSON   (TRUTH_JSON: ident_specs.py matrices)"""
import json
import sys

h = json.load(open(sys.argv[1]))
j = json.load(open(sys.argv[2]))
par = {p['name']: p for p in j['parameters']}
bad = []
for m, lim, tol in (('B', 1.0, 0.05), ('A', 0.05, 0.10)):
    for i, row in enumerate(h[m][:6]):
        for k, t in enumerate(row):
            if abs(t) <= lim:
                continue
            name = f"{m}({h['states'][i]},{(h['states'] if m == 'A' else h['inputs'])[k]})"
            got = j[m][i][k]
            err = abs(got / t - 1)
            print(f'  {name}: true {t:.5g}, identified {got:.5g}, error {100 * err:.2f} %, '
                  f'CR {par[name]["cr_percent"]:.3g} %' + (' (insensitive)' if par[name]['insensitive'] else ''))
            if err > tol or par[name]['insensitive']:
                bad.append(name)
print('  outside:', bad)
sys.exit(1 if bad else 0)
