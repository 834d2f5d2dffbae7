"""python -m bloom_passage.parallel: docs/cluster.md's figures (measure.main). Run as the
package's module, so the kernels pickle by name."""

if __name__ == "__main__":  # pragma: no cover
    from bloom_passage.parallel.measure import main

    raise SystemExit(main())
