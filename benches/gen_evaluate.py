#!/usr/bin/env python3
"""A `/v1/evaluate` body of N arguments for `mupqbaf evaluate` at size (issue 21).

Each argument after the first attacks or supports one earlier argument (so the QBAF is acyclic,
N arguments and N-1 relations), base scores in [0.05, 0.95], no options: the shape of
`benches/core.rs`'s `evaluate_body`. Seeded, so bodies compare between runs.

    python3 benches/gen_evaluate.py 1000000 > /tmp/eval_1000000.json
    /usr/bin/time -v target/release/mupqbaf evaluate /tmp/eval_1000000.json > /dev/null
"""
import random
import sys


def main() -> None:
    n = int(sys.argv[1])
    rng = random.Random(n)
    out = sys.stdout
    out.write('{"arguments":[')
    out.write(",".join('{"id":"a%d","base_score":%.3f}' % (i, rng.uniform(0.05, 0.95)) for i in range(n)))
    out.write('],"relations":[')
    out.write(
        ",".join(
            '{"type":"%s","from":"a%d","to":"a%d"}'
            % ("attack" if rng.random() < 0.5 else "support", i, rng.randrange(i))
            for i in range(1, n)
        )
    )
    out.write("]}\n")


if __name__ == "__main__":
    main()
