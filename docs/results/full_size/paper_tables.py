#!/usr/bin/env python3
"""The paper's tables of each experiment beside ringsim's runs, from their report.md.

    python3 docs/results/full_size/paper_tables.py LABEL=DIR... -- EXPERIMENT...
    e.g. cut-down=docs/results full-size=docs/results/full_size -- sec5_5_repeatability

Reads the "## Paper Table N" sections that `ringsim sweep` writes into report.md (columns
"paper <marker>" and "ringsim <marker>") from DIR/<experiment>/report.md of each run and prints
one markdown table per paper table with the cells "paper / run 1 / ... / **last run**" (the
paper's figure from the last run's report). Nothing is computed: every number is copied.
"""
import re
import sys


def paper_tables(path):
    """{title: (markers, {(row, figure): {marker: (paper, ringsim)}}, [row keys in order])}"""
    tables = {}
    lines = open(path, encoding="utf-8").read().splitlines()
    i = 0
    while i < len(lines):
        m = re.match(r"^## (Paper Table .*)$", lines[i])
        if not m:
            i += 1
            continue
        title = m.group(1)
        i += 1
        while i < len(lines) and not lines[i].startswith("|"):
            i += 1
        header = [c.strip() for c in lines[i].strip("|").split("|")]
        markers = [h[len("paper "):] for h in header if h.startswith("paper ")]
        i += 2  # header and |---|
        rows, order = {}, []
        while i < len(lines) and lines[i].startswith("|"):
            cells = [c.strip() for c in lines[i].strip("|").split("|")]
            key = (cells[0], cells[1])
            order.append(key)
            rows[key] = {}
            for k, marker in enumerate(markers):
                rows[key][marker] = (cells[2 + 2 * k], cells[3 + 2 * k])
            i += 1
        tables[title] = (markers, rows, order)
    return tables


def main():
    split = sys.argv.index("--")
    runs = [arg.split("=", 1) for arg in sys.argv[1:split]]
    experiments = sys.argv[split + 1:]
    for e in experiments:
        parsed = [paper_tables(f"{root}/{e}/report.md") for _, root in runs]
        last = parsed[-1]
        labels = " / ".join(["paper"] + [label for label, _ in runs[:-1]] + [f"**{runs[-1][0]}**"])
        for title, (markers, rows, order) in last.items():
            print(f"**{e}: {title}** ({labels})\n")
            print("| row | figure | " + " | ".join(markers) + " |")
            print("|---|---|" + "---|" * len(markers))
            for key in order:
                cells = []
                for marker in markers:
                    paper, last_value = rows[key][marker]
                    values = [paper]
                    for other in parsed[:-1]:
                        values.append(other.get(title, (None, {}, None))[1].get(key, {}).get(marker, ("?", "?"))[1])
                    values.append(f"**{last_value}**")
                    cells.append(" / ".join(values))
                print(f"| {key[0]} | {key[1]} | " + " | ".join(cells) + " |")
            print()


if __name__ == "__main__":
    main()
