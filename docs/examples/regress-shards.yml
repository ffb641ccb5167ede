# Example GitHub Actions workflow: the shared suite in four shards of a job matrix, then one merged report.
# Copy it to .github/workflows/ of a repository that has the Middlebury pairs at ../shared/stereo (or fetch
# them in a step before "regress").
name: regress
on: [push, workflow_dispatch]
jobs:
  shard:
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        shard: [1, 2, 3, 4]
    steps:
      - uses: actions/checkout@v4
      - run: sudo apt-get update && sudo apt-get install -y iverilog
      - name: regress
        run: make regress SUITE=shared SHARD=${{ matrix.shard }}/4 OUT=out/shard${{ matrix.shard }}
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: shard${{ matrix.shard }}
          path: out/shard${{ matrix.shard }}
  merge:
    needs: shard
    if: always()
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with:
          path: out
      - name: merge
        run: make regress-merge IN="out/shard1 out/shard2 out/shard3 out/shard4" OUT=out/merged
      - run: cat out/merged/summary.md >> "$GITHUB_STEP_SUMMARY"
        if: always()
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: regress-report
          path: out/merged
