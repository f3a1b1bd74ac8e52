#!/usr/bin/env python3
"""The table of docs/results.md, "The shipped recipe on fresh seeds", from shipped_recipe.sh's scores.

    python3 launch_scripts/shipped_recipe_table.py [results/shipped_recipe]

Prints, per training seed and decoding (beam 3; beam 8 reranked by the listener), referential
success on the training data set's validation split (what picks the shipped seed), on each fresh
seed's targets, their pooled share (the mean over all targets), the default
test split, METEOR and BLEU-4 over the fresh targets, and the failure classes; then the mean and
the sample standard deviation over the training seeds.
"""
import json
import pathlib
import statistics
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "results/shipped_recipe")
    seeds = sorted(p for p in root.glob("seed*") if p.is_dir())
    if not seeds:
        sys.exit(f"shipped_recipe_table.py: no seed folders in {root}")
    fresh = sorted({p.name.split("-")[0][5:] for p in seeds[0].glob("fresh*-beam3.scores.json")})
    header = ["training seed", "decoding", "validation"] + [f"seed {s}" for s in fresh] + [
        "fresh (all targets)", "default test", "METEOR (fresh)", "BLEU-4 (fresh)",
        "ambiguous / nothing / another / unparsed (fresh)"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    summary = {}
    for decoding in ("beam3", "listener"):
        for seed_dir in seeds:
            try:
                runs = [load(seed_dir / f"fresh{s}-{decoding}.scores.json") for s in fresh]
                test = load(seed_dir / f"default-test-{decoding}.scores.json")
            except FileNotFoundError:
                continue
            passed = sum(r["referential"]["passed"] for r in runs)
            checked = sum(r["referential"]["checked"] for r in runs)
            items = sum(r["items"] for r in runs)
            meteor = sum(r["METEOR"] * r["items"] for r in runs) / items
            bleu4 = sum(r["Bleu_4"] * r["items"] for r in runs) / items
            classes = {}
            for r in runs:
                for k, v in r["referential"].get("outcomes", {}).items():
                    classes[k] = classes.get(k, 0) + v
            pooled = passed / checked
            summary.setdefault(decoding, []).append((pooled, meteor, bleu4, test["referential"]["share"]))
            label = "beam 3" if decoding == "beam3" else "beam 8, --rerank listener"
            val_path = seed_dir / f"val-{decoding}.scores.json"
            val = f"{100 * load(val_path)['referential']['share']:.1f}%" if val_path.exists() else "-"
            cells = [seed_dir.name[4:], label, val] + [f"{100 * r['referential']['share']:.1f}%" for r in runs] + [
                f"**{100 * pooled:.1f}%**", f"{100 * test['referential']['share']:.1f}%", f"{meteor:.3f}",
                f"{bleu4:.3f}",
                " / ".join(str(classes.get(k, 0)) for k in
                           ("ambiguous", "picks_out_nothing", "names_another_object", "unparsed"))]
            print("| " + " | ".join(cells) + " |")
    print()
    for decoding, rows in summary.items():
        if len(rows) < 2:
            continue
        cols = list(zip(*rows))
        fmt = lambda xs, pct: (f"{100 * statistics.mean(xs):.1f} ± {100 * statistics.stdev(xs):.1f}%" if pct
                               else f"{statistics.mean(xs):.3f} ± {statistics.stdev(xs):.3f}")
        print(f"{decoding}: {len(rows)} training seeds; fresh {fmt(cols[0], True)}, default test "
              f"{fmt(cols[3], True)}, METEOR {fmt(cols[1], False)}, BLEU-4 {fmt(cols[2], False)}; "
              f"lowest seed {100 * min(cols[0]):.1f}%")


if __name__ == "__main__":
    main()
