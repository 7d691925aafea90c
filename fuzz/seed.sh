#!/usr/bin/env bash
# Seeds the fuzzers' corpora from the committed seed corpus (fuzz/seeds/: the shipped problems,
# the head of each design study's evaluation log, a profile CSV). The corpora grow under
# fuzz/corpus/ (not committed). `fuzz/seed.sh --refresh` first rebuilds fuzz/seeds/ from
# problems/ and the evaluation logs under reports/ (run a design study first to have them).
set -euo pipefail
cd "$(dirname "$0")"
if [ "${1:-}" = "--refresh" ]; then
    rm -rf seeds/problem_reader seeds/design_reader seeds/evaluations_reader
    mkdir -p seeds/problem_reader seeds/design_reader seeds/evaluations_reader
    for p in ../problems/*.toml; do
        cp "$p" seeds/problem_reader/
        cp "$p" seeds/design_reader/
    done
    for log in ../reports/*/evaluations.jsonl; do
        [ -f "$log" ] && head -n 3 "$log" > "seeds/evaluations_reader/$(basename "$(dirname "$log")").jsonl"
    done
fi
for target in problem_reader design_reader evaluations_reader profile_csv; do
    mkdir -p "corpus/$target"
    cp seeds/$target/* "corpus/$target/"
done
echo "seeded: $(ls corpus/problem_reader | wc -l) problem inputs"
