"""Writes a copy of a spec whose inner loop is an imported K = 0 (A_bc = A_b: not Hurwitz), the
well-formed spec whose design must fail "inner loop stabilises A_b - B_b K".
   python3 zero_K_spec.py SPEC OUT"""
import sys

text = open(sys.argv[1]).read()
start = text.index('inner_loop:\n')
end = text.index('\narm:')
zeros = '\n'.join('    - [' + ', '.join(['0'] * 9) + ']' for _ in range(4))
open(sys.argv[2], 'w').write(text[:start] + 'inner_loop:\n  method: import\n  K:\n' + zeros + '\n' + text[end:])
