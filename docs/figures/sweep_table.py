"""A Markdown table of chosen columns of a `sph1d sweep` CSV (standard library only).

    python3 docs/figures/sweep_table.py DIR/sweep.csv COLUMN ...

Prints the header and one row per run, in the CSV's order. Floats in the L1 columns are
printed as 1.234e-5; the other cells as written.
"""
import csv
import sys

path, columns = sys.argv[1], sys.argv[2:]
rows = list(csv.DictReader(open(path)))
print("| " + " | ".join(columns) + " |")
print("|" + "---|" * len(columns))
for row in rows:
    cells = []
    for c in columns:
        value = row[c]
        if c.startswith("l1_") and value:
            value = f"{float(value):.3e}"
        cells.append(value)
    print("| " + " | ".join(cells) + " |")
