"""Yosys and nextpnr-ecp5 flow for the reference configurations, and its timing report reader."""
