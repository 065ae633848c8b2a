#!/bin/bash
# Which side of the T's bar (x = 150) each final controller ends on in the two variants (left cue, right cue),
# on its recorded key: "split" = the cued side in both, from `cga simulate` of each cell.
# Regenerate: bash docs/results/cue-tmaze-recurrent/arms.sh docs/results/cue-tmaze-recurrent > docs/results/cue-tmaze-recurrent/arms.txt
set -euo pipefail
study=$1
for cell in "$study"/cue-tmaze/*/run-*; do
  cga simulate "$cell" | python3 -c '
import re, sys
xs = [float(m.group(1)) for m in re.finditer(r"final position \(([-0-9.]+), ", sys.stdin.read())]
side = "split" if xs[0] < 150 < xs[1] else "other"
print(sys.argv[1], " ".join(f"{x:.2f}" for x in xs), side)' "${cell#$study/}"
done
