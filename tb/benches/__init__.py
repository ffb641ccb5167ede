"""The cocotb testbenches: one test module per RTL unit (the core in beat and stream mode, its framing faults,
sbm_argmin, sbm_uniq, sbm_divider), run by tb/runner.py from the pytest wrappers in tests/."""
